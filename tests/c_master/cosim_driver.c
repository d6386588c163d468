/* A small FMI 2.0 master in C for FlexibleJointPlant and SmcHgoController, co-simulation and model
 * exchange, used by tests/c_master/test_memory.py (natively and under valgrind) and, built with mingw-w64
 * against the win64 DLLs, by tests/c_master/test_win64.py (under Wine).
 *
 * Every argument is KEY=VALUE:
 *   mode=closed-loop|cycles|me-loop
 *   plant.so=PATH plant.guid=GUID plant.uri=URI   (and ctrl.so, ctrl.guid, ctrl.uri)
 *   p.NAME=VR, c.NAME=VR                           value references from the modelDescription.xml
 *   p.unknown_vr=VR, c.unknown_vr=VR               a value reference that neither model declares
 *   closed-loop: stop=S h=H feedback=output|state  (the fmpy master's order of calls, masters/cosim.py)
 *                [api=fmi3: the same calls through the FMI 3.0 functions of the same libraries, plant.guid and
 *                ctrl.guid then the instantiation tokens; two refusals more: nValues other than
 *                nValueReferences, fmi3DoStep with lastSuccessfulTime NULL]
 *   cycles:      n=N
 *   me-loop:     n=STEPS h=H theta1_start=X eps=E c.ni=NI  (model exchange, output feedback, classical RK4 of
 *                fixed step H over the 8 states of both, the order of tests/c_master/test_threads.py's MeLoop)
 * me-loop prints "theta1 %.17g %a", "xi_hat1 %.17g %a", "refused K" and "state-restore ok".
 * closed-loop prints "theta1 %.17g %a" and "u %.17g %a" at the stop time, plus "refused K" and
 * "state-restore ok"; any unexpected status makes the driver exit with status 1.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#define FMI_C_PROGRAM "cosim_driver"
#include "fmi_c.h"

typedef struct {
    const char *label;
    void *lib;
    FMI2_FUNCTIONS(FMI2_MEMBER)
    const char *guid, *uri;
    struct Fmi3 *fmi3; /* api=fmi3: the FMI 3.0 functions behind the pointers above */
} Fmu;

/* ---- FMI 3.0 (fmi3FunctionTypes.h): the co-simulation functions the closed loop calls, and adapters
 * with the FMI 2.0 signatures above, so that the loop below is the same code for both standards. An
 * FMI 3.0 "component" of the loop is an Inst3: the instance and the functions of its library. */
typedef struct Fmi3 {
    void *(*InstantiateCoSimulation)(const char *, const char *, const char *, fmi3Boolean, fmi3Boolean,
                                     fmi3Boolean, fmi3Boolean, const unsigned int *, size_t, void *,
                                     fmi3LogMessageCallback, void *);
    void (*FreeInstance)(void *);
    int (*EnterInitializationMode)(void *, fmi3Boolean, double, double, fmi3Boolean, double);
    int (*ExitInitializationMode)(void *);
    int (*Terminate)(void *);
    int (*GetFloat64)(void *, const unsigned int *, size_t, double *, size_t);
    int (*SetFloat64)(void *, const unsigned int *, size_t, const double *, size_t);
    int (*SetBoolean)(void *, const unsigned int *, size_t, const fmi3Boolean *, size_t);
    int (*DoStep)(void *, double, double, fmi3Boolean, fmi3Boolean *, fmi3Boolean *, fmi3Boolean *, double *);
    int (*GetFMUState)(void *, void **);
    int (*SetFMUState)(void *, void *);
    int (*FreeFMUState)(void *, void **);
    int (*SerializedFMUStateSize)(void *, void *, size_t *);
    int (*SerializeFMUState)(void *, void *, unsigned char *, size_t);
    int (*DeserializeFMUState)(void *, const unsigned char *, size_t, void **);
} Fmi3;

typedef struct {
    Fmi3 *f;
    void *c;
    double start, stop; /* fmi2SetupExperiment's times, for fmi3EnterInitializationMode */
    fmi3Boolean stop_defined;
} Inst3;
#define I3 Inst3 *i = (Inst3 *)c

