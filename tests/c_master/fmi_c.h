/* What the C masters of tests/c_master/ share (cosim_driver.c, fmi3_master.c, hostile_subset.c,
 * sensor_driver.c); header-only, beside them, so that every compile command finds it as rk4.h is found.
 *
 * - The libraries: dlopen, dlsym, dlclose, dlerror of dlfcn.h (on _WIN32 the same names on LoadLibraryA,
 *   GetProcAddress and FreeLibrary), open_library (dlopen RTLD_NOW | RTLD_LOCAL, NULL on failure),
 *   load_library (exits 2 naming dlerror) and require_symbol (exits 2 naming the library and the symbol).
 * - The FMI 2.0 C types the masters use (fmi2TypesPlatform.h, fmi2FunctionTypes.h) and the FMI 3.0 ones
 *   (fmi3PlatformTypes.h, fmi3FunctionTypes.h), with the standard's names; FMI2_FUNCTIONS(X), the FMI 2.0
 *   functions the masters call as X(Name, return type, parameters), and FMI2_MEMBER, the member
 *   (*Name)(parameters) of a table of them.
 * - The KEY=VALUE arguments: g_argc and g_argv (set by main), opt_arg (NULL when absent), arg (exits 2
 *   when absent), arg_of (the argument PREFIX.NAME), vr (the value reference given as PREFIX.NAME=VR); run_mode, a main of modes: it sets
 *   g_argc and g_argv and runs the Mode that mode=NAME names (an unknown one exits 2).
 * - log_message3: an FMI 3.0 logger to stderr, "[ENV] STATUS CATEGORY: MESSAGE".
 *
 * A program defines FMI_C_PROGRAM, its name, before including this: it begins every message above.
 */
#ifndef FMI_C_H
#define FMI_C_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef FMI_C_PROGRAM
#error "define FMI_C_PROGRAM (the program's name, for its messages) before including fmi_c.h"
#endif

/* ---- the libraries ---- */
#ifdef _WIN32
#include <windows.h>
/* What these masters use of dlfcn.h, on LoadLibrary and GetProcAddress. */
#define RTLD_NOW 0
#define RTLD_LOCAL 0
static inline void *dlopen(const char *path, int flags) { (void)flags; return (void *)LoadLibraryA(path); }
static inline void *dlsym(void *lib, const char *name) { return (void *)GetProcAddress((HMODULE)lib, name); }
static inline int dlclose(void *lib) { return !FreeLibrary((HMODULE)lib); }
static inline const char *dlerror(void) {
    static char text[32];
    snprintf(text, sizeof text, "LoadLibrary error %lu", (unsigned long)GetLastError());
    return text;
}
#else
#include <dlfcn.h>
#endif

static inline void *open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }

static inline void *load_library(const char *path) {
    void *lib = open_library(path);
    if (!lib) {
        fprintf(stderr, FMI_C_PROGRAM ": dlopen: %s\n", dlerror());
        exit(2);
    }
    return lib;
}

static inline void *require_symbol(void *lib, const char *label, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, FMI_C_PROGRAM ": %s: no symbol %s\n", label, name);
        exit(2);
    }
    return p;
}

/* ---- FMI 2.0 ---- */
typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Boolean;
typedef int fmi2Status;
enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending };
typedef struct {
    fmi2Boolean newDiscreteStatesNeeded, terminateSimulation, nominalsOfContinuousStatesChanged,
        valuesOfContinuousStatesChanged, nextEventTimeDefined;
    double nextEventTime;
} fmi2EventInfo;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

