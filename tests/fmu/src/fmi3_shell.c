/* The FMI 3.0 Co-Simulation interface around a model of model.h: every function
 * of fmi3Functions.h is exported (Model Exchange and Scheduled Execution ones,
 * and what the capability flags leave out, return fmi3Error with a logged reason).
 *
 * The calling sequence is checked against the FMI 3.0 state machine, without
 * Event Mode (hasEventMode is false, so eventModeUsed must be false):
 * Instantiated -> fmi3EnterInitializationMode -> Initialization Mode ->
 * fmi3ExitInitializationMode -> Step Mode -> fmi3DoStep ... -> fmi3Terminate ->
 * Terminated; fmi3Reset goes back to Instantiated from anywhere. A doStep that
 * returns fmi3Discard leaves the FMU as it was before the call, still in Step
 * Mode (earlyReturn false, lastSuccessfulTime the current communication point);
 * one that returns fmi3Error leaves it in an error mode where only getting
 * values, the FMU state functions, fmi3Terminate, fmi3Reset and
 * fmi3FreeInstance are allowed; fmi3SetFMUState goes back to the mode the state
 * was saved in. A call in the wrong mode returns fmi3Error and changes nothing.
 *
 * Logging: with loggingOn false the logMessage callback is never called (as
 * the standard says), except to give the reason a fmi3Instantiate* failed; with
 * loggingOn, the categories that fmi3SetDebugLogging enabled (all of them
 * after instantiation, or with no categories given).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "model.h"

#ifndef MODEL_IDENTIFIER
#error "build with -DMODEL_IDENTIFIER=\"name\""
#endif
#ifndef MODEL_TOKEN
#error "build with -DMODEL_TOKEN=\"the instantiationToken of modelDescription.xml\""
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
    MODE_STEP,
    MODE_TERMINATED,
    MODE_ERROR
} Mode;

static const char *const MODE_NAMES[] = {
    "?", "Instantiated", "Initialization Mode", "Step Mode", "Terminated", "the error state",
};

/* The categories of modelDescription.xml's LogCategories, in this order. */
enum { LOG_EVENTS, LOG_WARNING, LOG_DISCARD, LOG_ERROR, LOG_CATEGORY_COUNT };
static const char *const LOG_CATEGORIES[LOG_CATEGORY_COUNT] = {
    "logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError",
};
#define ALL_CATEGORIES ((1u << LOG_CATEGORY_COUNT) - 1u)

