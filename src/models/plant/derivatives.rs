//! Exact time derivatives of the plant's outputs (`fmi2GetRealOutputDerivatives`), from the
//! state and the torque's derivatives: theta1 -> (omega1, xi3, xi4) as the normal form says.

use nalgebra::Vector4;

use super::vr;
use crate::fmi::description::ValueRef;
use crate::models::dynamics::Parameters;

/// `u` = (tau + d) and its first two time derivatives; `d` = the first three derivatives of the
/// disturbance. `None` for an order the equations do not give without higher input derivatives.
pub fn of_output(
    p: &Parameters,
    z: &Vector4<f64>,
    u: [f64; 3],
    d: [f64; 3],
    output: ValueRef,
    order: i32,
) -> Option<f64> {
    let xi = p.normal_form(z);
    let b = p.b();
    let k_j = p.K / p.J;
    // Derivatives of xi4 (eq 19) and of the motor acceleration omega2' (eq 6).
    let jerk_rate = || p.f(&xi) + b * u[0];
    let jerk_accel = || p.f_rate(&xi) + b * u[1];
    let motor_accel = k_j * (z[0] - z[2]) + u[0] / p.J;
    let motor_jerk = k_j * (z[1] - z[3]) + u[1] / p.J;
    let chain: [Option<f64>; 3] = match output {
        vr::theta1 | vr::xi1 => [Some(xi[1]), Some(xi[2]), Some(xi[3])],
        vr::omega1 | vr::xi2 => [Some(xi[2]), Some(xi[3]), Some(jerk_rate())],
        vr::xi3 => [Some(xi[3]), Some(jerk_rate()), Some(jerk_accel())],
        vr::xi4 => [Some(jerk_rate()), Some(jerk_accel()), None],
        vr::theta2 => [Some(z[3]), Some(motor_accel), Some(motor_jerk)],
        vr::omega2 => [
            Some(motor_accel),
            Some(motor_jerk),
            Some(k_j * (xi[2] - motor_accel) + u[2] / p.J),
        ],
        vr::d => [Some(d[0]), Some(d[1]), Some(d[2])],
        _ => [None; 3],
    };
    chain
        .get(usize::try_from(order - 1).ok()?)
        .copied()
        .flatten()
}
