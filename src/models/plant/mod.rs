//! `FlexibleJointPlant`: the nonlinear SFJRM (eqs 3-6) with a matched torque disturbance,
//! integrated by RK4 in substeps no longer than `max_step` (co-simulation), or its right-hand
//! side given to the importer's solver (model exchange; states theta1, omega1, theta2, omega2).

mod generated {
    include!(concat!(env!("OUT_DIR"), "/FlexibleJointPlant.rs"));
}
mod derivatives;
mod torque;

pub use generated::{GUID, INFO, Interfaces, MODEL_DESCRIPTION, Variables, vr};

use nalgebra::Vector4;

use crate::fmi::description::ValueRef;
use crate::fmi::persist::{Persist, Reader, Writer};
use crate::fmi::model::{ContinuousStates, Model, ModelExchange, Report, Value};
use crate::models::dynamics::{Parameters, parameters_of};
use crate::numerics::rk4;
use torque::Torque;

/// A `doStep` needing more RK4 substeps than this is refused (no endless substepping).
pub const MAX_SUBSTEPS: f64 = 1e7;

#[derive(Clone, Debug)]
pub struct FlexibleJointPlant {
    v: Variables,
    /// Physical state (theta1, omega1, theta2, omega2); `None` until initialized, when the
    /// outputs follow the `*_start` parameters.
    z: Option<Vector4<f64>>,
    torque: Torque,
    /// The time of the last `update`: the current communication point.
    t: f64,
}

impl FlexibleJointPlant {
    pub fn parameters(&self) -> Parameters {
        parameters_of!(&self.v)
    }

    fn start_state(&self) -> Vector4<f64> {
        let v = &self.v;
        Vector4::new(
            v.theta1_start,
            v.omega1_start,
            v.theta2_start,
            v.omega2_start,
        )
    }

    /// The physical state now.
    pub fn state(&self) -> Vector4<f64> {
        self.z.unwrap_or_else(|| self.start_state())
    }
}

/// The serialized plant: its variables, then z (defined flag and 4 values, zeros when not
/// defined), the input-derivative polynomials and t.
impl Persist for FlexibleJointPlant {
    fn save(&self, w: &mut Writer) {
        self.v.save(w);
        w.bool(self.z.is_some());
        w.f64s(self.z.unwrap_or_default().as_slice());
        self.torque.save(w);
        w.f64(self.t);
    }

    fn load(r: &mut Reader) -> Result<Self, String> {
        let v = Variables::load(r)?;
        let defined = r.bool("the state's defined flag")?;
        let z = Vector4::from(r.finite_array::<4>("the state z")?);
        // One encoding per state: an undefined z is written as zeros, and only so read, so that
        // accepted bytes serialize back to the same bytes.
        if !defined && z.iter().any(|x| x.to_bits() != 0) {
            return Err("the state z is undefined, but its values are not 0".into());
        }
        let torque = Torque::load(r)?;
        let t = r.finite("the time t")?;
        Ok(FlexibleJointPlant {
            v,
            z: defined.then_some(z),
            torque,
            t,
        })
    }
}

impl Model for FlexibleJointPlant {
    generated_items!();

    fn new(v: Variables) -> Self {
        FlexibleJointPlant {
            v,
            z: None,
            torque: Torque::default(),
            t: 0.0,
        }
    }

    fn check(&self, vr: ValueRef, value: Value) -> Result<(), String> {
        let positive = matches!(
            vr,
            vr::M | vr::L | vr::g | vr::K | vr::I | vr::J | vr::max_step
        );
        match value {
            Value::Real(x) if positive && x <= 0.0 => Err(format!("must be > 0 (got {x})")),
            _ => Ok(()),
        }
    }

    fn value_set(&mut self, vr: ValueRef) {
        self.torque.value_set(vr);
    }

    fn update(&mut self, time: f64) {
        self.t = time;
        let z = self.state();
        let xi = self.parameters().normal_form(&z);
        let v = &mut self.v;
        (v.theta1, v.omega1, v.theta2, v.omega2) = (z[0], z[1], z[2], z[3]);
        (v.xi1, v.xi2, v.xi3, v.xi4) = (xi[0], xi[1], xi[2], xi[3]);
        v.d = self.torque.disturbance(v, time, 0.0);
        // The derivatives of the states, as `derivatives` gives them (omega1' is xi3, eq 14).
        let torque = self.torque.with_disturbance(&self.v, 0.0, self.v.d);
        let motor = self.parameters().motor_acceleration(&z, torque);
        let v = &mut self.v;
        (v.der_theta1, v.der_omega1, v.der_theta2, v.der_omega2) = (z[1], xi[2], z[3], motor);
    }

    fn initialize(&mut self, _start_time: f64, _report: &mut dyn Report) -> Result<(), String> {
        self.z = Some(self.start_state());
        Ok(())
    }

    fn check_step(&self, step: f64) -> Result<(), String> {
        if rk4::too_many_substeps(step, self.v.max_step, MAX_SUBSTEPS) {
            let n = rk4::substeps(step, self.v.max_step);
            return Err(format!(
                "a step of {step} s needs {n:e} RK4 substeps of max_step = {} s; at most {MAX_SUBSTEPS:e} per step",
                self.v.max_step
            ));
        }
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64, _report: &mut dyn Report) -> Result<(), String> {
        let p = self.parameters();
        let n = rk4::substeps(step, self.v.max_step);
        let dt = step / n;
        let (v, torque) = (&self.v, &self.torque);
        let rhs = |s: f64, z: &Vector4<f64>| p.rhs(z, torque.total(v, time, s));
        let mut z = self.state();
        for k in 0..n as u64 {
            z = rk4::step(rhs, k as f64 * dt, &z, dt);
        }
        if !z.iter().all(|x| x.is_finite()) {
            return Err(format!("the state became non-finite: {z:?}"));
        }
        self.z = Some(z);
        self.torque.step_done();
        Ok(())
    }

    fn set_input_derivative(&mut self, vr: ValueRef, order: i32, value: f64) {
        self.torque.set_derivative(vr, order, value);
    }

    fn output_derivative(&self, vr: ValueRef, order: i32) -> Option<f64> {
        let torque = |k| self.torque.total_rate(&self.v, self.t, k);
        let disturbance = |k| self.torque.disturbance_rate(&self.v, self.t, k);
        let u = [torque(0), torque(1), torque(2)];
        let d = [disturbance(1), disturbance(2), disturbance(3)];
        derivatives::of_output(&self.parameters(), &self.state(), u, d, vr, order)
    }
}

impl ModelExchange for FlexibleJointPlant {
    /// The plant declares no event indicators: its right-hand side is smooth.
    fn event_indicators(&self, _time: f64, _z: &mut [f64]) {}
}

impl ContinuousStates for FlexibleJointPlant {
    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.state().as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.z = Some(Vector4::from_column_slice(x));
    }

    /// Eqs 3-6 with the inputs now and the disturbance at `time`.
    fn derivatives(&self, time: f64, dx: &mut [f64]) {
        let torque = self.torque.total(&self.v, time, 0.0);
        let rate = self.parameters().rhs(&self.state(), torque);
        dx.copy_from_slice(rate.as_slice());
    }
}

#[cfg(test)]
mod tests;