static void a3_FreeInstance(fmi2Component c) {
    I3;
    i->f->FreeInstance(i->c);
    free(i);
}
static fmi2Status a3_SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, double tol, double start,
                                     fmi2Boolean stop_defined, double stop) {
    I3;
    (void)tol_defined, (void)tol;
    i->start = start, i->stop = stop, i->stop_defined = stop_defined != 0;
    return fmi2OK;
}
static fmi2Status a3_EnterInitializationMode(fmi2Component c) {
    I3;
    return i->f->EnterInitializationMode(i->c, 0, 0.0, i->start, i->stop_defined, i->stop);
}
static fmi2Status a3_ExitInitializationMode(fmi2Component c) { I3; return i->f->ExitInitializationMode(i->c); }
static fmi2Status a3_Terminate(fmi2Component c) { I3; return i->f->Terminate(i->c); }
static fmi2Status a3_GetReal(fmi2Component c, const fmi2ValueReference *vr, size_t n, double *v) {
    I3;
    return i->f->GetFloat64(i->c, vr, n, v, n);
}
static fmi2Status a3_SetReal(fmi2Component c, const fmi2ValueReference *vr, size_t n, const double *v) {
    I3;
    return i->f->SetFloat64(i->c, vr, n, v, n);
}
static fmi2Status a3_SetBoolean(fmi2Component c, const fmi2ValueReference *vr, size_t n, const fmi2Boolean *v) {
    I3;
    fmi3Boolean b[8];
    if (n > 8) return fmi2Error;
    for (size_t k = 0; k < n; k++) b[k] = v[k] != 0;
    return i->f->SetBoolean(i->c, vr, n, b, n);
}
/* An accepted step must report no event, no termination, no early return and t + h reached. */
static fmi2Status a3_DoStep(fmi2Component c, double t, double h, fmi2Boolean no_set_prior) {
    I3;
    fmi3Boolean event = 1, terminate = 1, early = 1;
    double last = NAN;
    int st = i->f->DoStep(i->c, t, h, no_set_prior != 0, &event, &terminate, &early, &last);
    if (st == fmi2OK && (event || terminate || early || last != t + h)) {
        fprintf(stderr, "cosim_driver: fmi3DoStep(%g, %g): event %d, terminate %d, early %d, last %a\n", t, h,
                event, terminate, early, last);
        exit(1);
    }
    return st;
}
static fmi2Status a3_GetFMUstate(fmi2Component c, fmi2FMUstate *s) { I3; return i->f->GetFMUState(i->c, s); }
static fmi2Status a3_SetFMUstate(fmi2Component c, fmi2FMUstate s) { I3; return i->f->SetFMUState(i->c, s); }
static fmi2Status a3_FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { I3; return i->f->FreeFMUState(i->c, s); }
static fmi2Status a3_SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    I3;
    return i->f->SerializedFMUStateSize(i->c, s, n);
}
static fmi2Status a3_SerializeFMUstate(fmi2Component c, fmi2FMUstate s, char *b, size_t n) {
    I3;
    return i->f->SerializeFMUState(i->c, s, (unsigned char *)b, n);
}
static fmi2Status a3_DeSerializeFMUstate(fmi2Component c, const char *b, size_t n, fmi2FMUstate *s) {
    I3;
    return i->f->DeserializeFMUState(i->c, (const unsigned char *)b, n, s);
}

static void die(const char *what) {
    fprintf(stderr, "cosim_driver: FAILED: %s\n", what);
    exit(1);
}

static void check(fmi2Status st, fmi2Status want, const char *what) {
    if (st != want) {
        fprintf(stderr, "cosim_driver: %s returned %d, expected %d\n", what, st, want);
        exit(1);
    }
}
#define OK(call) check((call), fmi2OK, #call)
#define REFUSED(call) (check((call), fmi2Error, #call), refused++)

#define ME_API "fmi2"
#define ME_BOOLEAN fmi2Boolean
#define ME_DERIVATIVES GetDerivatives
#define ME_GET_REAL(f, c, vr, v) f->GetReal(c, vr, 1, v)
#define ME_SET_REAL(f, c, vr, v) f->SetReal(c, vr, 1, v)
#define ME_FAIL(what) die(what)
#include "closed_loop.h"

