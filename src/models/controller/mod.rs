//! `SmcHgoController`: sliding-mode control (eqs 25-29) on the measured normal-form state (state
//! feedback) or on the estimate of a high-gain observer driven by the measured link angle only
//! (output feedback, eqs 35-39). In co-simulation u is computed at the communication point and
//! held over the step; in model exchange u is a continuous function of the states xi_hat (the
//! observer, eqs 35-38) and the inputs, and the event indicators mark the kinks of the law.

mod generated {
    include!(concat!(env!("OUT_DIR"), "/SmcHgoController.rs"));
}
pub mod observer;
#[cfg(test)]
mod observer_tests;
pub mod reconstruction;
pub mod smc;

pub use generated::{GUID, INFO, Interfaces, MODEL_DESCRIPTION, Variables, vr};

use nalgebra::Vector4;

use crate::fmi::description::ValueRef;
use crate::fmi::persist::{Persist, Reader, Writer};
use crate::fmi::model::{ContinuousStates, Model, ModelExchange, Report, Value};
use crate::models::dynamics::{Parameters, parameters_of};
use observer::{Gains, Observer};
use reconstruction::{Samples, trusted_step};
use smc::{Command, Design, Reference};

/// A `doStep` needing more observer substeps than this is refused.
pub const MAX_SUBSTEPS: f64 = 1e7;

#[derive(Clone, Debug)]
pub struct SmcHgoController {
    v: Variables,
    /// `None` until initialized.
    observer: Option<Observer>,
    samples: Samples,
    /// Derivatives of y set by the master for the next step, and the highest order set.
    y_derivatives: [f64; 3],
    y_derivative_order: usize,
    warned: bool,
    /// `trusted_step(eps, p)` for p = 0..=3, computed when eps is fixed (a cache: `powf` per step
    /// was a tenth of the step's time).
    trusted: [f64; 4],
}

fn trusted_steps(eps: f64) -> [f64; 4] {
    std::array::from_fn(|order| trusted_step(eps, order))
}

/// s^3 + a s^2 + b s + c is Hurwitz.
fn hurwitz3(a: f64, b: f64, c: f64) -> bool {
    a > 0.0 && c > 0.0 && a * b > c
}

/// s^4 + a1 s^3 + a2 s^2 + a3 s + a4 is Hurwitz (Routh).
fn hurwitz4([a1, a2, a3, a4]: [f64; 4]) -> bool {
    a1 > 0.0 && a3 > 0.0 && a4 > 0.0 && a1 * a2 > a3 && a1 * a2 * a3 > a3 * a3 + a1 * a1 * a4
}

impl SmcHgoController {
    /// The nominal model used by F and b.
    pub fn parameters(&self) -> Parameters {
        parameters_of!(&self.v)
    }

    pub fn design(&self) -> Design {
        let v = &self.v;
        Design {
            c: [v.c1, v.c2, v.c3],
            beta: v.disturbance_bound + v.reaching_gain,
            boundary_layer: v.boundary_layer,
            u_max: v.saturate.then_some(v.u_max),
        }
    }

    fn gains(&self) -> Gains {
        let v = &self.v;
        Gains {
            eps: v.eps,
            alpha: [v.alpha1, v.alpha2, v.alpha3, v.alpha4],
        }
    }

    /// The observer's state, or the one initialization will start it from.
    pub fn xi_hat(&self) -> Vector4<f64> {
        match &self.observer {
            Some(o) => o.xi_hat(),
            None => {
                let v = &self.v;
                let first = if v.observer_init_from_y {
                    v.y
                } else {
                    v.xi_hat1_start
                };
                Vector4::new(first, v.xi_hat2_start, v.xi_hat3_start, v.xi_hat4_start)
            }
        }
    }

