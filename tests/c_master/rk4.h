/* The classical fourth-order Runge-Kutta step of fixed size h over n <= RK4_MAX states, shared by the
 * Model Exchange loops of cosim_driver.c (FMI 2.0) and fmi3_master.c (FMI 3.0): x(t) -> x(t + h), the
 * derivatives from rhs(loop, t, x, dx). */
#ifndef RK4_H
#define RK4_H

#define RK4_MAX 16

typedef void (*Rk4Rhs)(void *loop, double t, const double *x, double *dx);

static void rk4_step(Rk4Rhs rhs, void *loop, double t, double h, double *x, int n) {
    double k1[RK4_MAX], k2[RK4_MAX], k3[RK4_MAX], k4[RK4_MAX], y[RK4_MAX];
    rhs(loop, t, x, k1);
    for (int i = 0; i < n; i++) y[i] = x[i] + h / 2 * k1[i];
    rhs(loop, t + h / 2, y, k2);
    for (int i = 0; i < n; i++) y[i] = x[i] + h / 2 * k2[i];
    rhs(loop, t + h / 2, y, k3);
    for (int i = 0; i < n; i++) y[i] = x[i] + h * k3[i];
    rhs(loop, t + h, y, k4);
    for (int i = 0; i < n; i++) x[i] = x[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

#endif