static void logger(void *env, const char *instance, fmi2Status status, const char *category,
                   const char *message, ...) {
    (void)env;
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "[%s] %d %s: ", instance ? instance : "?", status, category ? category : "?");
    vfprintf(stderr, message, ap);
    fputc('\n', stderr);
    va_end(ap);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static void *sym(Fmu *f, const char *name) { return require_symbol(f->lib, f->label, name); }

#define LOAD(name, ret, params) *(void **)&f->name = sym(f, "fmi2" #name);

static void load(Fmu *f, const char *label) {
    memset(f, 0, sizeof *f);
    f->label = label;
    f->lib = load_library(arg_of(label, "so"));
    f->guid = arg_of(label, "guid");
    f->uri = arg_of(label, "uri");
    FMI2_FUNCTIONS(LOAD)
    const char *api = opt_arg("api");
    if (api && strcmp(api, "fmi3") == 0) {
        Fmi3 *g = calloc(1, sizeof *g);
        f->fmi3 = g;
        *(void **)&g->InstantiateCoSimulation = sym(f, "fmi3InstantiateCoSimulation");
        *(void **)&g->FreeInstance = sym(f, "fmi3FreeInstance");
        *(void **)&g->EnterInitializationMode = sym(f, "fmi3EnterInitializationMode");
        *(void **)&g->ExitInitializationMode = sym(f, "fmi3ExitInitializationMode");
        *(void **)&g->Terminate = sym(f, "fmi3Terminate");
        *(void **)&g->GetFloat64 = sym(f, "fmi3GetFloat64");
        *(void **)&g->SetFloat64 = sym(f, "fmi3SetFloat64");
        *(void **)&g->SetBoolean = sym(f, "fmi3SetBoolean");
        *(void **)&g->DoStep = sym(f, "fmi3DoStep");
        *(void **)&g->GetFMUState = sym(f, "fmi3GetFMUState");
        *(void **)&g->SetFMUState = sym(f, "fmi3SetFMUState");
        *(void **)&g->FreeFMUState = sym(f, "fmi3FreeFMUState");
        *(void **)&g->SerializedFMUStateSize = sym(f, "fmi3SerializedFMUStateSize");
        *(void **)&g->SerializeFMUState = sym(f, "fmi3SerializeFMUState");
        *(void **)&g->DeserializeFMUState = sym(f, "fmi3DeserializeFMUState");
        f->FreeInstance = a3_FreeInstance;
        f->SetupExperiment = a3_SetupExperiment;
        f->EnterInitializationMode = a3_EnterInitializationMode;
        f->ExitInitializationMode = a3_ExitInitializationMode;
        f->Terminate = a3_Terminate;
        f->GetReal = a3_GetReal;
        f->SetReal = a3_SetReal;
        f->SetBoolean = a3_SetBoolean;
        f->DoStep = a3_DoStep;
        f->GetFMUstate = a3_GetFMUstate;
        f->SetFMUstate = a3_SetFMUstate;
        f->FreeFMUstate = a3_FreeFMUstate;
        f->SerializedFMUstateSize = a3_SerializedFMUstateSize;
        f->SerializeFMUstate = a3_SerializeFMUstate;
        f->DeSerializeFMUstate = a3_DeSerializeFMUstate;
    }
}

static fmi2Component instantiate(Fmu *f, const char *name) {
    if (f->fmi3) {
        Inst3 *i = calloc(1, sizeof *i);
        i->f = f->fmi3;
        i->c = f->fmi3->InstantiateCoSimulation(name, f->guid, f->uri, 0, 0, 0, 0, NULL, 0, (void *)name,
                                                log_message3, NULL);
        if (!i->c) die("fmi3InstantiateCoSimulation returned NULL");
        return i;
    }
    fmi2Component c = f->Instantiate(name, 1 /* fmi2CoSimulation */, f->guid, f->uri, &callbacks, 0, 0);
    if (!c) die("fmi2Instantiate returned NULL");
    return c;
}