    /// The state the SMC uses: estimates (saturated where a limit is set) or measurements.
    pub fn feedback_state(&self) -> Vector4<f64> {
        let v = &self.v;
        if !v.output_feedback {
            return Vector4::new(v.xi1, v.xi2, v.xi3, v.xi4);
        }
        let limits = [
            v.xi_hat_limit1,
            v.xi_hat_limit2,
            v.xi_hat_limit3,
            v.xi_hat_limit4,
        ];
        let mut xi = self.xi_hat();
        for (x, limit) in xi.iter_mut().zip(limits) {
            if limit > 0.0 {
                *x = x.clamp(-limit, limit);
            }
        }
        xi
    }

    /// The reference inputs: theta1_ref and its four derivatives (all 0: regulation).
    pub fn reference(&self) -> Reference {
        let v = &self.v;
        Reference([
            v.theta1_ref,
            v.theta1_ref_d1,
            v.theta1_ref_d2,
            v.theta1_ref_d3,
            v.theta1_ref_d4,
        ])
    }

    /// The law (eq 28, or its tracking form) on the state the SMC uses.
    pub fn command(&self) -> Command {
        let p = self.parameters();
        let xi = self.feedback_state();
        self.design()
            .command_with_f(&p, &xi, p.f(&xi), &self.reference())
    }

    /// The law at the current state (eq 28, as [`command`](Self::command)) and the observer's
    /// vector field driven by y and that applied u (eqs 35-38; model exchange's derivatives).
    fn law_and_rate(&self) -> (Command, Vector4<f64>) {
        let p = self.parameters();
        let xi_hat = self.xi_hat();
        let feedback = self.feedback_state();
        // F(xi_hat) drives the observer, F of the feedback state the law: one evaluation when
        // they are the same state (output feedback inside the estimate limits).
        let f_hat = p.f(&xi_hat);
        let f = if feedback == xi_hat {
            f_hat
        } else {
            p.f(&feedback)
        };
        let cmd = self
            .design()
            .command_with_f(&p, &feedback, f, &self.reference());
        let rate = observer::rate(&self.gains(), &p, &xi_hat, f_hat, self.v.y, cmd.u);
        (cmd, rate)
    }

    /// y over the next step, and the order of the reconstruction used for it.
    fn y_polynomial(&self) -> ([f64; 4], usize) {
        if self.y_derivative_order > 0 {
            let d = self.y_derivatives;
            ([self.v.y, d[0], d[1], d[2]], self.y_derivative_order)
        } else {
            let order = self.v.y_extrapolation_order as usize;
            (self.samples.extrapolation(order), order)
        }
    }
}

/// The serialized controller: its variables, the observer (defined flag, d and chain, zeros when
/// not defined; its gains and nominal model are the fixed parameters', its propagator a cache),
/// the samples of y, the input derivatives of y and their order, and the warned flag.
impl Persist for SmcHgoController {
    fn save(&self, w: &mut Writer) {
        self.v.save(w);
        w.bool(self.observer.is_some());
        let (d, chain) = self
            .observer
            .as_ref()
            .map_or_else(Default::default, Observer::parts);
        w.f64s(d.as_slice());
        w.f64s(chain.as_slice());
        self.samples.save(w);
        w.f64s(&self.y_derivatives);
        w.u64(self.y_derivative_order as u64);
        w.bool(self.warned);
    }

    fn load(r: &mut Reader) -> Result<Self, String> {
        let v = Variables::load(r)?;
        let v_eps = v.eps;
        let defined = r.bool("the observer's defined flag")?;
        let d = Vector4::from(r.finite_array::<4>("the observer's deviation d")?);
        let chain = Vector4::from(r.finite_array::<4>("the observer's chain")?);
        // One encoding per state: an undefined observer is written as zeros, and only so read,
        // so that accepted bytes serialize back to the same bytes.
        if !defined && d.iter().chain(chain.iter()).any(|x| x.to_bits() != 0) {
            return Err("the observer is undefined, but its deviation or chain is not 0".into());
        }
        let samples = Samples::load(r)?;
        let y_derivatives = r.finite_array("the input derivatives of y")?;
        let order = r.u64("the order of the input derivatives of y")?;
        if order > y_derivatives.len() as u64 {
            return Err(format!(
                "the order of the input derivatives of y is {order}, not in 0..=3"
            ));
        }
        let warned = r.bool("the warned flag")?;
        let mut c = SmcHgoController {
            v,
            observer: None,
            samples,
            y_derivatives,
            y_derivative_order: order as usize,
            warned,
            trusted: trusted_steps(v_eps),
        };
        if defined {
            c.observer = Some(Observer::from_parts(c.gains(), c.parameters(), d, chain));
        }
        Ok(c)
    }
}

