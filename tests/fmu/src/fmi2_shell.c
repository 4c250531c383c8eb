/* The FMI 2.0 Co-Simulation interface around a model of model.h: every function
 * of fmi2Functions.h is exported (Model Exchange ones, and what the FMU's
 * capability flags leave out, return fmi2Error with a logged reason).
 *
 * The calling sequence is checked against the FMI 2.0 Co-Simulation state
 * machine: Instantiated -> (fmi2SetupExperiment) -> fmi2EnterInitializationMode
 * -> Initialization Mode -> fmi2ExitInitializationMode -> Step Complete ->
 * fmi2DoStep ... -> fmi2Terminate -> Terminated; fmi2Reset goes back to
 * Instantiated from anywhere. A doStep that returns fmi2Discard leaves the FMU
 * in Step Failed (the step was not taken; fmi2GetRealStatus(fmi2LastSuccessfulTime)
 * gives the time it stayed at), one that returns fmi2Error in Error; from both,
 * fmi2SetFMUstate goes back to the mode the state was saved in. A call in the
 * wrong mode returns fmi2Error and changes nothing.
 *
 * Logging: fmi2Error messages always reach the logger; the others only with
 * loggingOn and their category enabled (all categories after fmi2Instantiate
 * with loggingOn, or fmi2SetDebugLogging with no categories). The message is
 * passed as the logger's format string with no arguments (a '%' in it is doubled).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"

#ifndef MODEL_IDENTIFIER
#error "build with -DMODEL_IDENTIFIER=\"name\""
#endif
#ifndef MODEL_TOKEN
#error "build with -DMODEL_TOKEN=\"the guid of modelDescription.xml\""
#endif
#ifndef MODEL_CAN_GET_AND_SET_STATE
#define MODEL_CAN_GET_AND_SET_STATE 1
#endif
#ifndef MODEL_CAN_SERIALIZE_STATE
#define MODEL_CAN_SERIALIZE_STATE MODEL_CAN_GET_AND_SET_STATE
#endif

typedef enum {
    MODE_INSTANTIATED = 1,
    MODE_INITIALIZATION,
    MODE_STEP_COMPLETE,
    MODE_STEP_FAILED,
    MODE_TERMINATED,
    MODE_ERROR
} Mode;

static const char *const MODE_NAMES[] = {
    "?", "Instantiated", "Initialization Mode", "Step Complete", "Step Failed", "Terminated", "Error",
};

/* The categories of modelDescription.xml's LogCategories, in this order. */
enum { LOG_OK, LOG_WARNING, LOG_DISCARD, LOG_ERROR, LOG_CATEGORY_COUNT };
static const char *const LOG_CATEGORIES[LOG_CATEGORY_COUNT] = {
    "logStatusOK", "logStatusWarning", "logStatusDiscard", "logStatusError",
};
#define ALL_CATEGORIES ((1u << LOG_CATEGORY_COUNT) - 1u)

typedef struct {
    char *name;
    fmi2CallbackFunctions callbacks;
    int logging_on;
    unsigned categories;
    void *state; /* MODEL_STATE_SIZE bytes, beginning with a StateHeader */
} Instance;

static StateHeader *header(const Instance *inst) { return (StateHeader *)inst->state; }
static Mode mode(const Instance *inst) { return (Mode)header(inst)->mode; }
static void set_mode(Instance *inst, Mode m) { header(inst)->mode = (uint64_t)m; }

static void state_magic(char magic[32]) {
    memset(magic, 0, 32);
    snprintf(magic, 32, "%s/fmi%d", MODEL_IDENTIFIER, FMI_VERSION);
}

/* ---- logging ---------------------------------------------------------- */

/* The message goes as the argument of a "%s" format, as FMI 2.0's printf-like
 * logger takes it: the importer must expand the format to see the text. */