/* get -> serialize -> free -> deserialize: the returned state came back through bytes. */
static fmi2FMUstate round_trip_state(Fmu *f, fmi2Component c) {
    fmi2FMUstate s = NULL, s2 = NULL;
    size_t size = 0;
    OK(f->GetFMUstate(c, &s));
    if (!s) die("fmi2GetFMUstate gave NULL");
    OK(f->SerializedFMUstateSize(c, s, &size));
    char *buf = malloc(size);
    OK(f->SerializeFMUstate(c, s, buf, size));
    OK(f->FreeFMUstate(c, &s));
    if (s) die("fmi2FreeFMUstate did not clear the pointer");
    OK(f->DeSerializeFMUstate(c, buf, size, &s2));
    free(buf);
    if (!s2) die("fmi2DeSerializeFMUstate gave NULL");
    return s2;
}

/* ---------------------------------------------------------------------------------------------- */

typedef struct {
    Fmu *P, *Q;
    fmi2Component p, q;
    fmi2ValueReference vp_out[NP], vq_out[NC], v_y, v_xi_in[4], v_tau;
    int state_feedback;
    double po[NP], co[NC];
} Loop;

/* Plant outputs -> controller inputs -> u -> plant tau (masters/cosim.py, exchange). */
static void exchange(Loop *L) {
    OK(L->P->GetReal(L->p, L->vp_out, NP, L->po));
    OK(L->Q->SetReal(L->q, &L->v_y, 1, &L->po[0]));
    if (L->state_feedback) OK(L->Q->SetReal(L->q, L->v_xi_in, 4, &L->po[4]));
    OK(L->Q->GetReal(L->q, L->vq_out, NC, L->co));
    OK(L->P->SetReal(L->p, &L->v_tau, 1, &L->co[0]));
}

