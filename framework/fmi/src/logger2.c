/*
 * FMI 2.0's logger callback is variadic, like printf (FMI 2.0 standard, section
 * 2.1.5, fmi2CallbackLogger): the message is a format, and its arguments follow.
 * Rust cannot define a variadic function on its stable compiler, so this one
 * formats the message with vsnprintf and hands the text to shipland's log sink.
 *
 * The component environment given to the FMU is a shipland_fmi2_env: the sink and
 * the function that takes a line into it.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*shipland_fmi2_take)(void *sink, int status, const char *category, const char *text);

typedef struct {
    shipland_fmi2_take take;
    void *sink;
} shipland_fmi2_env;

void shipland_fmi2_logger(void *env, const char *instance, int status, const char *category,
                          const char *message, ...) {
    shipland_fmi2_env *e = (shipland_fmi2_env *)env;
    char small[1024];
    va_list args, again;
    int n;
    (void)instance;
    if (e == NULL || e->take == NULL) {
        return;
    }
    if (message == NULL) {
        e->take(e->sink, status, category, "");
        return;
    }
    va_start(args, message);
    va_copy(again, args);
    n = vsnprintf(small, sizeof small, message, args);
    va_end(args);
    if (n < 0) {
        /* Not a format this C library can expand: the message as written. */
        e->take(e->sink, status, category, message);
    } else if ((size_t)n < sizeof small) {
        e->take(e->sink, status, category, small);
    } else {
        char *big = (char *)malloc((size_t)n + 1);
        if (big != NULL) {
            vsnprintf(big, (size_t)n + 1, message, again);
            e->take(e->sink, status, category, big);
            free(big);
        } else {
            e->take(e->sink, status, category, small);
        }
    }
    va_end(again);
}
