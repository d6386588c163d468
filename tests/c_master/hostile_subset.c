/* A subset of the hostile-caller cases of tests/support/hostile/, in C, so that they run against
 * the win64 DLLs under Wine as well as against the linux64 libraries (tests/c_master/test_win64.py):
 * NULL pointers, calls in the wrong state, non-finite and bad step sizes and values, FMU-state
 * pointers that are not states, and corrupt serialized states.
 *
 *   hostile_subset case=NAME lib=PATH guid=GUID in=VR out=VR param=VR
 *
 * Cases: null, state, step, values, pointers, corrupt. Each refused call must return fmi2Error,
 * log an Error message naming the function, and leave the instance unchanged (its serialized
 * FMU state is the same bytes before and after); a later allowed call must succeed. Prints
 * "ok NAME K" (K refused calls checked) and exits 0; any broken expectation prints it and exits 1.
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#define FMI_C_PROGRAM "hostile_subset"
#include "fmi_c.h"

static struct {
    FMI2_FUNCTIONS(FMI2_MEMBER)
} F;

static void fail(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fputs("hostile_subset: FAILED: ", stdout);
    vprintf(fmt, ap);
    fputc('\n', stdout);
    va_end(ap);
    exit(1);
}

/* The last Error message, for the check that a refusal is logged naming the function. */
static char last_error[1024];
static int errors_logged;
static void logger(void *env, const char *instance, int status, const char *category, const char *message, ...) {
    (void)env, (void)instance, (void)category;
    if (status == fmi2Error && message) {
        snprintf(last_error, sizeof last_error, "%s", message);
        errors_logged++;
    }
}
static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static void *lib;
static const char *guid;
static fmi2ValueReference v_in, v_out, v_param;
static int refused_calls;