static int closed_loop(void) {
    Fmu P, Q;
    load(&P, "plant");
    load(&Q, "ctrl");
    double stop_arg = atof(arg("stop")), h = atof(arg("h"));
    int state_feedback = strcmp(arg("feedback"), "state") == 0;
    long n = lround(stop_arg / h);
    double stop = (double)n * h;
    int refused = 0;

    Loop L = {&P, &Q, NULL, NULL, {0}, {0}, 0, {0}, 0, state_feedback, {0}, {0}};
    for (int i = 0; i < NP; i++) L.vp_out[i] = vr("p", PLANT_OUT[i]);
    for (int i = 0; i < NC; i++) L.vq_out[i] = vr("c", CTRL_OUT[i]);
    for (int i = 0; i < 4; i++) L.v_xi_in[i] = vr("c", XI[i]);
    L.v_y = vr("c", "y");
    L.v_tau = vr("p", "tau");
    fmi2ValueReference p_unknown = vr("p", "unknown_vr"), c_unknown = vr("c", "unknown_vr");
    fmi2ValueReference v_of = vr("c", "output_feedback");

    L.p = instantiate(&P, "plant");
    L.q = instantiate(&Q, "controller");
    double stop_time = stop * (1 + 1e-12) + 1e-12;
    OK(P.SetupExperiment(L.p, 0, 0.0, 0.0, 1, stop_time));
    OK(P.EnterInitializationMode(L.p));
    OK(Q.SetupExperiment(L.q, 0, 0.0, 0.0, 1, stop_time));
    fmi2Boolean of = !state_feedback;
    OK(Q.SetBoolean(L.q, &v_of, 1, &of));
    OK(Q.EnterInitializationMode(L.q));

    /* Refused in initialization mode: doStep (wrong state), unknown vr, NaN. */
    double x = 0, nan_value = NAN;
    REFUSED(P.DoStep(L.p, 0.0, h, 1));
    REFUSED(Q.DoStep(L.q, 0.0, h, 1));
    REFUSED(P.GetReal(L.p, &p_unknown, 1, &x));
    REFUSED(Q.SetReal(L.q, &c_unknown, 1, &x));
    if (P.fmi3) { /* nValues other than nValueReferences */
        double two[2] = {0};
        REFUSED(P.fmi3->GetFloat64(((Inst3 *)L.p)->c, L.vp_out, 1, two, 2));
    }

    OK(P.ExitInitializationMode(L.p));
    OK(P.GetReal(L.p, L.vp_out, NP, L.po));
    OK(Q.SetReal(L.q, &L.v_y, 1, &L.po[0]));
    if (state_feedback) OK(Q.SetReal(L.q, L.v_xi_in, 4, &L.po[4]));
    OK(Q.ExitInitializationMode(L.q));
    if (P.fmi3) { /* a step without lastSuccessfulTime, in step mode */
        fmi3Boolean b[3];
        REFUSED(P.fmi3->DoStep(((Inst3 *)L.p)->c, 0.0, h, 1, &b[0], &b[1], &b[2], NULL));
    }

    long mid = n / 2;
    for (long k = 0; k < n; k++) {
        double t = (double)k * h;
        if (k == mid) {
            /* Refused calls mid-run: they must change nothing. */
            REFUSED(P.SetReal(L.p, &L.v_tau, 1, &nan_value));
            REFUSED(Q.SetReal(L.q, &L.v_y, 1, &nan_value));
            REFUSED(P.GetReal(L.p, &p_unknown, 1, &x));
            REFUSED(Q.GetReal(L.q, &c_unknown, 1, &x));
            REFUSED(P.SetReal(L.p, &p_unknown, 1, &x));
            REFUSED(P.DoStep(L.p, t + h, h, 1)); /* does not continue the previous step */
            /* Snapshot both (through serialized bytes), run ahead with another torque, restore. */
            fmi2FMUstate sp = round_trip_state(&P, L.p), sq = round_trip_state(&Q, L.q);
            double po0[NP], co0[NC];
            OK(P.GetReal(L.p, L.vp_out, NP, po0));
            OK(Q.GetReal(L.q, L.vq_out, NC, co0));
            for (int j = 0; j < 50; j++) {
                double tj = (double)(k + j) * h, push = 5.0;
                exchange(&L);
                OK(P.SetReal(L.p, &L.v_tau, 1, &push));
                OK(P.DoStep(L.p, tj, h, 0));
                OK(Q.DoStep(L.q, tj, h, 0));
            }
            OK(P.SetFMUstate(L.p, sp));
            OK(Q.SetFMUstate(L.q, sq));
            OK(P.FreeFMUstate(L.p, &sp));
            OK(Q.FreeFMUstate(L.q, &sq));
            double po1[NP], co1[NC];
            OK(P.GetReal(L.p, L.vp_out, NP, po1));
            OK(Q.GetReal(L.q, L.vq_out, NC, co1));
            if (memcmp(po0, po1, sizeof po0) || memcmp(co0, co1, sizeof co0))
                die("outputs after fmi2SetFMUstate differ from the snapshot's");
            printf("state-restore ok\n");
        }
        exchange(&L);
        OK(P.DoStep(L.p, t, h, 1));
        OK(Q.DoStep(L.q, t, h, 1));
    }
    exchange(&L);
    printf("theta1 %.17g %a\n", L.po[0], L.po[0]);
    printf("u %.17g %a\n", L.co[0], L.co[0]);
    printf("xi_hat1 %.17g %a\n", L.co[3], L.co[3]);

    OK(P.Terminate(L.p));
    OK(Q.Terminate(L.q));
    REFUSED(P.DoStep(L.p, stop, h, 1)); /* terminated */
    REFUSED(Q.DoStep(L.q, stop, h, 1));
    printf("refused %d\n", refused);
    P.FreeInstance(L.p);
    Q.FreeInstance(L.q);
    free(P.fmi3);
    free(Q.fmi3);
    dlclose(P.lib);
    dlclose(Q.lib);
    return 0;
}

/* ---------------------------------------------------------------------------------------------- */

