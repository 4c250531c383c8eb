/* The interface between a test model (gain.c, counter.c) and the FMI shells
 * (fmi2_shell.c, fmi3_shell.c), which know nothing of the models' equations.
 *
 * A model keeps everything in one plain struct that begins with a StateHeader:
 * the values of all its variables (inputs, parameters, outputs), its internal
 * state, the FMI mode and the time. That struct *is* the FMU state: the shells
 * save it with memcpy (fmi2GetFMUstate / fmi3GetFMUState), serialize it as its
 * bytes, and check its magic and size when they read it back. Every struct is
 * laid out without padding, and is zeroed before use, so the same run gives the
 * same serialized bytes.
 *
 * Order of calls, from a shell:
 *   model_set_defaults  (fmi*Instantiate and fmi*Reset: every variable at its start value)
 *   model_calculate     (outputs from inputs and parameters: on a get in
 *                        Instantiated or Initialization Mode, and on leaving
 *                        Initialization Mode)
 *   model_do_step       (each doStep: either the whole step is taken, or, on
 *                        MODEL_DISCARD and MODEL_ERROR, the state is left as it was)
 *
 * The shells are built with -DFMI_VERSION=2 or 3 and these, from the
 * modelDescription.xml the binary is packed with (see build.py):
 *   MODEL_IDENTIFIER   the modelIdentifier, as a string literal
 *   MODEL_TOKEN        the guid (FMI 2.0) or instantiationToken (FMI 3.0)
 *   MODEL_CAN_GET_AND_SET_STATE, MODEL_CAN_SERIALIZE_STATE   0 or 1
 */
#ifndef SHIPLAND_TEST_MODEL_H
#define SHIPLAND_TEST_MODEL_H

#include <stddef.h>
#include <stdint.h>

#ifndef FMI_VERSION
#error "build with -DFMI_VERSION=2 or -DFMI_VERSION=3"
#endif

/* The buffer of a String variable in a state struct, its NUL included. */
#define MODEL_STRING_CAPACITY 64

typedef enum { VAR_REAL, VAR_INTEGER, VAR_BOOLEAN, VAR_STRING } VarType;

/* What may set a variable, and when (the FMI causality and variability). */
typedef enum {
    VAR_INDEPENDENT,     /* time (FMI 3.0 only): never set */
    VAR_INPUT,           /* set in any mode before Terminated */
    VAR_PARAMETER_FIXED, /* set only before Initialization Mode ends */
    VAR_PARAMETER_TUNABLE, /* also set in Step Mode */
    VAR_OUTPUT           /* never set */
} VarKind;

/* One variable as the importer sees it: a value reference and the place of its
 * value(s) in the model's state struct. Reals are doubles, Integers and
 * Booleans int32_t (a Boolean 0 or 1), Strings char[MODEL_STRING_CAPACITY]. */
typedef struct {
    const char *name;
    uint32_t value_reference;
    VarType type;
    VarKind kind;
    size_t offset; /* in the state struct */
    size_t count;  /* number of elements: 1, or an FMI 3.0 array's length */
} ModelVariable;

/* The first member of every model's state struct. 56 bytes, no padding. */
typedef struct {
    char magic[32]; /* "<modelIdentifier>/fmi<version>", zero padded */
    uint64_t size;  /* sizeof the whole state struct */
    uint64_t mode;  /* the shell's FMI mode, restored with the state */
    double time;
} StateHeader;

typedef enum { MODEL_OK, MODEL_WARNING, MODEL_DISCARD, MODEL_ERROR } ModelStatus;

/* Defined by each model. */
extern const ModelVariable MODEL_VARIABLES[];
extern const size_t MODEL_VARIABLE_COUNT;
extern const size_t MODEL_STATE_SIZE;

void model_set_defaults(void *state);
void model_calculate(void *state);
/* One communication step of length h from the header's time (the shell then
 * moves the time on). On anything but MODEL_OK it writes the message to log,
 * at most `capacity` bytes with its NUL. */
ModelStatus model_do_step(void *state, double h, char *message, size_t capacity);

#endif
