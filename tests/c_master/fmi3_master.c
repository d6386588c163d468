/* A small FMI 3.0 master in C for FlexibleJointPlant, SmcHgoController and EncoderSensor, through the
 * fmi3* functions only: tests/c_master/test_aarch64.py builds it natively (x86_64) and with
 * aarch64-linux-gnu-gcc, runs it on both platforms' libraries (the aarch64 one under qemu-aarch64)
 * and compares what it prints. Built with -ffp-contract=off, so that its own arithmetic (the RK4 of
 * the Model Exchange loop) is the same on both.
 *
 * Every argument is KEY=VALUE:
 *   mode=cs|me
 *   plant.so=PATH plant.token=TOKEN plant.res=DIR   (and ctrl.*, and sensor.* with a sensor)
 *   p.NAME=VR, c.NAME=VR, s.NAME=VR                   value references from the modelDescription.xml
 *   start=F:T:VR:VALUE (repeatable)                   a start value set before initialization: F one of
 *                                                     p c s, T one of f (Float64) i (Int32) b (Boolean)
 *   every=K                                           print the trajectory every K steps (and the end)
 *   cs: stop=S h=H feedback=output|state [sensor=1] [reference=FILE]
 *       The loop of python/sfjrm_cosim/masters/cosim.py: at each communication point, plant outputs ->
 *       (sensor theta -> theta_measured ->) controller y (and xi1..xi4 in state feedback), the
 *       reference r..r'''' (FILE: 5 doubles per communication point, native byte order), u -> plant
 *       tau; then fmi3DoStep of plant, controller (and sensor). Prints
 *       "k theta1 u xi_hat1 y" in %a at every K-th point.
 *   me: n=STEPS h=H c.ni=NI
 *       Output feedback in continuous time: both FMUs' 8 states integrated together by the classical
 *       RK4 of fixed step H (rk4.h, as tests/c_master/cosim_driver.c me-loop, through fmi3SetTime,
 *       fmi3SetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3CompletedIntegratorStep).
 *       Prints "k theta1 u xi_hat1 x" in %a at every K-th step.
 * Any status other than fmi3OK makes it exit with status 1, naming the call.
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#define FMI_C_PROGRAM "fmi3_master"
#include "fmi_c.h"

typedef struct {
    const char *label;
    void *lib;
    fmi3Instance (*InstantiateCoSimulation)(const char *, const char *, const char *, bool, bool, bool, bool,
                                            const fmi3ValueReference *, size_t, void *, fmi3LogMessageCallback,
                                            void *);
    fmi3Instance (*InstantiateModelExchange)(const char *, const char *, const char *, bool, bool, void *,
                                             fmi3LogMessageCallback);
    void (*FreeInstance)(fmi3Instance);
    int (*EnterInitializationMode)(fmi3Instance, bool, double, double, bool, double);
    int (*ExitInitializationMode)(fmi3Instance);
    int (*Terminate)(fmi3Instance);
    int (*GetFloat64)(fmi3Instance, const fmi3ValueReference *, size_t, double *, size_t);
    int (*SetFloat64)(fmi3Instance, const fmi3ValueReference *, size_t, const double *, size_t);
    int (*SetInt32)(fmi3Instance, const fmi3ValueReference *, size_t, const int *, size_t);
    int (*SetBoolean)(fmi3Instance, const fmi3ValueReference *, size_t, const bool *, size_t);
    int (*DoStep)(fmi3Instance, double, double, bool, bool *, bool *, bool *, double *);
    int (*UpdateDiscreteStates)(fmi3Instance, bool *, bool *, bool *, bool *, bool *, double *);
    int (*EnterContinuousTimeMode)(fmi3Instance);
    int (*CompletedIntegratorStep)(fmi3Instance, bool, bool *, bool *);
    int (*SetTime)(fmi3Instance, double);
    int (*SetContinuousStates)(fmi3Instance, const double *, size_t);
    int (*GetContinuousStateDerivatives)(fmi3Instance, double *, size_t);
    int (*GetContinuousStates)(fmi3Instance, double *, size_t);
    int (*GetEventIndicators)(fmi3Instance, double *, size_t);
    fmi3Instance inst;
} Fmu;

static void check(int status, const char *what) {
    if (status != 0) {
        fprintf(stderr, "fmi3_master: %s returned %d\n", what, status);
        exit(1);
    }
}
#define OK(call) check((call), #call)

#define ME_API "fmi3"
#define ME_BOOLEAN bool
#define ME_DERIVATIVES GetContinuousStateDerivatives
#define ME_GET_REAL(f, c, vr, v) f->GetFloat64(c, vr, 1, v, 1)
#define ME_SET_REAL(f, c, vr, v) f->SetFloat64(c, vr, 1, v, 1)
#define ME_FAIL(what) check(1, what)
#include "closed_loop.h"

static void *sym(Fmu *f, const char *name) { return require_symbol(f->lib, f->label, name); }

#define LOAD(f, field) (*(void **)&(f)->field = sym((f), "fmi3" #field))

static void load(Fmu *f, const char *label) {
    memset(f, 0, sizeof *f);
    f->label = label;
    f->lib = load_library(arg_of(label, "so"));
    LOAD(f, InstantiateCoSimulation);
    LOAD(f, InstantiateModelExchange);
    LOAD(f, FreeInstance);
    LOAD(f, EnterInitializationMode);
    LOAD(f, ExitInitializationMode);
    LOAD(f, Terminate);
    LOAD(f, GetFloat64);
    LOAD(f, SetFloat64);
    LOAD(f, SetInt32);
    LOAD(f, SetBoolean);
    LOAD(f, DoStep);
    LOAD(f, UpdateDiscreteStates);
    LOAD(f, EnterContinuousTimeMode);
    LOAD(f, CompletedIntegratorStep);
    LOAD(f, SetTime);
    LOAD(f, SetContinuousStates);
    LOAD(f, GetContinuousStateDerivatives);
    LOAD(f, GetContinuousStates);
    LOAD(f, GetEventIndicators);
}

static void instantiate(Fmu *f, const char *label, int model_exchange) {
    const char *token = arg_of(label, "token"), *res = arg_of(label, "res");
    if (model_exchange)
        f->inst = f->InstantiateModelExchange(label, token, res, false, false, (void *)f->label, log_message3);
    else
        f->inst = f->InstantiateCoSimulation(label, token, res, false, false, false, false, NULL, 0,
                                             (void *)f->label, log_message3, NULL);
    if (!f->inst) {
        fprintf(stderr, "fmi3_master: %s: instantiation returned NULL\n", label);
        exit(1);
    }
}

/* The start values of the arguments start=F:T:VR:VALUE that name this FMU (prefix p, c or s). */
static void set_starts(Fmu *f, char prefix) {
    for (int i = 1; i < g_argc; i++) {
        const char *a = g_argv[i];
        if (strncmp(a, "start=", 6) != 0 || a[6] != prefix || a[7] != ':' || a[9] != ':') continue;
        char type = a[8];
        char *end;
        fmi3ValueReference ref = (fmi3ValueReference)strtoul(a + 10, &end, 10);
        if (*end != ':') {
            fprintf(stderr, "fmi3_master: bad %s\n", a);
            exit(2);
        }
        const char *value = end + 1;
        if (type == 'f') {
            double v = strtod(value, NULL);
            OK(f->SetFloat64(f->inst, &ref, 1, &v, 1));
        } else if (type == 'i') {
            int v = atoi(value);
            OK(f->SetInt32(f->inst, &ref, 1, &v, 1));
        } else if (type == 'b') {
            bool v = atoi(value) != 0;
            OK(f->SetBoolean(f->inst, &ref, 1, &v, 1));
        } else {
            fprintf(stderr, "fmi3_master: bad type in %s\n", a);
            exit(2);
        }
    }
}