#define LOAD(name, ret, params) \
    (*(void **)&F.name = dlsym(lib, "fmi2" #name), F.name ? (void)0 : fail("no symbol fmi2" #name));
static void load(void) {
    lib = open_library(arg("lib"));
    if (!lib) fail("cannot load %s", arg("lib"));
    FMI2_FUNCTIONS(LOAD)
}

static void expect(int got, int want, const char *what) {
    if (got != want) fail("%s returned %d, expected %d", what, got, want);
}

enum { INSTANTIATED, INITIALIZATION, COMPLETE, TERMINATED };
static fmi2Component new_instance(int state) {
    fmi2Component c = F.Instantiate("hostile", 1, guid, "file:///nonexistent", &callbacks, 0, 0);
    if (!c) fail("fmi2Instantiate returned NULL");
    if (state == INSTANTIATED) return c;
    expect(F.SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK, "fmi2SetupExperiment");
    expect(F.EnterInitializationMode(c), fmi2OK, "fmi2EnterInitializationMode");
    if (state == INITIALIZATION) return c;
    expect(F.ExitInitializationMode(c), fmi2OK, "fmi2ExitInitializationMode");
    if (state == COMPLETE) return c;
    expect(F.DoStep(c, 0.0, 1e-3, 1), fmi2OK, "fmi2DoStep");
    expect(F.Terminate(c), fmi2OK, "fmi2Terminate");
    return c;
}

/* The serialized FMU state (after a read, which refreshes lazily computed outputs). */
static char *fingerprint(fmi2Component c, size_t *size) {
    double x;
    F.GetReal(c, &v_out, 1, &x);
    fmi2FMUstate s = NULL;
    expect(F.GetFMUstate(c, &s), fmi2OK, "fmi2GetFMUstate");
    expect(F.SerializedFMUstateSize(c, s, size), fmi2OK, "fmi2SerializedFMUstateSize");
    char *buf = malloc(*size);
    expect(F.SerializeFMUstate(c, s, buf, *size), fmi2OK, "fmi2SerializeFMUstate");
    expect(F.FreeFMUstate(c, &s), fmi2OK, "fmi2FreeFMUstate");
    return buf;
}

/* A refused call: fmi2Error, an Error message naming `function`, the instance unchanged. */
#define REFUSED(c, function, call)                                                          \
    do {                                                                                    \
        size_t n0, n1;                                                                      \
        char *before = fingerprint(c, &n0);                                                 \
        int seen = errors_logged;                                                           \
        expect((call), fmi2Error, #call);                                                       \
        if (errors_logged == seen || !strstr(last_error, function))                         \
            fail("%s: no Error message naming %s (last: %s)", #call, function, last_error); \
        char *after = fingerprint(c, &n1);                                                  \
        if (n0 != n1 || memcmp(before, after, n0)) fail("%s changed the instance", #call);   \
        free(before);                                                                       \
        free(after);                                                                        \
        refused_calls++;                                                                    \
    } while (0)

static void case_null(void) {
    /* A NULL instance: refused by every function that takes one (no logger to tell). */
    double d = 0;
    int i = 0;
    size_t size = 0;
    fmi2FMUstate s = NULL;
    const char *str = NULL;
    expect(F.SetDebugLogging(NULL, 1, 0, NULL), fmi2Error, "fmi2SetDebugLogging(NULL)");
    expect(F.SetupExperiment(NULL, 0, 0, 0, 0, 0), fmi2Error, "fmi2SetupExperiment(NULL)");
    expect(F.EnterInitializationMode(NULL), fmi2Error, "fmi2EnterInitializationMode(NULL)");
    expect(F.ExitInitializationMode(NULL), fmi2Error, "fmi2ExitInitializationMode(NULL)");
    expect(F.Terminate(NULL), fmi2Error, "fmi2Terminate(NULL)");
    expect(F.Reset(NULL), fmi2Error, "fmi2Reset(NULL)");
    expect(F.GetReal(NULL, &v_out, 1, &d), fmi2Error, "fmi2GetReal(NULL)");
    expect(F.SetReal(NULL, &v_in, 1, &d), fmi2Error, "fmi2SetReal(NULL)");
    expect(F.GetInteger(NULL, &v_out, 1, &i), fmi2Error, "fmi2GetInteger(NULL)");
    expect(F.SetInteger(NULL, &v_in, 1, &i), fmi2Error, "fmi2SetInteger(NULL)");
    expect(F.GetBoolean(NULL, &v_out, 1, &i), fmi2Error, "fmi2GetBoolean(NULL)");
    expect(F.SetBoolean(NULL, &v_in, 1, &i), fmi2Error, "fmi2SetBoolean(NULL)");
    expect(F.GetString(NULL, &v_out, 1, &str), fmi2Error, "fmi2GetString(NULL)");
    expect(F.SetString(NULL, &v_in, 1, &str), fmi2Error, "fmi2SetString(NULL)");
    expect(F.GetFMUstate(NULL, &s), fmi2Error, "fmi2GetFMUstate(NULL)");
    expect(F.SetFMUstate(NULL, NULL), fmi2Error, "fmi2SetFMUstate(NULL)");
    expect(F.FreeFMUstate(NULL, &s), fmi2Error, "fmi2FreeFMUstate(NULL)");
    expect(F.SerializedFMUstateSize(NULL, NULL, &size), fmi2Error, "fmi2SerializedFMUstateSize(NULL)");
    expect(F.DeSerializeFMUstate(NULL, "x", 1, &s), fmi2Error, "fmi2DeSerializeFMUstate(NULL)");
    expect(F.GetDirectionalDerivative(NULL, &v_out, 1, &v_in, 1, &d, &d), fmi2Error, "fmi2GetDirectionalDerivative(NULL)");
    expect(F.DoStep(NULL, 0, 1e-3, 1), fmi2Error, "fmi2DoStep(NULL)");
    expect(F.CancelStep(NULL), fmi2Error, "fmi2CancelStep(NULL)");
    expect(F.GetStatus(NULL, 0, &i), fmi2Error, "fmi2GetStatus(NULL)");
    expect(F.GetRealStatus(NULL, 2, &d), fmi2Error, "fmi2GetRealStatus(NULL)");
    F.FreeInstance(NULL); /* ignored */
    refused_calls += 24;

    /* fmi2Instantiate without a name, a GUID or callbacks: NULL. */
    if (F.Instantiate(NULL, 1, guid, "file:///x", &callbacks, 0, 0)) fail("fmi2Instantiate(NULL name) not NULL");
    if (F.Instantiate("x", 1, NULL, "file:///x", &callbacks, 0, 0)) fail("fmi2Instantiate(NULL GUID) not NULL");
    if (F.Instantiate("x", 1, guid, "file:///x", NULL, 0, 0)) fail("fmi2Instantiate(NULL callbacks) not NULL");
    if (F.Instantiate("x", 1, "{00000000-0000-0000-0000-000000000000}", "file:///x", &callbacks, 0, 0))
        fail("fmi2Instantiate(wrong GUID) not NULL");
    refused_calls += 4;

    /* NULL arrays and out-pointers on a live instance. */
    fmi2Component c = new_instance(COMPLETE);
    REFUSED(c, "fmi2GetReal", F.GetReal(c, NULL, 1, &d));
    REFUSED(c, "fmi2GetReal", F.GetReal(c, &v_out, 1, NULL));
    REFUSED(c, "fmi2SetReal", F.SetReal(c, NULL, 1, &d));
    REFUSED(c, "fmi2SetReal", F.SetReal(c, &v_in, 1, NULL));
    REFUSED(c, "fmi2SetDebugLogging", F.SetDebugLogging(c, 1, 1, NULL));
    REFUSED(c, "fmi2GetFMUstate", F.GetFMUstate(c, NULL));
    REFUSED(c, "fmi2SetRealInputDerivatives", F.SetRealInputDerivatives(c, &v_in, 1, NULL, &d));
    REFUSED(c, "fmi2GetRealOutputDerivatives", F.GetRealOutputDerivatives(c, &v_out, 1, NULL, &d));
    REFUSED(c, "fmi2SetFMUstate", F.SetFMUstate(c, NULL));
    REFUSED(c, "fmi2SerializedFMUstateSize", F.SerializedFMUstateSize(c, NULL, &size));
    REFUSED(c, "fmi2DeSerializeFMUstate", F.DeSerializeFMUstate(c, NULL, 16, &s));
    fmi2FMUstate live = NULL;
    expect(F.GetFMUstate(c, &live), fmi2OK, "fmi2GetFMUstate");
    REFUSED(c, "fmi2SerializedFMUstateSize", F.SerializedFMUstateSize(c, live, NULL));
    REFUSED(c, "fmi2SerializeFMUstate", F.SerializeFMUstate(c, live, NULL, 64));
    expect(F.FreeFMUstate(c, &live), fmi2OK, "fmi2FreeFMUstate");
    s = NULL;
    expect(F.FreeFMUstate(c, &s), fmi2OK, "fmi2FreeFMUstate(&NULL)"); /* ignored, as FMI 2.0 says */
    expect(F.DoStep(c, 0.0, 1e-3, 1), fmi2OK, "fmi2DoStep after the refusals");
    F.FreeInstance(c);
}

static void case_state(void) {
    double d = 0;
    fmi2Component c = new_instance(INSTANTIATED);
    REFUSED(c, "fmi2DoStep", F.DoStep(c, 0.0, 1e-3, 1));
    REFUSED(c, "fmi2ExitInitializationMode", F.ExitInitializationMode(c));
    REFUSED(c, "fmi2Terminate", F.Terminate(c));
    REFUSED(c, "fmi2GetReal", F.GetReal(c, &v_out, 1, &d));
    expect(F.SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK, "fmi2SetupExperiment");
    expect(F.EnterInitializationMode(c), fmi2OK, "fmi2EnterInitializationMode");
    REFUSED(c, "fmi2DoStep", F.DoStep(c, 0.0, 1e-3, 1));
    REFUSED(c, "fmi2SetupExperiment", F.SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
    REFUSED(c, "fmi2EnterInitializationMode", F.EnterInitializationMode(c));
    expect(F.ExitInitializationMode(c), fmi2OK, "fmi2ExitInitializationMode");
    REFUSED(c, "fmi2ExitInitializationMode", F.ExitInitializationMode(c));
    REFUSED(c, "fmi2CancelStep", F.CancelStep(c));
    expect(F.DoStep(c, 0.0, 1e-3, 1), fmi2OK, "fmi2DoStep");
    expect(F.Terminate(c), fmi2OK, "fmi2Terminate");
    REFUSED(c, "fmi2DoStep", F.DoStep(c, 1e-3, 1e-3, 1));
    REFUSED(c, "fmi2SetReal", F.SetReal(c, &v_in, 1, &d));
    REFUSED(c, "fmi2Terminate", F.Terminate(c));
    expect(F.Reset(c), fmi2OK, "fmi2Reset");
    expect(F.SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK, "fmi2SetupExperiment after fmi2Reset");
    F.FreeInstance(c);
}

static void case_step(void) {
    const double steps[] = {NAN, INFINITY, -INFINITY, 0.0, -0.0, -1e-3, 1e300, 1.7976931348623157e308};
    const double points[] = {NAN, INFINITY, -INFINITY, -1e-3, 5e-4, 1.0};
    fmi2Component c = new_instance(COMPLETE);
    for (size_t k = 0; k < sizeof steps / sizeof *steps; k++)
        REFUSED(c, "fmi2DoStep", F.DoStep(c, 0.0, steps[k], 1));
    expect(F.DoStep(c, 0.0, 1e-3, 1), fmi2OK, "fmi2DoStep(0, 1e-3)");
    for (size_t k = 0; k < sizeof points / sizeof *points; k++)
        REFUSED(c, "fmi2DoStep", F.DoStep(c, points[k], 1e-3, 1));
    expect(F.DoStep(c, 1e-3, 1e-3, 1), fmi2OK, "fmi2DoStep(1e-3, 1e-3)");
    F.FreeInstance(c);
}

static void case_values(void) {
    const double bad[] = {NAN, INFINITY, -INFINITY};
    fmi2ValueReference unknown = 0xFFFFFFFFu;
    double d = 0;
    int order = 1;
    for (int state = INSTANTIATED; state <= COMPLETE; state++) {
        fmi2Component c = new_instance(state);
        for (int k = 0; k < 3; k++) {
            REFUSED(c, "fmi2SetReal", F.SetReal(c, &v_in, 1, &bad[k]));
            if (state != COMPLETE) REFUSED(c, "fmi2SetReal", F.SetReal(c, &v_param, 1, &bad[k]));
            REFUSED(c, "fmi2SetRealInputDerivatives", F.SetRealInputDerivatives(c, &v_in, 1, &order, &bad[k]));
            if (state == INSTANTIATED) REFUSED(c, "fmi2SetupExperiment", F.SetupExperiment(c, 0, 0.0, bad[k], 0, 0.0));
        }
        REFUSED(c, "fmi2SetReal", F.SetReal(c, &unknown, 1, &d));
        F.FreeInstance(c);
    }
}

static void case_pointers(void) {
    /* An instance, zeroed memory and garbage passed where an fmi2FMUstate is expected. */
    fmi2Component c = new_instance(COMPLETE), other = new_instance(COMPLETE);
    static uint64_t zeroed[8], garbage[8];
    memset(garbage, 0x01, sizeof garbage);
    fmi2FMUstate not_states[] = {other, zeroed, garbage};
    size_t size;
    for (int k = 0; k < 3; k++) {
        fmi2FMUstate slot = not_states[k];
        REFUSED(c, "fmi2SetFMUstate", F.SetFMUstate(c, not_states[k]));
        REFUSED(c, "fmi2SerializedFMUstateSize", F.SerializedFMUstateSize(c, not_states[k], &size));
        REFUSED(c, "fmi2FreeFMUstate", F.FreeFMUstate(c, &slot));
    }
    expect(F.DoStep(c, 0.0, 1e-3, 1), fmi2OK, "fmi2DoStep");
    expect(F.DoStep(other, 0.0, 1e-3, 1), fmi2OK, "fmi2DoStep (the other instance)");
    F.FreeInstance(other);
    F.FreeInstance(c);
}

static void case_corrupt(void) {
    /* Every byte of a serialized state flipped in turn, truncations, an extension, garbage. */
    fmi2Component c = new_instance(COMPLETE);
    expect(F.DoStep(c, 0.0, 1e-3, 1), fmi2OK, "fmi2DoStep");
    size_t size;
    char *good = fingerprint(c, &size);
    char *bad = malloc(size + 1);
    fmi2FMUstate s = NULL;
    for (size_t k = 0; k < size; k++) {
        memcpy(bad, good, size);
        bad[k] ^= (char)0x5A;
        REFUSED(c, "fmi2DeSerializeFMUstate", F.DeSerializeFMUstate(c, bad, size, &s));
        if (s) fail("a refused fmi2DeSerializeFMUstate gave a state (byte %zu flipped)", k);
    }
    memcpy(bad, good, size);
    bad[size] = 0;
    const size_t lengths[] = {0, 1, size / 2, size - 1, size + 1};
    for (size_t k = 0; k < sizeof lengths / sizeof *lengths; k++)
        REFUSED(c, "fmi2DeSerializeFMUstate", F.DeSerializeFMUstate(c, bad, lengths[k], &s));
    memset(bad, 0x01, size);
    REFUSED(c, "fmi2DeSerializeFMUstate", F.DeSerializeFMUstate(c, bad, size, &s));
    /* The good bytes still restore. */
    expect(F.DeSerializeFMUstate(c, good, size, &s), fmi2OK, "fmi2DeSerializeFMUstate(the good bytes)");
    expect(F.SetFMUstate(c, s), fmi2OK, "fmi2SetFMUstate");
    expect(F.FreeFMUstate(c, &s), fmi2OK, "fmi2FreeFMUstate");
    expect(F.DoStep(c, 1e-3, 1e-3, 1), fmi2OK, "fmi2DoStep after the restore");
    free(bad);
    free(good);
    F.FreeInstance(c);
}

int main(int argc, char **argv) {
    g_argc = argc;
    g_argv = argv;
    const char *name = arg("case");
    guid = arg("guid");
    v_in = (fmi2ValueReference)strtoul(arg("in"), NULL, 10);
    v_out = (fmi2ValueReference)strtoul(arg("out"), NULL, 10);
    v_param = (fmi2ValueReference)strtoul(arg("param"), NULL, 10);
    load();
    static const struct { const char *name; void (*run)(void); } cases[] = {
        {"null", case_null}, {"state", case_state}, {"step", case_step},
        {"values", case_values}, {"pointers", case_pointers}, {"corrupt", case_corrupt}};
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++)
        if (strcmp(cases[k].name, name) == 0) {
            cases[k].run();
            printf("ok %s %d\n", name, refused_calls);
            return 0;
        }
    fprintf(stderr, "hostile_subset: unknown case %s\n", name);
    return 2;
}