#define FMI2_FUNCTIONS(X)                                                                                       \
    X(Instantiate, fmi2Component,                                                                              \
      (const char *, int, const char *, const char *, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean)) \
    X(FreeInstance, void, (fmi2Component))                                                                     \
    X(SetDebugLogging, fmi2Status, (fmi2Component, fmi2Boolean, size_t, const char *const *))                  \
    X(SetupExperiment, fmi2Status, (fmi2Component, fmi2Boolean, double, double, fmi2Boolean, double))          \
    X(EnterInitializationMode, fmi2Status, (fmi2Component))                                                    \
    X(ExitInitializationMode, fmi2Status, (fmi2Component))                                                     \
    X(Terminate, fmi2Status, (fmi2Component))                                                                  \
    X(Reset, fmi2Status, (fmi2Component))                                                                      \
    X(GetReal, fmi2Status, (fmi2Component, const fmi2ValueReference *, size_t, double *))                      \
    X(SetReal, fmi2Status, (fmi2Component, const fmi2ValueReference *, size_t, const double *))                \
    X(GetInteger, fmi2Status, (fmi2Component, const fmi2ValueReference *, size_t, int *))                      \
    X(SetInteger, fmi2Status, (fmi2Component, const fmi2ValueReference *, size_t, const int *))                \
    X(GetBoolean, fmi2Status, (fmi2Component, const fmi2ValueReference *, size_t, fmi2Boolean *))              \
    X(SetBoolean, fmi2Status, (fmi2Component, const fmi2ValueReference *, size_t, const fmi2Boolean *))        \
    X(GetString, fmi2Status, (fmi2Component, const fmi2ValueReference *, size_t, const char **))               \
    X(SetString, fmi2Status, (fmi2Component, const fmi2ValueReference *, size_t, const char *const *))         \
    X(GetFMUstate, fmi2Status, (fmi2Component, fmi2FMUstate *))                                                \
    X(SetFMUstate, fmi2Status, (fmi2Component, fmi2FMUstate))                                                  \
    X(FreeFMUstate, fmi2Status, (fmi2Component, fmi2FMUstate *))                                               \
    X(SerializedFMUstateSize, fmi2Status, (fmi2Component, fmi2FMUstate, size_t *))                             \
    X(SerializeFMUstate, fmi2Status, (fmi2Component, fmi2FMUstate, char *, size_t))                            \
    X(DeSerializeFMUstate, fmi2Status, (fmi2Component, const char *, size_t, fmi2FMUstate *))                  \
    X(GetDirectionalDerivative, fmi2Status,                                                                    \
      (fmi2Component, const fmi2ValueReference *, size_t, const fmi2ValueReference *, size_t, const double *,  \
       double *))                                                                                              \
    /* co-simulation */                                                                                        \
    X(SetRealInputDerivatives, fmi2Status,                                                                     \
      (fmi2Component, const fmi2ValueReference *, size_t, const int *, const double *))                        \
    X(GetRealOutputDerivatives, fmi2Status, (fmi2Component, const fmi2ValueReference *, size_t, const int *,   \
                                             double *))                                                        \
    X(DoStep, fmi2Status, (fmi2Component, double, double, fmi2Boolean))                                        \
    X(CancelStep, fmi2Status, (fmi2Component))                                                                 \
    X(GetStatus, fmi2Status, (fmi2Component, int, fmi2Status *))                                               \
    X(GetRealStatus, fmi2Status, (fmi2Component, int, double *))                                               \
    X(GetIntegerStatus, fmi2Status, (fmi2Component, int, int *))                                               \
    X(GetBooleanStatus, fmi2Status, (fmi2Component, int, fmi2Boolean *))                                       \
    X(GetStringStatus, fmi2Status, (fmi2Component, int, const char **))                                        \
    /* model exchange */                                                                                       \
    X(EnterEventMode, fmi2Status, (fmi2Component))                                                             \
    X(NewDiscreteStates, fmi2Status, (fmi2Component, fmi2EventInfo *))                                         \
    X(EnterContinuousTimeMode, fmi2Status, (fmi2Component))                                                    \
    X(CompletedIntegratorStep, fmi2Status, (fmi2Component, fmi2Boolean, fmi2Boolean *, fmi2Boolean *))         \
    X(SetTime, fmi2Status, (fmi2Component, double))                                                            \
    X(SetContinuousStates, fmi2Status, (fmi2Component, const double *, size_t))                                \
    X(GetDerivatives, fmi2Status, (fmi2Component, double *, size_t))                                           \
    X(GetEventIndicators, fmi2Status, (fmi2Component, double *, size_t))                                       \
    X(GetContinuousStates, fmi2Status, (fmi2Component, double *, size_t))                                      \
    X(GetNominalsOfContinuousStates, fmi2Status, (fmi2Component, double *, size_t))
#define FMI2_MEMBER(name, ret, params) ret(*name) params;

/* ---- FMI 3.0 ---- */
typedef void *fmi3Instance;
typedef void *fmi3FMUState;
typedef unsigned int fmi3ValueReference;
typedef bool fmi3Boolean;
typedef int fmi3Status;
typedef void (*fmi3LogMessageCallback)(void *, fmi3Status, const char *, const char *);

static inline void log_message3(void *env, fmi3Status status, const char *category, const char *message) {
    fprintf(stderr, "[%s] %d %s: %s\n", env ? (const char *)env : "?", status, category ? category : "?",
            message ? message : "(NULL)");
}

/* ---- the KEY=VALUE arguments ---- */
static int g_argc;
static char **g_argv;

static inline const char *opt_arg(const char *key) {
    size_t n = strlen(key);
    for (int i = 1; i < g_argc; i++)
        if (strncmp(g_argv[i], key, n) == 0 && g_argv[i][n] == '=') return g_argv[i] + n + 1;
    return NULL;
}

static inline const char *arg(const char *key) {
    const char *v = opt_arg(key);
    if (!v) {
        fprintf(stderr, FMI_C_PROGRAM ": missing argument %s=...\n", key);
        exit(2);
    }
    return v;
}

/* The argument PREFIX.NAME=VALUE (arg: exits 2 when absent). */
static inline const char *arg_of(const char *prefix, const char *name) {
    char key[128];
    snprintf(key, sizeof key, "%s.%s", prefix, name);
    return arg(key);
}

static inline unsigned int vr(const char *prefix, const char *name) {
    return (unsigned int)strtoul(arg_of(prefix, name), NULL, 10);
}

typedef struct {
    const char *name;
    int (*run)(void);
} Mode;

/* modes ends with {NULL, NULL}. */
static inline int run_mode(int argc, char **argv, const Mode *modes) {
    g_argc = argc;
    g_argv = argv;
    const char *mode = arg("mode");
    for (; modes->name; modes++)
        if (strcmp(mode, modes->name) == 0) return modes->run();
    fprintf(stderr, FMI_C_PROGRAM ": unknown mode %s\n", mode);
    return 2;
}

#endif