typedef struct {
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log;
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

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void log_message(const Instance *inst, fmi3Status status, const char *format, ...) {
    int category = status == fmi3OK        ? LOG_EVENTS
                   : status == fmi3Warning ? LOG_WARNING
                   : status == fmi3Discard ? LOG_DISCARD
                                           : LOG_ERROR;
    char text[1024];
    va_list args;
    if (inst->log == NULL || !inst->logging_on || (inst->categories & (1u << category)) == 0) {
        return;
    }
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    inst->log(inst->environment, status, LOG_CATEGORIES[category], text);
}

static fmi3Status unsupported(fmi3Instance instance, const char *function, const char *why) {
    if (instance != NULL) {
        log_message(instance, fmi3Error, "%s: %s", function, why);
    }
    return fmi3Error;
}

#define NO_MODEL_EXCHANGE "this FMU implements Co-Simulation only, not Model Exchange"
#define NO_EVENT_MODE "hasEventMode is false: this FMU has no Event Mode"
#define NO_CLOCKS "this FMU has no clocks"

static int refuse_in_mode(const Instance *inst, const char *function, unsigned allowed) {
    Mode m = mode(inst);
    if ((allowed & (1u << m)) != 0) {
        return 0;
    }
    log_message(inst, fmi3Error, "%s must not be called in %s", function, MODE_NAMES[m]);
    return 1;
}

#define IN(m) (1u << (m))
#define ANY_MODE \
    (IN(MODE_INSTANTIATED) | IN(MODE_INITIALIZATION) | IN(MODE_STEP) | IN(MODE_TERMINATED) | IN(MODE_ERROR))

/* ---- common functions ------------------------------------------------- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    Instance *inst = instance;
    unsigned wanted = 0;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (nCategories > 0 && categories == NULL) {
        log_message(inst, fmi3Error, "fmi3SetDebugLogging: categories is NULL");
        return fmi3Error;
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
            log_message(inst, fmi3Error, "fmi3SetDebugLogging: unknown log category \"%s\"",
                        categories[i] != NULL ? categories[i] : "(null)");
            return fmi3Error;
        }
    }
    inst->logging_on = loggingOn;
    inst->categories = nCategories == 0 ? ALL_CATEGORIES : wanted;
    return fmi3OK;
}

static void set_defaults(Instance *inst) {
    memset(inst->state, 0, MODEL_STATE_SIZE);
    state_magic(header(inst)->magic);
    header(inst)->size = MODEL_STATE_SIZE;
    header(inst)->mode = MODE_INSTANTIATED;
    header(inst)->time = 0.0;
    model_set_defaults(inst->state);
}

static fmi3Instance refuse_instantiation(fmi3InstanceEnvironment environment,
                                         fmi3LogMessageCallback logMessage, const char *text) {
    if (logMessage != NULL) {
        logMessage(environment, fmi3Error, "logStatusError", text);
    }
    return NULL;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    return refuse_instantiation(instanceEnvironment, logMessage,
                                "fmi3InstantiateModelExchange: " NO_MODEL_EXCHANGE);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    Instance *inst;
    char text[1024];
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (instanceName == NULL || instanceName[0] == '\0') {
        return refuse_instantiation(instanceEnvironment, logMessage,
                                    "fmi3InstantiateCoSimulation: instanceName must not be empty");
    }
    if (instantiationToken == NULL || strcmp(instantiationToken, MODEL_TOKEN) != 0) {
        snprintf(text, sizeof text,
                 "fmi3InstantiateCoSimulation: instantiationToken \"%s\" does not match the binary's \"%s\"",
                 instantiationToken != NULL ? instantiationToken : "(null)", MODEL_TOKEN);
        return refuse_instantiation(instanceEnvironment, logMessage, text);
    }
    if (eventModeUsed) {
        return refuse_instantiation(instanceEnvironment, logMessage,
                                    "fmi3InstantiateCoSimulation: eventModeUsed must be false: " NO_EVENT_MODE);
    }
    if (nRequiredIntermediateVariables > 0) {
        return refuse_instantiation(instanceEnvironment, logMessage,
                                    "fmi3InstantiateCoSimulation: no variable has intermediateUpdate, "
                                    "so requiredIntermediateVariables must be empty");
    }
    inst = calloc(1, sizeof *inst);
    if (inst == NULL) {
        return NULL;
    }
    inst->state = calloc(1, MODEL_STATE_SIZE);
    if (inst->state == NULL) {
        free(inst);
        return NULL;
    }
    inst->environment = instanceEnvironment;
    inst->log = logMessage;
    inst->logging_on = loggingOn;
    inst->categories = ALL_CATEGORIES;
    set_defaults(inst);
    log_message(inst, fmi3OK, "%s instantiated", MODEL_IDENTIFIER);
    return inst;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    return refuse_instantiation(instanceEnvironment, logMessage,
                                "fmi3InstantiateScheduledExecution: this FMU implements Co-Simulation "
                                "only, not Scheduled Execution");
}

void fmi3FreeInstance(fmi3Instance instance) {
    Instance *inst = instance;
    if (inst == NULL) {
        return;
    }
    free(inst->state);
    free(inst);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    Instance *inst = instance;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (refuse_in_mode(inst, "fmi3EnterInitializationMode", IN(MODE_INSTANTIATED))) {
        return fmi3Error;
    }
    header(inst)->time = startTime;
    set_mode(inst, MODE_INITIALIZATION);
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Instance *inst = instance;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (refuse_in_mode(inst, "fmi3ExitInitializationMode", IN(MODE_INITIALIZATION))) {
        return fmi3Error;
    }
    model_calculate(inst->state);
    set_mode(inst, MODE_STEP);
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    return unsupported(instance, "fmi3EnterEventMode", NO_EVENT_MODE);
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    Instance *inst = instance;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (refuse_in_mode(inst, "fmi3Terminate", IN(MODE_STEP) | IN(MODE_ERROR))) {
        return fmi3Error;
    }
    set_mode(inst, MODE_TERMINATED);
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    Instance *inst = instance;
    if (inst == NULL) {
        return fmi3Error;
    }
    set_defaults(inst);
    return fmi3OK;
}

/* ---- getting and setting values --------------------------------------- */

static const char *const TYPE_NAMES[] = {"Float64", "Int32", "Boolean", "String"};

static const ModelVariable *find_variable(uint32_t vr) {
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++) {
        if (MODEL_VARIABLES[i].value_reference == vr) {
            return &MODEL_VARIABLES[i];
        }
    }
    return NULL;
}

