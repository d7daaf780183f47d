/* FMI 2.0 fmi2CallbackLogger of the host library (FMI 2.0 spec section 2.1.5).
 *
 * The logger an FMU calls is variadic: message is a printf format and the arguments follow.
 * This trampoline formats it with vsnprintf (into a stack buffer, or a heap buffer when the
 * message is longer) and forwards the finished, NUL-terminated text to the Rust sink
 * marths_log_sink(env, instance, status, category, text). NULL strings become "". */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

void marths_log_sink(void *env, const char *instance, int status, const char *category,
                     const char *text);

void marths_fmi2_logger(void *env, const char *instance, int status, const char *category,
                        const char *message, ...) {
    char small[1024];
    char *text = small;
    char *heap = NULL;
    va_list args;
    int n;
    if (message == NULL) {
        marths_log_sink(env, instance ? instance : "", status, category ? category : "", "");
        return;
    }
    va_start(args, message);
    n = vsnprintf(small, sizeof small, message, args);
    va_end(args);
    if (n < 0) {
        text = (char *)message; /* unformattable: pass the raw format string on */
    } else if ((size_t)n >= sizeof small) {
        heap = (char *)malloc((size_t)n + 1);
        if (heap != NULL) {
            va_start(args, message);
            vsnprintf(heap, (size_t)n + 1, message, args);
            va_end(args);
            text = heap;
        } /* else: the truncated stack copy is passed on */
    }
    marths_log_sink(env, instance ? instance : "", status, category ? category : "", text);
    free(heap);
}
