/* The fmi2CallbackLogger handed to every FMU. The FMI 2.0 logger is printf-like and variadic,
 * which stable Rust cannot implement, so this shim formats the message and forwards the five
 * plain arguments to the Rust side (harness_log_message in src/fmu/logger.rs). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

extern void harness_log_message(void *env, const char *instance, unsigned int status,
                                const char *category, const char *message);

void harness_fmi2_logger(void *env, const char *instance, unsigned int status,
                         const char *category, const char *message, ...) {
    char small[1024];
    va_list args, again;
    if (message == NULL) {
        harness_log_message(env, instance, status, category, "(null message)");
        return;
    }
    va_start(args, message);
    va_copy(again, args);
    int n = vsnprintf(small, sizeof small, message, args);
    va_end(args);
    if (n < 0) {
        harness_log_message(env, instance, status, category, message);
    } else if ((size_t)n < sizeof small) {
        harness_log_message(env, instance, status, category, small);
    } else {
        char *big = malloc((size_t)n + 1);
        if (big != NULL) {
            vsnprintf(big, (size_t)n + 1, message, again);
            harness_log_message(env, instance, status, category, big);
            free(big);
        } else {
            harness_log_message(env, instance, status, category, small);
        }
    }
    va_end(again);
}
