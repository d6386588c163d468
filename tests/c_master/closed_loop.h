/* The closed loop of the two masters cosim_driver.c (FMI 2.0) and fmi3_master.c (FMI 3.0); header-only,
 * beside them, as fmi_c.h and rk4.h.
 *
 * - The variables the co-simulation loop exchanges: PLANT_OUT (NP), CTRL_OUT (NC), XI.
 * - The model-exchange loop: the plant's and the controller's states as one ODE of NX = NXP + NXC states,
 *   output feedback (plant theta1 -> controller y, controller u -> plant tau), classical RK4 of fixed step
 *   (rk4.h), the order of tests/c_master/test_threads.py's MeLoop: MeLoop, me_rhs, me_step, me_close.
 *
 * Before including it a program includes fmi_c.h, defines OK(call) (exits naming the call when it does not
 * return OK) and the type Fmu: its library lib and, as members of the same names, the standard's SetTime,
 * SetContinuousStates, CompletedIntegratorStep and FreeInstance; and it defines:
 *   ME_API                            "fmi2" or "fmi3", for the messages
 *   ME_BOOLEAN                        the standard's Boolean
 *   ME_DERIVATIVES                    the member that gets the derivatives of the continuous states
 *   ME_GET_REAL(f, c, vr, v)          one Real (Float64) of instance c of *f: get, set
 *   ME_SET_REAL(f, c, vr, v)
 *   ME_FAIL(what)                     exits with the message what
 * A failing call is named as the program writes it: ME_OK expands the macros above in it first (the
 * sizes are enumeration constants, which stay names).
 */
#ifndef CLOSED_LOOP_H
#define CLOSED_LOOP_H

#include "rk4.h"

enum { NP = 9, NC = 7 };
static const char *PLANT_OUT[NP] = {"theta1", "omega1", "theta2", "omega2", "xi1", "xi2", "xi3", "xi4", "d"};
static const char *CTRL_OUT[NC] = {"u", "u_smc", "s", "xi_hat1", "xi_hat2", "xi_hat3", "xi_hat4"};
static const char *XI[4] = {"xi1", "xi2", "xi3", "xi4"};

/* ---- model exchange ---- */
enum { NXP = 4, NXC = 4, NX = NXP + NXC, NZ_MAX = 16 };

#define ME_OK(call) OK(call)

typedef struct {
    Fmu *P, *Q;
    void *p, *q; /* the plant's and the controller's instances */
    unsigned int v_theta1, v_tau, v_y, v_u;
} MeLoop;

/* The derivatives at (t, x) (tests/c_master/test_threads.py MeLoop.rhs: states, theta1 -> y, u -> tau). */
static void me_rhs(MeLoop *L, double t, const double *x, double *dx, double *theta1, double *u) {
    ME_OK(L->P->SetTime(L->p, t));
    ME_OK(L->P->SetContinuousStates(L->p, x, NXP));
    ME_OK(L->Q->SetTime(L->q, t));
    ME_OK(L->Q->SetContinuousStates(L->q, x + NXP, NXC));
    ME_OK(ME_GET_REAL(L->P, L->p, &L->v_theta1, theta1));
    ME_OK(ME_SET_REAL(L->Q, L->q, &L->v_y, theta1));
    ME_OK(ME_GET_REAL(L->Q, L->q, &L->v_u, u));
    ME_OK(ME_SET_REAL(L->P, L->p, &L->v_tau, u));
    ME_OK(L->P->ME_DERIVATIVES(L->p, dx, NXP));
    ME_OK(L->Q->ME_DERIVATIVES(L->q, dx + NXP, NXC));
}

static void me_derivatives(void *loop, double t, const double *x, double *dx) {
    double theta1, u;
    me_rhs((MeLoop *)loop, t, x, dx, &theta1, &u);
}

/* Step k of h: x from t = k h to (k + 1) h, and theta1 and u there, the accepted point. */
static void me_step(MeLoop *L, long k, double h, double *x, double *theta1, double *u) {
    double dx[NX];
    rk4_step(me_derivatives, L, (double)k * h, h, x, NX);
    me_rhs(L, (double)(k + 1) * h, x, dx, theta1, u); /* the accepted point */
    ME_BOOLEAN enter = 1, stop = 1;
    ME_OK(L->P->CompletedIntegratorStep(L->p, 1, &enter, &stop));
    if (enter || stop) ME_FAIL("plant: " ME_API "CompletedIntegratorStep asked for an event or to stop");
    ME_OK(L->Q->CompletedIntegratorStep(L->q, 1, &enter, &stop));
    if (enter || stop) ME_FAIL("controller: " ME_API "CompletedIntegratorStep asked for an event or to stop");
}

/* After the loop: frees both instances and closes both libraries. */
static void me_close(MeLoop *L) {
    L->P->FreeInstance(L->p);
    L->Q->FreeInstance(L->q);
    dlclose(L->P->lib);
    dlclose(L->Q->lib);
}

#endif
