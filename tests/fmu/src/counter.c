/* counter: a stateful model that exercises every kind of variable, the FMU
 * state functions, and each status a doStep can return.
 *
 *   vr  name             causality  variability  type     unit  start
 *   0   time             independent continuous  Real     s     (FMI 3.0 only)
 *   1   x                input      continuous   Real     m     0
 *   2   n_in             input      discrete     Integer        0
 *   3   flag             input      discrete     Boolean        false
 *   4   gain             parameter  tunable      Real     1/s   1
 *   5   offset_m         parameter  fixed        Real     m     0
 *   6   label            parameter  fixed        String         "counter"
 *   7   warn_at_step     parameter  tunable      Integer        -1
 *   8   fail_at_step     parameter  tunable      Integer        -1
 *   9   discard_at_step  parameter  tunable      Integer        -1
 *   10  sum              output     continuous   Real     m     offset_m + sum of gain*x*h
 *   11  steps            output     discrete     Integer        steps taken
 *   12  flag_count       output     discrete     Integer        steps taken with flag true
 *   13  n_total          output     discrete     Integer        sum of n_in over the steps
 *   14  v                output     continuous   Real[3]  m     [sum, 2 sum, 3 sum] (FMI 3.0)
 *   14, 15, 16  v[1], v[2], v[3]  the same as three scalars (FMI 2.0)
 *
 * Step n (the doStep that would make steps == n) uses the inputs set before it:
 * if n == fail_at_step it fails ("asked to fail at step n", nothing changes);
 * else if n == discard_at_step it is discarded ("asked to discard at step n",
 * nothing changes); otherwise it is taken, and if n == warn_at_step it returns
 * a warning ("asked to warn at step n").
 */
#include <stdio.h>

#include "model.h"

typedef struct {
    StateHeader header;
    double x;
    double gain;
    double offset_m;
    double sum;
    double accumulated_m;
    double v[3];
    int32_t n_in;
    int32_t flag;
    int32_t warn_at_step;
    int32_t fail_at_step;
    int32_t discard_at_step;
    int32_t steps;
    int32_t flag_count;
    int32_t n_total;
    char label[MODEL_STRING_CAPACITY];
} CounterState;

#define VAR(name, vr, type, kind, member, count) \
    {name, vr, type, kind, offsetof(CounterState, member), count}

const ModelVariable MODEL_VARIABLES[] = {
    VAR("x", 1, VAR_REAL, VAR_INPUT, x, 1),
    VAR("n_in", 2, VAR_INTEGER, VAR_INPUT, n_in, 1),
    VAR("flag", 3, VAR_BOOLEAN, VAR_INPUT, flag, 1),
    VAR("gain", 4, VAR_REAL, VAR_PARAMETER_TUNABLE, gain, 1),
    VAR("offset_m", 5, VAR_REAL, VAR_PARAMETER_FIXED, offset_m, 1),
    VAR("label", 6, VAR_STRING, VAR_PARAMETER_FIXED, label, 1),
    VAR("warn_at_step", 7, VAR_INTEGER, VAR_PARAMETER_TUNABLE, warn_at_step, 1),
    VAR("fail_at_step", 8, VAR_INTEGER, VAR_PARAMETER_TUNABLE, fail_at_step, 1),
    VAR("discard_at_step", 9, VAR_INTEGER, VAR_PARAMETER_TUNABLE, discard_at_step, 1),
    VAR("sum", 10, VAR_REAL, VAR_OUTPUT, sum, 1),
    VAR("steps", 11, VAR_INTEGER, VAR_OUTPUT, steps, 1),
    VAR("flag_count", 12, VAR_INTEGER, VAR_OUTPUT, flag_count, 1),
    VAR("n_total", 13, VAR_INTEGER, VAR_OUTPUT, n_total, 1),
#if FMI_VERSION == 3
    VAR("v", 14, VAR_REAL, VAR_OUTPUT, v, 3),
    {"time", 0, VAR_REAL, VAR_INDEPENDENT, offsetof(StateHeader, time), 1},
#else
    VAR("v[1]", 14, VAR_REAL, VAR_OUTPUT, v[0], 1),
    VAR("v[2]", 15, VAR_REAL, VAR_OUTPUT, v[1], 1),
    VAR("v[3]", 16, VAR_REAL, VAR_OUTPUT, v[2], 1),
#endif
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];
const size_t MODEL_STATE_SIZE = sizeof(CounterState);

void model_set_defaults(void *state) {
    CounterState *s = state;
    s->x = 0.0;
    s->gain = 1.0;
    s->offset_m = 0.0;
    s->accumulated_m = 0.0;
    s->n_in = 0;
    s->flag = 0;
    s->warn_at_step = -1;
    s->fail_at_step = -1;
    s->discard_at_step = -1;
    s->steps = 0;
    s->flag_count = 0;
    s->n_total = 0;
    snprintf(s->label, sizeof s->label, "%s", "counter");
    model_calculate(state);
}

void model_calculate(void *state) {
    CounterState *s = state;
    s->sum = s->offset_m + s->accumulated_m;
    s->v[0] = s->sum;
    s->v[1] = 2.0 * s->sum;
    s->v[2] = 3.0 * s->sum;
}

ModelStatus model_do_step(void *state, double h, char *message, size_t capacity) {
    CounterState *s = state;
    int64_t n = (int64_t)s->steps + 1;
    int64_t n_total = (int64_t)s->n_total + s->n_in;
    if (n == s->fail_at_step) {
        snprintf(message, capacity, "asked to fail at step %lld", (long long)n);
        return MODEL_ERROR;
    }
    if (n == s->discard_at_step) {
        snprintf(message, capacity, "asked to discard at step %lld", (long long)n);
        return MODEL_DISCARD;
    }
    if (n > INT32_MAX || n_total > INT32_MAX || n_total < INT32_MIN) {
        snprintf(message, capacity, "step %lld: steps or n_total overflows a 32-bit Integer",
                 (long long)n);
        return MODEL_ERROR;
    }
    s->accumulated_m += s->gain * s->x * h;
    s->steps = (int32_t)n;
    s->n_total = (int32_t)n_total;
    if (s->flag) {
        s->flag_count += 1;
    }
    model_calculate(state);
    if (n == s->warn_at_step) {
        snprintf(message, capacity, "asked to warn at step %lld", (long long)n);
        return MODEL_WARNING;
    }
    return MODEL_OK;
}