static void print_row(long k, double a, double b, double c, double d) {
    printf("%ld %a %a %a %a\n", k, a, b, c, d);
}

/* ---------------------------------------------------------------------------------------------- */

static const char *REF[5] = {"theta1_ref", "theta1_ref_d1", "theta1_ref_d2", "theta1_ref_d3", "theta1_ref_d4"};

static void do_step(Fmu *f, double t, double h) {
    bool event = true, terminate = true, early = true;
    double last = NAN;
    OK(f->DoStep(f->inst, t, h, true, &event, &terminate, &early, &last));
    if (event || terminate || early || last != t + h) {
        fprintf(stderr, "fmi3_master: %s fmi3DoStep(%a, %a): event %d, terminate %d, early %d, last %a\n",
                f->label, t, h, event, terminate, early, last);
        exit(1);
    }
}

static int co_simulation(void) {
    Fmu P, Q, S;
    int with_sensor = opt_arg("sensor") && atoi(arg("sensor"));
    load(&P, "plant");
    load(&Q, "ctrl");
    if (with_sensor) load(&S, "sensor");
    double h = atof(arg("h"));
    long n = lround(atof(arg("stop")) / h), every = atol(arg("every"));
    int state_feedback = strcmp(arg("feedback"), "state") == 0;
    double *reference = NULL;
    const char *ref_path = opt_arg("reference");
    if (ref_path) {
        FILE *file = fopen(ref_path, "rb");
        if (!file) {
            fprintf(stderr, "fmi3_master: cannot open %s\n", ref_path);
            exit(2);
        }
        reference = malloc(sizeof(double) * 5 * (size_t)(n + 1));
        if (fread(reference, sizeof(double) * 5, (size_t)(n + 1), file) != (size_t)(n + 1)) {
            fprintf(stderr, "fmi3_master: %s holds fewer than %ld rows\n", ref_path, n + 1);
            exit(2);
        }
        fclose(file);
    }
    fmi3ValueReference vp_out[NP], vq_out[NC], v_xi[4], v_ref[5], v_y = vr("c", "y"), v_tau = vr("p", "tau");
    fmi3ValueReference v_of = vr("c", "output_feedback"), v_theta = 0, v_measured = 0;
    for (int i = 0; i < NP; i++) vp_out[i] = vr("p", PLANT_OUT[i]);
    for (int i = 0; i < NC; i++) vq_out[i] = vr("c", CTRL_OUT[i]);
    for (int i = 0; i < 4; i++) v_xi[i] = vr("c", XI[i]);
    if (reference)
        for (int i = 0; i < 5; i++) v_ref[i] = vr("c", REF[i]);
    if (with_sensor) v_theta = vr("s", "theta"), v_measured = vr("s", "theta_measured");

    double stop = (double)n * h, stop_time = stop * (1 + 1e-12) + 1e-12;
    instantiate(&P, "plant", 0);
    instantiate(&Q, "ctrl", 0);
    if (with_sensor) instantiate(&S, "sensor", 0);
    bool of = !state_feedback;
    set_starts(&P, 'p');
    OK(P.EnterInitializationMode(P.inst, false, 0.0, 0.0, true, stop_time));
    OK(Q.SetBoolean(Q.inst, &v_of, 1, &of, 1));
    set_starts(&Q, 'c');
    OK(Q.EnterInitializationMode(Q.inst, false, 0.0, 0.0, true, stop_time));
    if (with_sensor) {
        set_starts(&S, 's');
        OK(S.EnterInitializationMode(S.inst, false, 0.0, 0.0, true, stop_time));
    }

    double po[NP], co[NC], y;
    OK(P.ExitInitializationMode(P.inst));
    OK(P.GetFloat64(P.inst, vp_out, NP, po, NP));
    y = po[0];
    if (with_sensor) {
        OK(S.SetFloat64(S.inst, &v_theta, 1, &po[0], 1));
        OK(S.ExitInitializationMode(S.inst));
        OK(S.SetFloat64(S.inst, &v_theta, 1, &po[0], 1));
        OK(S.GetFloat64(S.inst, &v_measured, 1, &y, 1));
    }
    OK(Q.SetFloat64(Q.inst, &v_y, 1, &y, 1));
    if (state_feedback) OK(Q.SetFloat64(Q.inst, v_xi, 4, &po[4], 4));
    if (reference) OK(Q.SetFloat64(Q.inst, v_ref, 5, reference, 5));
    OK(Q.ExitInitializationMode(Q.inst));

    for (long k = 0;; k++) {
        double t = (double)k * h;
        OK(P.GetFloat64(P.inst, vp_out, NP, po, NP));
        y = po[0];
        if (with_sensor) {
            OK(S.SetFloat64(S.inst, &v_theta, 1, &po[0], 1));
            OK(S.GetFloat64(S.inst, &v_measured, 1, &y, 1));
        }
        OK(Q.SetFloat64(Q.inst, &v_y, 1, &y, 1));
        if (state_feedback) OK(Q.SetFloat64(Q.inst, v_xi, 4, &po[4], 4));
        if (reference) OK(Q.SetFloat64(Q.inst, v_ref, 5, reference + 5 * k, 5));
        OK(Q.GetFloat64(Q.inst, vq_out, NC, co, NC));
        OK(P.SetFloat64(P.inst, &v_tau, 1, &co[0], 1));
        if (k % every == 0 || k == n) print_row(k, po[0], co[0], co[3], y);
        if (k == n) break;
        do_step(&P, t, h);
        do_step(&Q, t, h);
        if (with_sensor) do_step(&S, t, h);
    }
    Fmu *all[3] = {&P, &Q, &S};
    for (int i = 0; i < 2 + with_sensor; i++) {
        OK(all[i]->Terminate(all[i]->inst));
        all[i]->FreeInstance(all[i]->inst);
        dlclose(all[i]->lib);
    }
    free(reference);
    return 0;
}