/* The variable with value reference vr and the type asked for (a name from
 * TYPE_NAMES or any other FMI 3.0 type, which no variable has), or NULL (logged). */
static const ModelVariable *lookup(const Instance *inst, const char *function, fmi3ValueReference vr,
                                   const char *type) {
    const ModelVariable *v = find_variable(vr);
    if (v == NULL) {
        log_message(inst, fmi3Error, "%s: no variable has value reference %u", function, vr);
        return NULL;
    }
    if (strcmp(TYPE_NAMES[v->type], type) != 0) {
        log_message(inst, fmi3Error, "%s: value reference %u is the %s \"%s\", not a %s", function,
                    vr, TYPE_NAMES[v->type], v->name, type);
        return NULL;
    }
    return v;
}

static void *value_of(const Instance *inst, const ModelVariable *v) {
    return (char *)inst->state + v->offset;
}

/* Checks the value references of a get or set call: their type, and that they
 * hold nValues values in all. */
static int check_references(const Instance *inst, const char *function,
                            const fmi3ValueReference vr[], size_t nvr, const void *values,
                            size_t nValues, const char *type) {
    size_t total = 0;
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        log_message(inst, fmi3Error, "%s: valueReferences or values is NULL", function);
        return 0;
    }
    for (size_t i = 0; i < nvr; i++) {
        const ModelVariable *v = lookup(inst, function, vr[i], type);
        if (v == NULL) {
            return 0;
        }
        total += v->count;
    }
    if (total != nValues) {
        log_message(inst, fmi3Error, "%s: nValues is %zu but the value references hold %zu values",
                    function, nValues, total);
        return 0;
    }
    return 1;
}

/* In Instantiated and Initialization Mode the outputs follow the inputs at once. */
static int begin_get(Instance *inst, const char *function, const fmi3ValueReference vr[], size_t nvr,
                     const void *values, size_t nValues, const char *type) {
    if (refuse_in_mode(inst, function, ANY_MODE)) {
        return 0;
    }
    if (!check_references(inst, function, vr, nvr, values, nValues, type)) {
        return 0;
    }
    if (mode(inst) == MODE_INSTANTIATED || mode(inst) == MODE_INITIALIZATION) {
        model_calculate(inst->state);
    }
    return 1;
}

static int settable(const Instance *inst, const char *function, const ModelVariable *v) {
    Mode m = mode(inst);
    switch (v->kind) {
    case VAR_INPUT:
    case VAR_PARAMETER_TUNABLE:
        if (m == MODE_INSTANTIATED || m == MODE_INITIALIZATION || m == MODE_STEP) {
            return 1;
        }
        break;
    case VAR_PARAMETER_FIXED:
        if (m == MODE_INSTANTIATED || m == MODE_INITIALIZATION) {
            return 1;
        }
        log_message(inst, fmi3Error,
                    "%s: \"%s\" (value reference %u) is a fixed parameter: it can only be set "
                    "before fmi3ExitInitializationMode",
                    function, v->name, v->value_reference);
        return 0;
    case VAR_OUTPUT:
        log_message(inst, fmi3Error, "%s: \"%s\" (value reference %u) is an output and cannot be set",
                    function, v->name, v->value_reference);
        return 0;
    case VAR_INDEPENDENT:
        log_message(inst, fmi3Error,
                    "%s: \"%s\" (value reference %u) is the independent variable and cannot be set",
                    function, v->name, v->value_reference);
        return 0;
    }
    log_message(inst, fmi3Error, "%s: \"%s\" (value reference %u) cannot be set in %s", function,
                v->name, v->value_reference, MODE_NAMES[m]);
    return 0;
}