static void one_cycle(Fmu *f, const char *prefix, long i) {
    char name[64];
    snprintf(name, sizeof name, "%s_%ld", f->label, i);
    fmi2Component c = instantiate(f, name);
    double h = 1e-3, value;
    OK(f->SetupExperiment(c, 0, 0.0, 0.0, 1, 1.0));
    fmi2ValueReference par = vr(prefix, "param"), in = vr(prefix, "input"), out = vr(prefix, "output");
    value = atof(arg_of(prefix, "param_value")) * (1.0 + 1e-3 * (double)(i % 100));
    OK(f->SetReal(c, &par, 1, &value));
    OK(f->EnterInitializationMode(c));
    OK(f->ExitInitializationMode(c));
    for (int k = 0; k < 5; k++) {
        double u = 0.01 * k;
        OK(f->SetReal(c, &in, 1, &u));
        OK(f->DoStep(c, k * h, h, 1));
    }
    fmi2FMUstate s = NULL;
    OK(f->GetFMUstate(c, &s));
    OK(f->DoStep(c, 5 * h, h, 0));
    OK(f->SetFMUstate(c, s));
    OK(f->FreeFMUstate(c, &s));
    fmi2FMUstate s2 = round_trip_state(f, c);
    OK(f->FreeFMUstate(c, &s2));
    OK(f->GetReal(c, &out, 1, &value));
    if (!isfinite(value)) die("non-finite output");
    OK(f->Terminate(c));
    f->FreeInstance(c);
}

static int cycles(void) {
    Fmu P, Q;
    load(&P, "plant");
    load(&Q, "ctrl");
    long n = atol(arg("n"));
    for (long i = 0; i < n; i++) {
        one_cycle(&P, "p", i);
        one_cycle(&Q, "c", i);
    }
    printf("cycles %ld\n", n);
    dlclose(P.lib);
    dlclose(Q.lib);
    return 0;
}

/* ---------------------------------------------------------------------------------------------- */
/* Model exchange: the closed loop as one ODE over both FMUs' states, classical RK4 of fixed step. */

static fmi2Component instantiate_me(Fmu *f, const char *name) {
    fmi2Component c = f->Instantiate(name, 0 /* fmi2ModelExchange */, f->guid, f->uri, &callbacks, 0, 0);
    if (!c) die("fmi2Instantiate(fmi2ModelExchange) returned NULL");
    return c;
}