static void send_log(const fmi2CallbackFunctions *callbacks, const char *name, fmi2Status status,
                     const char *category, const char *text) {
    if (callbacks == NULL || callbacks->logger == NULL) {
        return;
    }
    callbacks->logger(callbacks->componentEnvironment, name, status, category, "%s", text);
}

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void log_message(const Instance *inst, fmi2Status status, const char *format, ...) {
    int category = status == fmi2OK        ? LOG_OK
                   : status == fmi2Warning ? LOG_WARNING
                   : status == fmi2Discard ? LOG_DISCARD
                                           : LOG_ERROR;
    int enabled = status >= fmi2Error ||
                  (inst->logging_on && (inst->categories & (1u << category)) != 0);
    char text[1024];
    va_list args;
    if (!enabled) {
        return;
    }
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    send_log(&inst->callbacks, inst->name, status, LOG_CATEGORIES[category], text);
}

/* A call the FMU does not support, or makes no sense for Co-Simulation. */
static fmi2Status unsupported(fmi2Component c, const char *function, const char *why) {
    if (c != NULL) {
        log_message(c, fmi2Error, "%s: %s", function, why);
    }
    return fmi2Error;
}

#define NO_MODEL_EXCHANGE "this FMU implements Co-Simulation only, not Model Exchange"

/* Refuses (fmi2Error) a call made in a mode the state machine does not allow. */
static int refuse_in_mode(const Instance *inst, const char *function, unsigned allowed) {
    Mode m = mode(inst);
    if ((allowed & (1u << m)) != 0) {
        return 0;
    }
    log_message(inst, fmi2Error, "%s must not be called in %s", function, MODE_NAMES[m]);
    return 1;
}

#define IN(m) (1u << (m))
#define INITIALIZED_OR_LATER \
    (IN(MODE_INITIALIZATION) | IN(MODE_STEP_COMPLETE) | IN(MODE_STEP_FAILED) | IN(MODE_TERMINATED) | IN(MODE_ERROR))
#define ANY_MODE (IN(MODE_INSTANTIATED) | INITIALIZED_OR_LATER)