static int begin_set(const Instance *inst, const char *function, const fmi3ValueReference vr[],
                     size_t nvr, const void *values, size_t nValues, const char *type) {
    if (refuse_in_mode(inst, function, IN(MODE_INSTANTIATED) | IN(MODE_INITIALIZATION) | IN(MODE_STEP))) {
        return 0;
    }
    if (!check_references(inst, function, vr, nvr, values, nValues, type)) {
        return 0;
    }
    for (size_t i = 0; i < nvr; i++) {
        if (!settable(inst, function, find_variable(vr[i]))) {
            return 0;
        }
    }
    return 1;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    Instance *inst = instance;
    size_t k = 0;
    if (inst == NULL || !begin_get(inst, "fmi3GetFloat64", valueReferences, nValueReferences, values,
                                   nValues, "Float64")) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        const ModelVariable *v = find_variable(valueReferences[i]);
        const double *p = value_of(inst, v);
        for (size_t j = 0; j < v->count; j++) {
            values[k++] = p[j];
        }
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues) {
    Instance *inst = instance;
    size_t k = 0;
    if (inst == NULL || !begin_get(inst, "fmi3GetInt32", valueReferences, nValueReferences, values,
                                   nValues, "Int32")) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        const ModelVariable *v = find_variable(valueReferences[i]);
        const int32_t *p = value_of(inst, v);
        for (size_t j = 0; j < v->count; j++) {
            values[k++] = p[j];
        }
    }
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Boolean values[], size_t nValues) {
    Instance *inst = instance;
    size_t k = 0;
    if (inst == NULL || !begin_get(inst, "fmi3GetBoolean", valueReferences, nValueReferences, values,
                                   nValues, "Boolean")) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        const ModelVariable *v = find_variable(valueReferences[i]);
        const int32_t *p = value_of(inst, v);
        for (size_t j = 0; j < v->count; j++) {
            values[k++] = p[j] != 0;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, fmi3String values[], size_t nValues) {
    Instance *inst = instance;
    if (inst == NULL || !begin_get(inst, "fmi3GetString", valueReferences, nValueReferences, values,
                                   nValues, "String")) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        values[i] = value_of(inst, find_variable(valueReferences[i]));
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
    Instance *inst = instance;
    size_t k = 0;
    if (inst == NULL || !begin_set(inst, "fmi3SetFloat64", valueReferences, nValueReferences, values,
                                   nValues, "Float64")) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        const ModelVariable *v = find_variable(valueReferences[i]);
        double *p = value_of(inst, v);
        for (size_t j = 0; j < v->count; j++) {
            p[j] = values[k++];
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues) {
    Instance *inst = instance;
    size_t k = 0;
    if (inst == NULL || !begin_set(inst, "fmi3SetInt32", valueReferences, nValueReferences, values,
                                   nValues, "Int32")) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        const ModelVariable *v = find_variable(valueReferences[i]);
        int32_t *p = value_of(inst, v);
        for (size_t j = 0; j < v->count; j++) {
            p[j] = values[k++];
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Boolean values[], size_t nValues) {
    Instance *inst = instance;
    size_t k = 0;
    if (inst == NULL || !begin_set(inst, "fmi3SetBoolean", valueReferences, nValueReferences, values,
                                   nValues, "Boolean")) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        const ModelVariable *v = find_variable(valueReferences[i]);
        int32_t *p = value_of(inst, v);
        for (size_t j = 0; j < v->count; j++) {
            p[j] = values[k++] ? 1 : 0;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const fmi3String values[], size_t nValues) {
    Instance *inst = instance;
    if (inst == NULL || !begin_set(inst, "fmi3SetString", valueReferences, nValueReferences, values,
                                   nValues, "String")) {
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        if (values[i] == NULL || strlen(values[i]) >= MODEL_STRING_CAPACITY) {
            log_message(inst, fmi3Error, "fmi3SetString: \"%s\" takes a string of at most %d bytes",
                        find_variable(valueReferences[i])->name, MODEL_STRING_CAPACITY - 1);
            return fmi3Error;
        }
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        char *p = value_of(inst, find_variable(valueReferences[i]));
        memset(p, 0, MODEL_STRING_CAPACITY);
        strcpy(p, values[i]);
    }
    return fmi3OK;
}

/* The types no variable of these models has: any value reference is refused. */
static fmi3Status no_variables_of_type(fmi3Instance instance, const char *function,
                                       const fmi3ValueReference vr[], size_t nvr, const char *type) {
    Instance *inst = instance;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (nvr == 0) {
        return fmi3OK;
    }
    if (vr == NULL) {
        log_message(inst, fmi3Error, "%s: valueReferences is NULL", function);
        return fmi3Error;
    }
    lookup(inst, function, vr[0], type);
    return fmi3Error;
}

#define NO_VARIABLES_OF_TYPE(function, type, ctype, qualifier)                                     \
    fmi3Status function(fmi3Instance instance, const fmi3ValueReference valueReferences[],         \
                        size_t nValueReferences, qualifier ctype values[], size_t nValues) {       \
        (void)values;                                                                              \
        (void)nValues;                                                                             \
        return no_variables_of_type(instance, #function, valueReferences, nValueReferences, type); \
    }

NO_VARIABLES_OF_TYPE(fmi3GetFloat32, "Float32", fmi3Float32, )
NO_VARIABLES_OF_TYPE(fmi3GetInt8, "Int8", fmi3Int8, )
NO_VARIABLES_OF_TYPE(fmi3GetUInt8, "UInt8", fmi3UInt8, )
NO_VARIABLES_OF_TYPE(fmi3GetInt16, "Int16", fmi3Int16, )
NO_VARIABLES_OF_TYPE(fmi3GetUInt16, "UInt16", fmi3UInt16, )
NO_VARIABLES_OF_TYPE(fmi3GetUInt32, "UInt32", fmi3UInt32, )
NO_VARIABLES_OF_TYPE(fmi3GetInt64, "Int64", fmi3Int64, )
NO_VARIABLES_OF_TYPE(fmi3GetUInt64, "UInt64", fmi3UInt64, )
NO_VARIABLES_OF_TYPE(fmi3SetFloat32, "Float32", fmi3Float32, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt8, "Int8", fmi3Int8, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt8, "UInt8", fmi3UInt8, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt16, "Int16", fmi3Int16, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt16, "UInt16", fmi3UInt16, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt32, "UInt32", fmi3UInt32, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt64, "Int64", fmi3Int64, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt64, "UInt64", fmi3UInt64, const)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues) {
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return no_variables_of_type(instance, "fmi3GetBinary", valueReferences, nValueReferences, "Binary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[], const fmi3Binary values[],
                         size_t nValues) {
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return no_variables_of_type(instance, "fmi3SetBinary", valueReferences, nValueReferences, "Binary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[]) {
    (void)values;
    return no_variables_of_type(instance, "fmi3GetClock", valueReferences, nValueReferences, "Clock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[]) {
    (void)values;
    return no_variables_of_type(instance, "fmi3SetClock", valueReferences, nValueReferences, "Clock");
}

/* ---- variable dependencies and derivatives ----------------------------- */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies",
                       "providesPerElementDependencies is false");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetVariableDependencies", "providesPerElementDependencies is false");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives is false");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetAdjointDerivative", "providesAdjointDerivatives is false");
}

/* ---- FMU state -------------------------------------------------------- */

#define NO_STATE MODEL_IDENTIFIER " cannot save or restore its state (canGetAndSetFMUState is false)"
#define NO_SERIALIZE MODEL_IDENTIFIER " cannot serialize its state (canSerializeFMUState is false)"

static int valid_state(const Instance *inst, const char *function, const void *bytes) {
    StateHeader h;
    char magic[32];
    memcpy(&h, bytes, sizeof h);
    state_magic(magic);
    if (memcmp(h.magic, magic, sizeof magic) != 0 || h.size != MODEL_STATE_SIZE) {
        log_message(inst, fmi3Error, "%s: not a state of %s (FMI 3.0)", function, MODEL_IDENTIFIER);
        return 0;
    }
    if (h.mode < MODE_INSTANTIATED || h.mode > MODE_ERROR) {
        log_message(inst, fmi3Error, "%s: the state holds an unknown mode %llu", function,
                    (unsigned long long)h.mode);
        return 0;
    }
    for (size_t i = 0; i < MODEL_VARIABLE_COUNT; i++) {
        const ModelVariable *v = &MODEL_VARIABLES[i];
        if (v->type == VAR_STRING &&
            memchr((const char *)bytes + v->offset, '\0', MODEL_STRING_CAPACITY) == NULL) {
            log_message(inst, fmi3Error, "%s: the string \"%s\" in the state is not terminated",
                        function, v->name);
            return 0;
        }
    }
    return 1;
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    Instance *inst = instance;
    if (!MODEL_CAN_GET_AND_SET_STATE) {
        return unsupported(instance, "fmi3GetFMUState", NO_STATE);
    }
    if (inst == NULL) {
        return fmi3Error;
    }
    if (FMUState == NULL) {
        log_message(inst, fmi3Error, "fmi3GetFMUState: FMUState is NULL");
        return fmi3Error;
    }
    if (*FMUState == NULL) {
        *FMUState = malloc(MODEL_STATE_SIZE);
        if (*FMUState == NULL) {
            log_message(inst, fmi3Error, "fmi3GetFMUState: out of memory");
            return fmi3Error;
        }
    }
    memcpy(*FMUState, inst->state, MODEL_STATE_SIZE);
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    Instance *inst = instance;
    if (!MODEL_CAN_GET_AND_SET_STATE) {
        return unsupported(instance, "fmi3SetFMUState", NO_STATE);
    }
    if (inst == NULL) {
        return fmi3Error;
    }
    if (FMUState == NULL) {
        log_message(inst, fmi3Error, "fmi3SetFMUState: FMUState is NULL");
        return fmi3Error;
    }
    if (!valid_state(inst, "fmi3SetFMUState", FMUState)) {
        return fmi3Error;
    }
    memcpy(inst->state, FMUState, MODEL_STATE_SIZE);
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    if (!MODEL_CAN_GET_AND_SET_STATE) {
        return unsupported(instance, "fmi3FreeFMUState", NO_STATE);
    }
    if (instance == NULL) {
        return fmi3Error;
    }
    if (FMUState != NULL) {
        free(*FMUState);
        *FMUState = NULL;
    }
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    Instance *inst = instance;
    if (!MODEL_CAN_SERIALIZE_STATE) {
        return unsupported(instance, "fmi3SerializedFMUStateSize", NO_SERIALIZE);
    }
    if (inst == NULL) {
        return fmi3Error;
    }
    if (FMUState == NULL || size == NULL) {
        log_message(inst, fmi3Error, "fmi3SerializedFMUStateSize: FMUState or size is NULL");
        return fmi3Error;
    }
    *size = MODEL_STATE_SIZE;
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    Instance *inst = instance;
    if (!MODEL_CAN_SERIALIZE_STATE) {
        return unsupported(instance, "fmi3SerializeFMUState", NO_SERIALIZE);
    }
    if (inst == NULL) {
        return fmi3Error;
    }
    if (FMUState == NULL || serializedState == NULL) {
        log_message(inst, fmi3Error, "fmi3SerializeFMUState: FMUState or serializedState is NULL");
        return fmi3Error;
    }
    if (size < MODEL_STATE_SIZE) {
        log_message(inst, fmi3Error,
                    "fmi3SerializeFMUState: a buffer of %zu bytes is too small for the state's %zu",
                    size, MODEL_STATE_SIZE);
        return fmi3Error;
    }
    memcpy(serializedState, FMUState, MODEL_STATE_SIZE);
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    Instance *inst = instance;
    if (!MODEL_CAN_SERIALIZE_STATE) {
        return unsupported(instance, "fmi3DeserializeFMUState", NO_SERIALIZE);
    }
    if (inst == NULL) {
        return fmi3Error;
    }
    if (serializedState == NULL || FMUState == NULL) {
        log_message(inst, fmi3Error, "fmi3DeserializeFMUState: serializedState or FMUState is NULL");
        return fmi3Error;
    }
    if (size != MODEL_STATE_SIZE) {
        log_message(inst, fmi3Error,
                    "fmi3DeserializeFMUState: %zu bytes given, a serialized state of %s has %zu",
                    size, MODEL_IDENTIFIER, MODEL_STATE_SIZE);
        return fmi3Error;
    }
    if (!valid_state(inst, "fmi3DeserializeFMUState", serializedState)) {
        return fmi3Error;
    }
    if (*FMUState == NULL) {
        *FMUState = malloc(MODEL_STATE_SIZE);
        if (*FMUState == NULL) {
            log_message(inst, fmi3Error, "fmi3DeserializeFMUState: out of memory");
            return fmi3Error;
        }
    }
    memcpy(*FMUState, serializedState, MODEL_STATE_SIZE);
    return fmi3OK;
}

/* ---- configuration, clocks and discrete states: not implemented -------- */

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    return unsupported(instance, "fmi3EnterConfigurationMode", "this FMU has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    return unsupported(instance, "fmi3ExitConfigurationMode", "this FMU has no structural parameters");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalDecimal", NO_CLOCKS);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalFraction", NO_CLOCKS);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return unsupported(instance, "fmi3GetShiftDecimal", NO_CLOCKS);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3GetShiftFraction", NO_CLOCKS);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    return unsupported(instance, "fmi3SetIntervalDecimal", NO_CLOCKS);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3SetIntervalFraction", NO_CLOCKS);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return unsupported(instance, "fmi3SetShiftDecimal", NO_CLOCKS);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3SetShiftFraction", NO_CLOCKS);
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    return unsupported(instance, "fmi3EvaluateDiscreteStates", NO_EVENT_MODE);
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate;
    (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined;
    (void)nextEventTime;
    return unsupported(instance, "fmi3UpdateDiscreteStates", NO_EVENT_MODE);
}

/* ---- Model Exchange: not implemented ---------------------------------- */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    return unsupported(instance, "fmi3EnterContinuousTimeMode", NO_MODEL_EXCHANGE);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    return unsupported(instance, "fmi3CompletedIntegratorStep", NO_MODEL_EXCHANGE);
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    (void)time;
    return unsupported(instance, "fmi3SetTime", NO_MODEL_EXCHANGE);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    (void)continuousStates;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3SetContinuousStates", NO_MODEL_EXCHANGE);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    (void)derivatives;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetContinuousStateDerivatives", NO_MODEL_EXCHANGE);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators) {
    (void)eventIndicators;
    (void)nEventIndicators;
    return unsupported(instance, "fmi3GetEventIndicators", NO_MODEL_EXCHANGE);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    (void)continuousStates;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetContinuousStates", NO_MODEL_EXCHANGE);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    (void)nominals;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetNominalsOfContinuousStates", NO_MODEL_EXCHANGE);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    (void)nEventIndicators;
    return unsupported(instance, "fmi3GetNumberOfEventIndicators", NO_MODEL_EXCHANGE);
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetNumberOfContinuousStates", NO_MODEL_EXCHANGE);
}

