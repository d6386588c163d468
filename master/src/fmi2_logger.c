/* The FMI 2.0 logger callback (fmi2CallbackLogger): formats the message and its arguments as
   printf does and passes the text to the master's Rust sink. */
#include <stdarg.h>
#include <stdio.h>

void sfjrm_master_record(void *environment, const char *instance, int status, const char *category,
                         const char *message);

void sfjrm_master_fmi2_logger(void *environment, const char *instance, int status, const char *category,
                              const char *message, ...) {
    char text[4096];
    va_list args;
    va_start(args, message);
    if (message == NULL) {
        text[0] = '\0';
    } else {
        vsnprintf(text, sizeof text, message, args);
    }
    va_end(args);
    sfjrm_master_record(environment, instance, status, category, text);
}