/* ---- common functions ------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *inst = c;
    unsigned wanted = 0;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (nCategories > 0 && categories == NULL) {
        log_message(inst, fmi2Error, "fmi2SetDebugLogging: categories is NULL");
        return fmi2Error;
    }
    for (size_t i = 0; i < nCategories; i++) {
        int found = 0;
        for (int k = 0; k < LOG_CATEGORY_COUNT; k++) {
            if (categories[i] != NULL && strcmp(categories[i], LOG_CATEGORIES[k]) == 0) {
                wanted |= 1u << k;
                found = 1;
            }
        }
        if (!found) {
            log_message(inst, fmi2Error, "fmi2SetDebugLogging: unknown log category \"%s\"",
                        categories[i] != NULL ? categories[i] : "(null)");
            return fmi2Error;
        }
    }
    inst->logging_on = loggingOn != fmi2False;
    inst->categories = nCategories == 0 ? ALL_CATEGORIES : wanted;
    return fmi2OK;
}

static void set_defaults(Instance *inst) {
    memset(inst->state, 0, MODEL_STATE_SIZE);
    state_magic(header(inst)->magic);
    header(inst)->size = MODEL_STATE_SIZE;
    header(inst)->mode = MODE_INSTANTIATED;
    header(inst)->time = 0.0;
    model_set_defaults(inst->state);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *inst;
    char text[1024];
    const char *name = instanceName != NULL ? instanceName : "";
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL) {
        return NULL;
    }
    if (name[0] == '\0') {
        send_log(functions, name, fmi2Error, "logStatusError",
                 "fmi2Instantiate: instanceName must not be empty");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        send_log(functions, name, fmi2Error, "logStatusError",
                 "fmi2Instantiate: " MODEL_IDENTIFIER " is a Co-Simulation FMU; fmuType must be fmi2CoSimulation");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, MODEL_TOKEN) != 0) {
        snprintf(text, sizeof text,
                 "fmi2Instantiate: guid \"%s\" does not match the binary's \"%s\"",
                 fmuGUID != NULL ? fmuGUID : "(null)", MODEL_TOKEN);
        send_log(functions, name, fmi2Error, "logStatusError", text);
        return NULL;
    }
    inst = calloc(1, sizeof *inst);
    if (inst == NULL) {
        return NULL;
    }
    inst->name = malloc(strlen(name) + 1);
    inst->state = calloc(1, MODEL_STATE_SIZE);
    if (inst->name == NULL || inst->state == NULL) {
        free(inst->name);
        free(inst->state);
        free(inst);
        return NULL;
    }
    strcpy(inst->name, name);
    inst->callbacks = *functions;
    inst->logging_on = loggingOn != fmi2False;
    inst->categories = ALL_CATEGORIES;
    set_defaults(inst);
    log_message(inst, fmi2OK, "%s instantiated", MODEL_IDENTIFIER);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = c;
    if (inst == NULL) {
        return;
    }
    free(inst->state);
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Instance *inst = c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (refuse_in_mode(inst, "fmi2SetupExperiment", IN(MODE_INSTANTIATED))) {
        return fmi2Error;
    }
    header(inst)->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *inst = c;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (refuse_in_mode(inst, "fmi2EnterInitializationMode", IN(MODE_INSTANTIATED))) {
        return fmi2Error;
    }
    set_mode(inst, MODE_INITIALIZATION);
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = c;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (refuse_in_mode(inst, "fmi2ExitInitializationMode", IN(MODE_INITIALIZATION))) {
        return fmi2Error;
    }
    model_calculate(inst->state);
    set_mode(inst, MODE_STEP_COMPLETE);
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *inst = c;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (refuse_in_mode(inst, "fmi2Terminate",
                       IN(MODE_STEP_COMPLETE) | IN(MODE_STEP_FAILED) | IN(MODE_ERROR))) {
        return fmi2Error;
    }
    set_mode(inst, MODE_TERMINATED);
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = c;
    if (inst == NULL) {
        return fmi2Error;
    }
    set_defaults(inst);
    return fmi2OK;
}

/* ---- getting and setting values --------------------------------------- */

static const char *const TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String"};

static const ModelVariable *find_variable(uint32_t vr) {
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++) {
        if (MODEL_VARIABLES[i].value_reference == vr) {
            return &MODEL_VARIABLES[i];
        }
    }
    return NULL;
}

/* The variable with value reference vr and the given type, or NULL (logged). */
static const ModelVariable *lookup(const Instance *inst, const char *function, fmi2ValueReference vr,
                                   VarType type) {
    const ModelVariable *v = find_variable(vr);
    if (v == NULL) {
        log_message(inst, fmi2Error, "%s: no variable has value reference %u", function, vr);
        return NULL;
    }
    if (v->type != type) {
        log_message(inst, fmi2Error, "%s: value reference %u is the %s \"%s\", not a %s", function,
                    vr, TYPE_NAMES[v->type], v->name, TYPE_NAMES[type]);
        return NULL;
    }
    return v;
}

static void *value_of(const Instance *inst, const ModelVariable *v) {
    return (char *)inst->state + v->offset;
}

/* Checks a get call; in Initialization Mode the outputs follow the inputs at once. */
static int begin_get(Instance *inst, const char *function, const fmi2ValueReference vr[], size_t nvr,
                     const void *value) {
    if (refuse_in_mode(inst, function, INITIALIZED_OR_LATER)) {
        return 0;
    }
    if (nvr > 0 && (vr == NULL || value == NULL)) {
        log_message(inst, fmi2Error, "%s: vr or value is NULL", function);
        return 0;
    }
    if (mode(inst) == MODE_INITIALIZATION) {
        model_calculate(inst->state);
    }
    return 1;
}