/* ---- Co-Simulation ---------------------------------------------------- */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    return unsupported(instance, "fmi3EnterStepMode",
                       NO_EVENT_MODE ", fmi3ExitInitializationMode enters Step Mode");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    return unsupported(instance, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

#ifndef OMIT_DOSTEP
fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    Instance *inst = instance;
    double t;
    char text[512] = "";
    ModelStatus status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (refuse_in_mode(inst, "fmi3DoStep", IN(MODE_STEP))) {
        return fmi3Error;
    }
    if (eventHandlingNeeded == NULL || terminateSimulation == NULL || earlyReturn == NULL ||
        lastSuccessfulTime == NULL) {
        log_message(inst, fmi3Error, "fmi3DoStep: an output argument is NULL");
        return fmi3Error;
    }
    t = header(inst)->time;
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = t;
    if (!(communicationStepSize > 0.0)) {
        log_message(inst, fmi3Error, "fmi3DoStep: communicationStepSize must be > 0, not %.17g",
                    communicationStepSize);
        set_mode(inst, MODE_ERROR);
        return fmi3Error;
    }
    if (fabs(currentCommunicationPoint - t) > 1e-9 * (fabs(t) > 1.0 ? fabs(t) : 1.0)) {
        log_message(inst, fmi3Error,
                    "fmi3DoStep: currentCommunicationPoint is %.17g but the FMU is at time %.17g",
                    currentCommunicationPoint, t);
        set_mode(inst, MODE_ERROR);
        return fmi3Error;
    }
    status = model_do_step(inst->state, communicationStepSize, text, sizeof text);
    switch (status) {
    case MODEL_OK:
        header(inst)->time = currentCommunicationPoint + communicationStepSize;
        *lastSuccessfulTime = header(inst)->time;
        return fmi3OK;
    case MODEL_WARNING:
        header(inst)->time = currentCommunicationPoint + communicationStepSize;
        *lastSuccessfulTime = header(inst)->time;
        log_message(inst, fmi3Warning, "%s", text);
        return fmi3Warning;
    case MODEL_DISCARD:
        log_message(inst, fmi3Discard, "%s", text);
        return fmi3Discard;
    case MODEL_ERROR:
        break;
    }
    log_message(inst, fmi3Error, "%s", text);
    set_mode(inst, MODE_ERROR);
    return fmi3Error;
}
#endif

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference;
    (void)activationTime;
    return unsupported(instance, "fmi3ActivateModelPartition",
                       "this FMU implements Co-Simulation only, not Scheduled Execution");
}