impl Model for SmcHgoController {
    generated_items!();

    fn new(v: Variables) -> Self {
        SmcHgoController {
            trusted: trusted_steps(v.eps),
            v,
            observer: None,
            samples: Samples::default(),
            y_derivatives: [0.0; 3],
            y_derivative_order: 0,
            warned: false,
        }
    }

    fn check(&self, vr: ValueRef, value: Value) -> Result<(), String> {
        let positive = matches!(vr, vr::M | vr::L | vr::g | vr::K | vr::I | vr::J | vr::eps);
        let nonnegative = matches!(vr, vr::reaching_gain | vr::disturbance_bound | vr::u_max);
        match value {
            Value::Real(x) if positive && x <= 0.0 => Err(format!("must be > 0 (got {x})")),
            Value::Real(x) if nonnegative && x < 0.0 => Err(format!("must be >= 0 (got {x})")),
            _ => Ok(()),
        }
    }

    fn value_set(&mut self, vr: ValueRef) {
        if vr == vr::y {
            self.y_derivative_order = 0;
            self.y_derivatives = [0.0; 3];
        }
    }

    fn update(&mut self, _time: f64) {
        let p = self.parameters();
        let design = self.design();
        let xi_hat = self.xi_hat();
        let (cmd, rate) = self.law_and_rate();
        let v = &mut self.v;
        v.b = p.b();
        v.beta = design.beta;
        (v.u, v.u_smc, v.s) = (cmd.u, cmd.u_smc, cmd.s);
        (v.xi_hat1, v.xi_hat2, v.xi_hat3, v.xi_hat4) = (xi_hat[0], xi_hat[1], xi_hat[2], xi_hat[3]);
        (v.der_xi_hat1, v.der_xi_hat2, v.der_xi_hat3, v.der_xi_hat4) =
            (rate[0], rate[1], rate[2], rate[3]);
    }

    fn initialize(&mut self, start_time: f64, report: &mut dyn Report) -> Result<(), String> {
        let v = &self.v;
        if v.saturate && v.u_max <= 0.0 {
            return Err(format!(
                "u_max = {} must be > 0 when saturate = true",
                v.u_max
            ));
        }
        if !hurwitz3(v.c3, v.c2, v.c1) {
            report.warning(&format!(
                "s^3 + c3 s^2 + c2 s + c1 with c = ({}, {}, {}) is not Hurwitz: the sliding motion is unstable",
                v.c1, v.c2, v.c3
            ));
        }
        let alpha = [v.alpha1, v.alpha2, v.alpha3, v.alpha4];
        if !hurwitz4(alpha) {
            report.warning(&format!("the observer polynomial with alpha = {alpha:?} is not Hurwitz: the observer diverges"));
        }
        self.observer = Some(Observer::new(
            self.gains(),
            self.parameters(),
            self.xi_hat(),
        ));
        self.samples.record(start_time, self.v.y);
        self.trusted = trusted_steps(self.v.eps);
        Ok(())
    }

