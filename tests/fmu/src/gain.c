/* gain (and plain_gain, the same equations in an FMU that cannot save its state):
 * y = k * u, with co-simulation semantics: the y read after doStep(t, h) is k
 * times the u that was set before that doStep. There is no direct feedthrough
 * in Step Mode; in Initialization Mode y follows u and k at once.
 *
 *   vr  name  causality  variability  type  unit  start
 *   0   time  independent continuous  Real  s     (FMI 3.0 only)
 *   1   u     input      continuous   Real  m     0
 *   2   y     output     continuous   Real  m     (calculated)
 *   3   k     parameter  fixed        Real  1     2
 */
#include "model.h"

typedef struct {
    StateHeader header;
    double u;
    double y;
    double k;
} GainState;

const ModelVariable MODEL_VARIABLES[] = {
    {"u", 1, VAR_REAL, VAR_INPUT, offsetof(GainState, u), 1},
    {"y", 2, VAR_REAL, VAR_OUTPUT, offsetof(GainState, y), 1},
    {"k", 3, VAR_REAL, VAR_PARAMETER_FIXED, offsetof(GainState, k), 1},
#if FMI_VERSION == 3
    {"time", 0, VAR_REAL, VAR_INDEPENDENT, offsetof(StateHeader, time), 1},
#endif
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];
const size_t MODEL_STATE_SIZE = sizeof(GainState);

void model_set_defaults(void *state) {
    GainState *s = state;
    s->u = 0.0;
    s->y = 0.0;
    s->k = 2.0;
}

void model_calculate(void *state) {
    GainState *s = state;
    s->y = s->k * s->u;
}

ModelStatus model_do_step(void *state, double h, char *message, size_t capacity) {
    (void)h;
    (void)message;
    (void)capacity;
    model_calculate(state);
    return MODEL_OK;
}
