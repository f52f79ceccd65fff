/* What both native hosts of this folder need of the FMI 2.0 C API: the types of the functions they
 * call, the callback structure and a logger that prints to stderr, and `fmi2_symbol`, which looks
 * a function up in a loaded FMU binary and exits with status 2 when the binary lacks it.
 * Written from the FMI 2.0 standard's fmi2FunctionTypes.h signatures, reduced to what is used.
 */
#ifndef TECS_COSIM_FMI2_API_H
#define TECS_COSIM_FMI2_API_H

#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *fmi2Component;
typedef int fmi2Status;
typedef void (*Logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void *stepFinished;
    void *componentEnvironment;
} Callbacks;

typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
typedef fmi2Status (*Setup)(fmi2Component, int, double, double, int, double);
typedef fmi2Status (*Call)(fmi2Component);
typedef fmi2Status (*DoStep)(fmi2Component, double, double, int);
typedef fmi2Status (*SetReal)(fmi2Component, const unsigned *, size_t, const double *);
typedef fmi2Status (*GetReal)(fmi2Component, const unsigned *, size_t, double *);
typedef fmi2Status (*SetBoolean)(fmi2Component, const unsigned *, size_t, const int *);
typedef void (*Free)(fmi2Component);

/* The FMU's log messages, one line each on stderr: [instance status] message. */
static void fmi2_logger(void *env, const char *name, fmi2Status status, const char *category, const char *message, ...) {
    (void)env; (void)category;
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s %d] ", name, status);
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

static void *fmi2_symbol(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) { fprintf(stderr, "no %s\n", name); exit(2); }
    return f;
}

#endif
