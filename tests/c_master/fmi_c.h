/* What the C masters of tests/c_master/ share (cosim_driver.c, fmi3_master.c, hostile_subset.c,
 * sensor_driver.c); header-only, beside them, so that every compile command finds it as rk4.h is found.
 *
 * - The libraries: dlopen, dlsym, dlclose, dlerror of dlfcn.h (on _WIN32 the same names on LoadLibraryA,
 *   GetProcAddress and FreeLibrary), open_library (dlopen RTLD_NOW | RTLD_LOCAL, NULL on failure),
 *   load_library (exits 2 naming dlerror) and require_symbol (exits 2 naming the library and the symbol).
 * - The FMI 2.0 C types the masters use (fmi2TypesPlatform.h, fmi2FunctionTypes.h) and the FMI 3.0 ones
 *   (fmi3PlatformTypes.h, fmi3FunctionTypes.h), with the standard's names.
 * - The KEY=VALUE arguments: g_argc and g_argv (set by main), opt_arg (NULL when absent), arg (exits 2
 *   when absent), vr (the value reference given as PREFIX.NAME=VR).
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

static inline unsigned int vr(const char *prefix, const char *name) {
    char key[128];
    snprintf(key, sizeof key, "%s.%s", prefix, name);
    return (unsigned int)strtoul(arg(key), NULL, 10);
}

#endif