/* ---------------------------------------------------------------------------------------------- */
/* Model exchange: the closed loop as one ODE over both FMUs' states, classical RK4 of fixed step. */

static void initial_event(Fmu *f) {
    bool update = true, terminate = true, nominals = false, values = false, next_defined = false;
    double next = 0.0;
    OK(f->UpdateDiscreteStates(f->inst, &update, &terminate, &nominals, &values, &next_defined, &next));
    if (update || terminate) check(1, "fmi3UpdateDiscreteStates asked for another iteration or to stop");
    OK(f->EnterContinuousTimeMode(f->inst));
}

static int model_exchange(void) {
    Fmu P, Q;
    load(&P, "plant");
    load(&Q, "ctrl");
    long n = atol(arg("n")), every = atol(arg("every"));
    double h = atof(arg("h"));
    size_t ni = (size_t)atol(arg("c.ni"));
    if (ni > NZ_MAX) check(1, "c.ni too large");
    MeLoop L = {&P, &Q, NULL, NULL, vr("p", "theta1"), vr("p", "tau"), vr("c", "y"), vr("c", "u")};
    instantiate(&P, "plant", 1);
    instantiate(&Q, "ctrl", 1);
    L.p = P.inst, L.q = Q.inst;
    set_starts(&P, 'p');
    OK(P.EnterInitializationMode(P.inst, false, 0.0, 0.0, false, 0.0));
    set_starts(&Q, 'c');
    OK(Q.EnterInitializationMode(Q.inst, false, 0.0, 0.0, false, 0.0));
    double x[NX], z[NZ_MAX], theta1, u = 0.0;
    OK(P.ExitInitializationMode(P.inst));
    OK(P.GetFloat64(P.inst, &L.v_theta1, 1, &theta1, 1));
    OK(Q.SetFloat64(Q.inst, &L.v_y, 1, &theta1, 1));
    OK(Q.ExitInitializationMode(Q.inst));
    initial_event(&P);
    initial_event(&Q);
    OK(P.GetContinuousStates(P.inst, x, NXP));
    OK(Q.GetContinuousStates(Q.inst, x + NXP, NXC));
    print_row(0, theta1, u, x[NXP], x[0]);
    for (long k = 0; k < n; k++) {
        me_step(&L, k, h, x, &theta1, &u);
        if ((k + 1) % every == 0 || k + 1 == n) print_row(k + 1, theta1, u, x[NXP], x[0]);
    }
    OK(Q.GetEventIndicators(Q.inst, z, ni));
    OK(P.Terminate(P.inst));
    OK(Q.Terminate(Q.inst));
    me_close(&L);
    return 0;
}

int main(int argc, char **argv) {
    static const Mode modes[] = {{"cs", co_simulation}, {"me", model_exchange}, {NULL, NULL}};
    return run_mode(argc, argv, modes);
}