    fn check_step(&self, step: f64) -> Result<(), String> {
        let dt = observer::max_substep(self.v.eps);
        if crate::numerics::rk4::too_many_substeps(step, dt, MAX_SUBSTEPS) {
            let n = crate::numerics::rk4::substeps(step, dt);
            return Err(format!(
                "a step of {step} s needs {n:e} observer substeps of {dt} s; at most {MAX_SUBSTEPS:e} per step"
            ));
        }
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64, report: &mut dyn Report) -> Result<(), String> {
        self.samples.record(time, self.v.y);
        let u = self.command().u;
        let (y, order) = self.y_polynomial();
        let configured = if self.y_derivative_order > 0 {
            order
        } else {
            self.v.y_extrapolation_order as usize
        };
        let trusted = self.trusted[configured.min(3)];
        if step > trusted && !self.warned {
            self.warned = true;
            let how = if self.y_derivative_order > 0 {
                format!("y's Taylor polynomial of order {order} from the input derivatives")
            } else if configured == 0 {
                "y held over the step (y_extrapolation_order = 0)".to_string()
            } else {
                format!("y extrapolated with order {configured}")
            };
            report.warning(&format!(
                "communication step {step} s is too large for eps = {} s with {how}: the observer's estimates \
                 will be biased and the loop may run away; the largest step trusted is {trusted:.3e} s \
                 (h <= 0.1 eps^(4/(p+2)); a higher reconstruction order or input derivatives of y allow larger steps)",
                self.v.eps
            ));
        }
        let observer = self.observer.as_mut().ok_or("not initialized")?;
        let before = observer.parts();
        observer.advance(u, y, step);
        let xi_hat = observer.xi_hat();
        if !xi_hat.iter().all(|x| x.is_finite()) {
            // Keep the last finite estimate, as the plant keeps its last finite state.
            observer.set_parts(before);
            return Err(format!("the observer state became non-finite: {xi_hat:?}"));
        }
        self.y_derivative_order = 0;
        self.y_derivatives = [0.0; 3];
        Ok(())
    }

    fn set_input_derivative(&mut self, vr: ValueRef, order: i32, value: f64) {
        if vr == vr::y {
            let k = (order - 1) as usize;
            self.y_derivatives[k] = value;
            self.y_derivative_order = self.y_derivative_order.max(k + 1);
        }
    }
}

impl ModelExchange for SmcHgoController {
    /// The kinks of the law, in the XML's order: |s| = boundary_layer (s = 0 for sgn),
    /// |u_smc| = u_max, |xi_hat_i| = xi_hat_limit_i; 1 for a kink not in use.
    fn event_indicators(&self, _time: f64, z: &mut [f64]) {
        let v = &self.v;
        let cmd = self.command();
        z[0] = if v.boundary_layer > 0.0 {
            cmd.s.abs() - v.boundary_layer
        } else {
            cmd.s
        };
        z[1] = if v.saturate {
            cmd.u_smc.abs() - v.u_max
        } else {
            1.0
        };
        let limits = [
            v.xi_hat_limit1,
            v.xi_hat_limit2,
            v.xi_hat_limit3,
            v.xi_hat_limit4,
        ];
        let xi_hat = self.xi_hat();
        for (i, limit) in limits.into_iter().enumerate() {
            z[2 + i] = if v.output_feedback && limit > 0.0 {
                xi_hat[i].abs() - limit
            } else {
                1.0
            };
        }
    }
}

impl ContinuousStates for SmcHgoController {
    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.xi_hat().as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        let xi_hat = Vector4::from_column_slice(x);
        match self.observer.as_mut() {
            Some(observer) => observer.set_xi_hat(xi_hat),
            None => {
                self.observer = Some(Observer::new(self.gains(), self.parameters(), xi_hat));
            }
        }
    }

    /// eps^-(i-1) for xi_hat_i: the scale of the observer's transient (its peaking), which is
    /// also the scaling that makes its dynamics O(1/eps) in every row. With these, a solver's
    /// error control and Newton iteration see well-scaled states for any eps (the XML's nominal
    /// attributes are these at the default eps = 0.01).
    fn nominals(&self, x: &mut [f64]) {
        let eps = self.v.eps;
        for (i, nominal) in x.iter_mut().enumerate() {
            *nominal = eps.powi(-(i as i32));
        }
    }

    fn derivatives(&self, _time: f64, dx: &mut [f64]) {
        dx.copy_from_slice(self.law_and_rate().1.as_slice());
    }
}
