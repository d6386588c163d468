/* A small FMI 2.0 co-simulation master in C for EncoderSensor, used by tests/c_master/test_win64.py: built with
 * gcc against the .so and with mingw-w64 against the win64 DLL (run under Wine), it prints every
 * sample so that the two platforms can be compared bit for bit.
 *
 * Every argument is KEY=VALUE: lib=PATH guid=GUID n=STEPS h=H counts=N noise=SIGMA seed=K period=T
 * and the value references vr.theta, vr.theta_measured, vr.counts_per_rev, vr.noise_std, vr.noise_seed,
 * vr.sample_period. theta(t) = 3 x (1 - x) - 0.3 with x = 2.7 t - floor(2.7 t) (arithmetic only, no
 * libm: the platforms' sin differ in the last bits) is set at every communication point before
 * theta_measured is read. Prints "y %a" per point; after the run it goes back to the FMU state taken
 * at step n/2 (restored from its serialized bytes) and redoes the second half, printing
 * "rollback ok" when every sample is the same again. Any unexpected status exits with status 1.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#define FMI_C_PROGRAM "sensor_driver"
#include "fmi_c.h"

static void logger(void *env, const char *name, fmi2Status status, const char *category, const char *msg, ...) {
    (void)env;
    fprintf(stderr, "[%s] %d %s: %s\n", name, status, category, msg);
}
static void check(fmi2Status status, const char *what) {
    if (status != 0) {
        fprintf(stderr, "sensor_driver: %s returned %d\n", what, status);
        exit(1);
    }
}
static void *sym(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "sensor_driver: %s not exported\n", name);
        exit(1);
    }
    return f;
}

static double theta_at(double t) {
    double x = 2.7 * t - floor(2.7 * t);
    return 3.0 * x * (1.0 - x) - 0.3;
}

int main(int argc, char **argv) {
    g_argc = argc;
    g_argv = argv;
    void *lib = open_library(arg("lib"));
    if (!lib) {
        fprintf(stderr, "sensor_driver: cannot load %s\n", arg("lib"));
        return 1;
    }
    fmi2Component (*Instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *,
                                 int, int) = sym(lib, "fmi2Instantiate");
    fmi2Status (*SetupExperiment)(fmi2Component, int, double, double, int, double) = sym(lib, "fmi2SetupExperiment");
    fmi2Status (*Enter)(fmi2Component) = sym(lib, "fmi2EnterInitializationMode");
    fmi2Status (*Exit)(fmi2Component) = sym(lib, "fmi2ExitInitializationMode");
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *) = sym(lib, "fmi2SetReal");
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, double *) = sym(lib, "fmi2GetReal");
    fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t, const int *) = sym(lib, "fmi2SetInteger");
    fmi2Status (*DoStep)(fmi2Component, double, double, int) = sym(lib, "fmi2DoStep");
    fmi2Status (*GetState)(fmi2Component, fmi2FMUstate *) = sym(lib, "fmi2GetFMUstate");
    fmi2Status (*SetState)(fmi2Component, fmi2FMUstate) = sym(lib, "fmi2SetFMUstate");
    fmi2Status (*FreeState)(fmi2Component, fmi2FMUstate *) = sym(lib, "fmi2FreeFMUstate");
    fmi2Status (*Size)(fmi2Component, fmi2FMUstate, size_t *) = sym(lib, "fmi2SerializedFMUstateSize");
    fmi2Status (*Serialize)(fmi2Component, fmi2FMUstate, char *, size_t) = sym(lib, "fmi2SerializeFMUstate");
    fmi2Status (*Deserialize)(fmi2Component, const char *, size_t, fmi2FMUstate *) = sym(lib, "fmi2DeSerializeFMUstate");
    void (*FreeInstance)(fmi2Component) = sym(lib, "fmi2FreeInstance");

    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = Instantiate("sensor", 1, arg("guid"), "file:///nonexistent", &cb, 0, 0);
    if (!c) return 1;
    fmi2ValueReference theta = (fmi2ValueReference)atoi(arg("vr.theta"));
    fmi2ValueReference y_vr = (fmi2ValueReference)atoi(arg("vr.theta_measured"));
    fmi2ValueReference ints[2] = {(fmi2ValueReference)atoi(arg("vr.counts_per_rev")),
                                  (fmi2ValueReference)atoi(arg("vr.noise_seed"))};
    fmi2ValueReference reals[2] = {(fmi2ValueReference)atoi(arg("vr.noise_std")),
                                   (fmi2ValueReference)atoi(arg("vr.sample_period"))};
    int int_values[2] = {atoi(arg("counts")), atoi(arg("seed"))};
    double real_values[2] = {atof(arg("noise")), atof(arg("period"))};
    int n = atoi(arg("n"));
    double h = atof(arg("h"));
    check(SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
    check(SetInteger(c, ints, 2, int_values), "fmi2SetInteger");
    check(SetReal(c, reals, 2, real_values), "fmi2SetReal");
    check(Enter(c), "fmi2EnterInitializationMode");
    check(Exit(c), "fmi2ExitInitializationMode");
    double *ys = calloc((size_t)n + 1, sizeof *ys);
    char *blob = NULL;
    size_t size = 0;
    double t = 0.0;
    for (int i = 0; i <= n; i++) {
        if (i == n / 2) {
            fmi2FMUstate s = NULL;
            check(GetState(c, &s), "fmi2GetFMUstate");
            check(Size(c, s, &size), "fmi2SerializedFMUstateSize");
            blob = malloc(size);
            check(Serialize(c, s, blob, size), "fmi2SerializeFMUstate");
            check(FreeState(c, &s), "fmi2FreeFMUstate");
        }
        double x = theta_at(t);
        check(SetReal(c, &theta, 1, &x), "fmi2SetReal(theta)");
        check(GetReal(c, &y_vr, 1, &ys[i]), "fmi2GetReal");
        printf("y %a\n", ys[i]);
        if (i < n) check(DoStep(c, t, h, 1), "fmi2DoStep");
        t += h;
    }
    fmi2FMUstate s = NULL;
    check(Deserialize(c, blob, size, &s), "fmi2DeSerializeFMUstate");
    check(SetState(c, s), "fmi2SetFMUstate");
    t = 0.0; /* the same sum of steps as the first run */
    for (int i = 0; i < n / 2; i++) t += h;
    for (int i = n / 2; i <= n; i++) {
        double x = theta_at(t), y;
        check(SetReal(c, &theta, 1, &x), "fmi2SetReal(theta)");
        check(GetReal(c, &y_vr, 1, &y), "fmi2GetReal");
        if (memcmp(&y, &ys[i], sizeof y) != 0) {
            fprintf(stderr, "sensor_driver: after the rollback, sample %d is %a, not %a\n", i, y, ys[i]);
            return 1;
        }
        if (i < n) check(DoStep(c, t, h, 1), "fmi2DoStep");
        t += h;
    }
    printf("rollback ok\n");
    check(FreeState(c, &s), "fmi2FreeFMUstate");
    FreeInstance(c);
    free(blob);
    free(ys);
    return 0;
}