static int me_loop(void) {
    Fmu P, Q;
    load(&P, "plant");
    load(&Q, "ctrl");
    long n = atol(arg("n"));
    double h = atof(arg("h")), theta1_start = atof(arg("theta1_start")), eps = atof(arg("eps"));
    int refused = 0;
    MeLoop L = {&P, &Q, NULL, NULL, vr("p", "theta1"), vr("p", "tau"), vr("c", "y"), vr("c", "u")};
    fmi2ValueReference v_ts = vr("p", "theta1_start"), v_eps = vr("c", "eps");
    L.p = instantiate_me(&P, "me_plant");
    L.q = instantiate_me(&Q, "me_controller");
    OK(P.SetupExperiment(L.p, 0, 0.0, 0.0, 0, 0.0));
    OK(P.SetReal(L.p, &v_ts, 1, &theta1_start));
    OK(P.EnterInitializationMode(L.p));
    OK(Q.SetupExperiment(L.q, 0, 0.0, 0.0, 0, 0.0));
    OK(Q.SetReal(L.q, &v_eps, 1, &eps));
    OK(Q.EnterInitializationMode(L.q));
    double x[NX], dx[NX], z[NZ_MAX], nominal[NX], th, u, nan_value = NAN;
    REFUSED(P.SetTime(L.p, 0.0));                 /* initialization mode */
    REFUSED(P.GetDerivatives(L.p, dx, NXP));      /* initialization mode */
    OK(P.ExitInitializationMode(L.p));
    OK(P.GetReal(L.p, &L.v_theta1, 1, &th));
    OK(Q.SetReal(L.q, &L.v_y, 1, &th));
    OK(Q.ExitInitializationMode(L.q));
    /* event mode: the initial event iteration */
    fmi2EventInfo info;
    OK(P.NewDiscreteStates(L.p, &info));
    OK(Q.NewDiscreteStates(L.q, &info));
    OK(P.EnterContinuousTimeMode(L.p));
    OK(Q.EnterContinuousTimeMode(L.q));
    OK(P.GetNominalsOfContinuousStates(L.p, nominal, NXP));
    OK(Q.GetNominalsOfContinuousStates(L.q, nominal + NXP, NXC));
    OK(P.GetContinuousStates(L.p, x, NXP));
    OK(Q.GetContinuousStates(L.q, x + NXP, NXC));

    long mid = n / 2;
    for (long k = 0; k < n; k++) {
        if (k == mid) {
            double t = (double)k * h, bad[NX];
            /* Refused calls mid-run: they must change nothing. */
            memcpy(bad, x, sizeof bad);
            bad[1] = nan_value;
            REFUSED(P.SetContinuousStates(L.p, bad, NXP));
            REFUSED(Q.SetContinuousStates(L.q, x + NXP, NXC + 1)); /* nx other than the model's */
            REFUSED(P.SetTime(L.p, nan_value));
            REFUSED(Q.SetTime(L.q, t - 1e-3));                     /* before the accepted time */
            REFUSED(P.GetDerivatives(L.p, NULL, NXP));
            REFUSED(Q.GetEventIndicators(L.q, z, NZ_MAX));         /* ni other than the model's */
            REFUSED(P.DoStep(L.p, t, h, 1));                       /* a co-simulation function */
            REFUSED(Q.NewDiscreteStates(L.q, &info));              /* continuous-time mode */
            /* Snapshot both (through serialized bytes), run ahead through an event, restore. */
            fmi2FMUstate sp = round_trip_state(&P, L.p), sq = round_trip_state(&Q, L.q);
            double x0[NX], xr[NX];
            memcpy(x0, x, sizeof x0);
            OK(P.EnterEventMode(L.p));
            OK(Q.EnterEventMode(L.q));
            OK(P.NewDiscreteStates(L.p, &info));
            OK(Q.NewDiscreteStates(L.q, &info));
            if (info.newDiscreteStatesNeeded || info.terminateSimulation) die("fmi2NewDiscreteStates asked for more");
            OK(P.EnterContinuousTimeMode(L.p));
            OK(Q.EnterContinuousTimeMode(L.q));
            for (int i = 0; i < NXP; i++) x[i] += 0.01; /* another trajectory */
            for (long j = 0; j < 50; j++) me_step(&L, k + j, h, x, &th, &u);
            OK(P.SetFMUstate(L.p, sp));
            OK(Q.SetFMUstate(L.q, sq));
            OK(P.FreeFMUstate(L.p, &sp));
            OK(Q.FreeFMUstate(L.q, &sq));
            OK(P.GetContinuousStates(L.p, xr, NXP));
            OK(Q.GetContinuousStates(L.q, xr + NXP, NXC));
            if (memcmp(x0, xr, sizeof x0)) die("continuous states after fmi2SetFMUstate differ from the snapshot's");
            memcpy(x, xr, sizeof x);
            REFUSED(P.SetTime(L.p, t - 1e-3)); /* the accepted time came back with the state */
            printf("state-restore ok\n");
        }
        me_step(&L, k, h, x, &th, &u);
    }
    size_t ni = (size_t)atol(arg("c.ni"));
    if (ni > NZ_MAX) die("c.ni too large");
    OK(Q.GetEventIndicators(L.q, z, ni));
    me_rhs(&L, (double)n * h, x, dx, &th, &u);
    printf("theta1 %.17g %a\n", th, th);
    printf("xi_hat1 %.17g %a\n", x[NXP], x[NXP]);
    OK(P.Terminate(L.p));
    OK(Q.Terminate(L.q));
    REFUSED(P.SetTime(L.p, 1.0)); /* terminated */
    REFUSED(Q.GetContinuousStates(L.q, NULL, NXC));
    printf("refused %d\n", refused);
    me_close(&L);
    return 0;
}

int main(int argc, char **argv) {
    static const Mode modes[] = {{"closed-loop", closed_loop}, {"cycles", cycles}, {"me-loop", me_loop}, {NULL, NULL}};
    return run_mode(argc, argv, modes);
}