/* Whether variable v may be set now (logged when not). */
static int settable(const Instance *inst, const char *function, const ModelVariable *v) {
    Mode m = mode(inst);
    switch (v->kind) {
    case VAR_INPUT:
    case VAR_PARAMETER_TUNABLE:
        if (m == MODE_INSTANTIATED || m == MODE_INITIALIZATION || m == MODE_STEP_COMPLETE) {
            return 1;
        }
        break;
    case VAR_PARAMETER_FIXED:
        if (m == MODE_INSTANTIATED || m == MODE_INITIALIZATION) {
            return 1;
        }
        log_message(inst, fmi2Error,
                    "%s: \"%s\" (value reference %u) is a fixed parameter: it can only be set "
                    "before fmi2ExitInitializationMode",
                    function, v->name, v->value_reference);
        return 0;
    case VAR_OUTPUT:
    case VAR_INDEPENDENT:
        log_message(inst, fmi2Error, "%s: \"%s\" (value reference %u) is an output and cannot be set",
                    function, v->name, v->value_reference);
        return 0;
    }
    log_message(inst, fmi2Error, "%s: \"%s\" (value reference %u) cannot be set in %s", function,
                v->name, v->value_reference, MODE_NAMES[m]);
    return 0;
}

static int begin_set(const Instance *inst, const char *function, const fmi2ValueReference vr[],
                     size_t nvr, const void *value) {
    if (refuse_in_mode(inst, function,
                       IN(MODE_INSTANTIATED) | IN(MODE_INITIALIZATION) | IN(MODE_STEP_COMPLETE))) {
        return 0;
    }
    if (nvr > 0 && (vr == NULL || value == NULL)) {
        log_message(inst, fmi2Error, "%s: vr or value is NULL", function);
        return 0;
    }
    return 1;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *inst = c;
    if (inst == NULL || !begin_get(inst, "fmi2GetReal", vr, nvr, value)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = lookup(inst, "fmi2GetReal", vr[i], VAR_REAL);
        if (v == NULL) {
            return fmi2Error;
        }
        value[i] = *(const double *)value_of(inst, v);
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    Instance *inst = c;
    if (inst == NULL || !begin_get(inst, "fmi2GetInteger", vr, nvr, value)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = lookup(inst, "fmi2GetInteger", vr[i], VAR_INTEGER);
        if (v == NULL) {
            return fmi2Error;
        }
        value[i] = *(const int32_t *)value_of(inst, v);
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    Instance *inst = c;
    if (inst == NULL || !begin_get(inst, "fmi2GetBoolean", vr, nvr, value)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = lookup(inst, "fmi2GetBoolean", vr[i], VAR_BOOLEAN);
        if (v == NULL) {
            return fmi2Error;
        }
        value[i] = *(const int32_t *)value_of(inst, v) ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    Instance *inst = c;
    if (inst == NULL || !begin_get(inst, "fmi2GetString", vr, nvr, value)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = lookup(inst, "fmi2GetString", vr[i], VAR_STRING);
        if (v == NULL) {
            return fmi2Error;
        }
        value[i] = (const char *)value_of(inst, v);
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    Instance *inst = c;
    if (inst == NULL || !begin_set(inst, "fmi2SetReal", vr, nvr, value)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = lookup(inst, "fmi2SetReal", vr[i], VAR_REAL);
        if (v == NULL || !settable(inst, "fmi2SetReal", v)) {
            return fmi2Error;
        }
        *(double *)value_of(inst, v) = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    Instance *inst = c;
    if (inst == NULL || !begin_set(inst, "fmi2SetInteger", vr, nvr, value)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = lookup(inst, "fmi2SetInteger", vr[i], VAR_INTEGER);
        if (v == NULL || !settable(inst, "fmi2SetInteger", v)) {
            return fmi2Error;
        }
        *(int32_t *)value_of(inst, v) = (int32_t)value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    Instance *inst = c;
    if (inst == NULL || !begin_set(inst, "fmi2SetBoolean", vr, nvr, value)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = lookup(inst, "fmi2SetBoolean", vr[i], VAR_BOOLEAN);
        if (v == NULL || !settable(inst, "fmi2SetBoolean", v)) {
            return fmi2Error;
        }
        *(int32_t *)value_of(inst, v) = value[i] != fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    Instance *inst = c;
    if (inst == NULL || !begin_set(inst, "fmi2SetString", vr, nvr, value)) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = lookup(inst, "fmi2SetString", vr[i], VAR_STRING);
        if (v == NULL || !settable(inst, "fmi2SetString", v)) {
            return fmi2Error;
        }
        if (value[i] == NULL || strlen(value[i]) >= MODEL_STRING_CAPACITY) {
            log_message(inst, fmi2Error, "fmi2SetString: \"%s\" takes a string of at most %d bytes",
                        v->name, MODEL_STRING_CAPACITY - 1);
            return fmi2Error;
        }
        memset(value_of(inst, v), 0, MODEL_STRING_CAPACITY);
        strcpy(value_of(inst, v), value[i]);
    }
    return fmi2OK;
}

/* ---- FMU state -------------------------------------------------------- */

#define NO_STATE MODEL_IDENTIFIER " cannot save or restore its state (canGetAndSetFMUstate is false)"
#define NO_SERIALIZE MODEL_IDENTIFIER " cannot serialize its state (canSerializeFMUstate is false)"

/* Whether bytes are a state of this model (logged when not). */
static int valid_state(const Instance *inst, const char *function, const void *bytes) {
    StateHeader h;
    char magic[32];
    memcpy(&h, bytes, sizeof h);
    state_magic(magic);
    if (memcmp(h.magic, magic, sizeof magic) != 0 || h.size != MODEL_STATE_SIZE) {
        log_message(inst, fmi2Error, "%s: not a state of %s (FMI 2.0)", function, MODEL_IDENTIFIER);
        return 0;
    }
    if (h.mode < MODE_INSTANTIATED || h.mode > MODE_ERROR) {
        log_message(inst, fmi2Error, "%s: the state holds an unknown mode %llu", function,
                    (unsigned long long)h.mode);
        return 0;
    }
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++) {
        const ModelVariable *v = &MODEL_VARIABLES[i];
        if (v->type == VAR_STRING &&
            memchr((const char *)bytes + v->offset, '\0', MODEL_STRING_CAPACITY) == NULL) {
            log_message(inst, fmi2Error, "%s: the string \"%s\" in the state is not terminated",
                        function, v->name);
            return 0;
        }
    }
    return 1;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *inst = c;
    if (!MODEL_CAN_GET_AND_SET_STATE) {
        return unsupported(c, "fmi2GetFMUstate", NO_STATE);
    }
    if (inst == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL) {
        log_message(inst, fmi2Error, "fmi2GetFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    if (*FMUstate == NULL) {
        *FMUstate = malloc(MODEL_STATE_SIZE);
        if (*FMUstate == NULL) {
            log_message(inst, fmi2Error, "fmi2GetFMUstate: out of memory");
            return fmi2Error;
        }
    }
    memcpy(*FMUstate, inst->state, MODEL_STATE_SIZE);
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Instance *inst = c;
    if (!MODEL_CAN_GET_AND_SET_STATE) {
        return unsupported(c, "fmi2SetFMUstate", NO_STATE);
    }
    if (inst == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL) {
        log_message(inst, fmi2Error, "fmi2SetFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    if (!valid_state(inst, "fmi2SetFMUstate", FMUstate)) {
        return fmi2Error;
    }
    memcpy(inst->state, FMUstate, MODEL_STATE_SIZE);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    if (!MODEL_CAN_GET_AND_SET_STATE) {
        return unsupported(c, "fmi2FreeFMUstate", NO_STATE);
    }
    if (c == NULL) {
        return fmi2Error;
    }
    if (FMUstate != NULL) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    Instance *inst = c;
    if (!MODEL_CAN_SERIALIZE_STATE) {
        return unsupported(c, "fmi2SerializedFMUstateSize", NO_SERIALIZE);
    }
    if (inst == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL || size == NULL) {
        log_message(inst, fmi2Error, "fmi2SerializedFMUstateSize: FMUstate or size is NULL");
        return fmi2Error;
    }
    *size = MODEL_STATE_SIZE;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    Instance *inst = c;
    if (!MODEL_CAN_SERIALIZE_STATE) {
        return unsupported(c, "fmi2SerializeFMUstate", NO_SERIALIZE);
    }
    if (inst == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL || serializedState == NULL) {
        log_message(inst, fmi2Error, "fmi2SerializeFMUstate: FMUstate or serializedState is NULL");
        return fmi2Error;
    }
    if (size < MODEL_STATE_SIZE) {
        log_message(inst, fmi2Error,
                    "fmi2SerializeFMUstate: a buffer of %zu bytes is too small for the state's %zu",
                    size, MODEL_STATE_SIZE);
        return fmi2Error;
    }
    memcpy(serializedState, FMUstate, MODEL_STATE_SIZE);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *inst = c;
    if (!MODEL_CAN_SERIALIZE_STATE) {
        return unsupported(c, "fmi2DeSerializeFMUstate", NO_SERIALIZE);
    }
    if (inst == NULL) {
        return fmi2Error;
    }
    if (serializedState == NULL || FMUstate == NULL) {
        log_message(inst, fmi2Error, "fmi2DeSerializeFMUstate: serializedState or FMUstate is NULL");
        return fmi2Error;
    }
    if (size != MODEL_STATE_SIZE) {
        log_message(inst, fmi2Error,
                    "fmi2DeSerializeFMUstate: %zu bytes given, a serialized state of %s has %zu",
                    size, MODEL_IDENTIFIER, MODEL_STATE_SIZE);
        return fmi2Error;
    }
    if (!valid_state(inst, "fmi2DeSerializeFMUstate", serializedState)) {
        return fmi2Error;
    }
    if (*FMUstate == NULL) {
        *FMUstate = malloc(MODEL_STATE_SIZE);
        if (*FMUstate == NULL) {
            log_message(inst, fmi2Error, "fmi2DeSerializeFMUstate: out of memory");
            return fmi2Error;
        }
    }
    memcpy(*FMUstate, serializedState, MODEL_STATE_SIZE);
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false");
}

/* ---- Model Exchange: not implemented ---------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    return unsupported(c, "fmi2EnterEventMode", NO_MODEL_EXCHANGE);
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo) {
    (void)eventInfo;
    return unsupported(c, "fmi2NewDiscreteStates", NO_MODEL_EXCHANGE);
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    return unsupported(c, "fmi2EnterContinuousTimeMode", NO_MODEL_EXCHANGE);
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    return unsupported(c, "fmi2CompletedIntegratorStep", NO_MODEL_EXCHANGE);
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    (void)time;
    return unsupported(c, "fmi2SetTime", NO_MODEL_EXCHANGE);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    (void)x;
    (void)nx;
    return unsupported(c, "fmi2SetContinuousStates", NO_MODEL_EXCHANGE);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    (void)derivatives;
    (void)nx;
    return unsupported(c, "fmi2GetDerivatives", NO_MODEL_EXCHANGE);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    (void)eventIndicators;
    (void)ni;
    return unsupported(c, "fmi2GetEventIndicators", NO_MODEL_EXCHANGE);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    (void)x;
    (void)nx;
    return unsupported(c, "fmi2GetContinuousStates", NO_MODEL_EXCHANGE);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    (void)x_nominal;
    (void)nx;
    return unsupported(c, "fmi2GetNominalsOfContinuousStates", NO_MODEL_EXCHANGE);
}

/* ---- Co-Simulation ---------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

#ifndef OMIT_DOSTEP
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *inst = c;
    double t;
    char text[512] = "";
    ModelStatus status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (refuse_in_mode(inst, "fmi2DoStep", IN(MODE_STEP_COMPLETE))) {
        return fmi2Error;
    }
    t = header(inst)->time;
    if (!(communicationStepSize > 0.0)) {
        log_message(inst, fmi2Error, "fmi2DoStep: communicationStepSize must be > 0, not %.17g",
                    communicationStepSize);
        set_mode(inst, MODE_ERROR);
        return fmi2Error;
    }
    if (fabs(currentCommunicationPoint - t) > 1e-9 * (fabs(t) > 1.0 ? fabs(t) : 1.0)) {
        log_message(inst, fmi2Error,
                    "fmi2DoStep: currentCommunicationPoint is %.17g but the FMU is at time %.17g",
                    currentCommunicationPoint, t);
        set_mode(inst, MODE_ERROR);
        return fmi2Error;
    }
    status = model_do_step(inst->state, communicationStepSize, text, sizeof text);
    switch (status) {
    case MODEL_OK:
        header(inst)->time = currentCommunicationPoint + communicationStepSize;
        return fmi2OK;
    case MODEL_WARNING:
        header(inst)->time = currentCommunicationPoint + communicationStepSize;
        log_message(inst, fmi2Warning, "%s", text);
        return fmi2Warning;
    case MODEL_DISCARD:
        log_message(inst, fmi2Discard, "%s", text);
        set_mode(inst, MODE_STEP_FAILED);
        return fmi2Discard;
    case MODEL_ERROR:
        break;
    }
    log_message(inst, fmi2Error, "%s", text);
    set_mode(inst, MODE_ERROR);
    return fmi2Error;
}
#endif

fmi2Status fmi2CancelStep(fmi2Component c) {
    return unsupported(c, "fmi2CancelStep", "canRunAsynchronuously is false: no step is ever pending");
}

static int begin_status(const Instance *inst, const char *function, const void *value) {
    if (refuse_in_mode(inst, function, IN(MODE_STEP_COMPLETE) | IN(MODE_STEP_FAILED))) {
        return 0;
    }
    if (value == NULL) {
        log_message(inst, fmi2Error, "%s: value is NULL", function);
        return 0;
    }
    return 1;
}

static fmi2Status no_status(const Instance *inst, const char *function, fmi2StatusKind s) {
    log_message(inst, fmi2Discard, "%s: status kind %d is not available", function, (int)s);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    Instance *inst = c;
    if (inst == NULL || !begin_status(inst, "fmi2GetStatus", value)) {
        return fmi2Error;
    }
    return no_status(inst, "fmi2GetStatus", s);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *inst = c;
    if (inst == NULL || !begin_status(inst, "fmi2GetRealStatus", value)) {
        return fmi2Error;
    }
    if (s != fmi2LastSuccessfulTime) {
        return no_status(inst, "fmi2GetRealStatus", s);
    }
    *value = header(inst)->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    Instance *inst = c;
    if (inst == NULL || !begin_status(inst, "fmi2GetIntegerStatus", value)) {
        return fmi2Error;
    }
    return no_status(inst, "fmi2GetIntegerStatus", s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    Instance *inst = c;
    if (inst == NULL || !begin_status(inst, "fmi2GetBooleanStatus", value)) {
        return fmi2Error;
    }
    if (s != fmi2Terminated) {
        return no_status(inst, "fmi2GetBooleanStatus", s);
    }
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    Instance *inst = c;
    if (inst == NULL || !begin_status(inst, "fmi2GetStringStatus", value)) {
        return fmi2Error;
    }
    return no_status(inst, "fmi2GetStringStatus", s);
}
