//! The torque at the motor shaft over a communication step: the inputs `tau` and `tau_d` as
//! Taylor polynomials of the derivatives the master set (`fmi2SetRealInputDerivatives`; they
//! apply to the next step only and are cleared when the input is set again or the step ends),
//! plus the built-in sinusoidal disturbance evaluated continuously.

use super::{Variables, vr};
use crate::fmi::description::ValueRef;
use crate::fmi::persist::{Persist, Reader, Writer};

#[derive(Clone, Debug, Default)]
pub struct Torque {
    /// d^k tau / dt^k, k = 1..3, at the start of the step.
    tau: [f64; 3],
    /// d^k tau_d / dt^k, k = 1..3.
    tau_d: [f64; 3],
}

/// `value + d1 s + d2 s^2/2 + d3 s^3/6`, differentiated `k` times with respect to s, at s.
fn taylor(value: f64, d: &[f64; 3], s: f64, k: u32) -> f64 {
    if *d == [0.0; 3] {
        // No derivatives set (the usual case): the sum below without its zero terms, to the bit
        // (`0.0 + value` as the sum starts; its divisions were a third of the plant's step).
        return if k == 0 { 0.0 + value } else { 0.0 };
    }
    let c = [value, d[0], d[1], d[2]];
    let mut sum = 0.0;
    let mut power = 1.0;
    let mut factorial = 1.0;
    for (j, coeff) in c.iter().enumerate().skip(k as usize) {
        let n = (j - k as usize) as f64;
        if n > 0.0 {
            power *= s;
            factorial *= n;
        }
        sum += coeff * power / factorial;
    }
    sum
}

impl Torque {
    /// d(t + s) = tau_d(t + s) + d_amplitude sin(d_frequency (t + s)).
    pub fn disturbance(&self, v: &Variables, t: f64, s: f64) -> f64 {
        let input = taylor(v.tau_d, &self.tau_d, s, 0);
        // Without the sinusoid (the default) skip its sin: half of the plant's step time.
        if v.d_amplitude == 0.0 {
            input
        } else {
            input + v.d_amplitude * (v.d_frequency * (t + s)).sin()
        }
    }

    /// tau(t + s) + d(t + s): the torque in eq 6.
    pub fn total(&self, v: &Variables, t: f64, s: f64) -> f64 {
        self.with_disturbance(v, s, self.disturbance(v, t, s))
    }

    /// tau(t + s) + d for a disturbance `d` at t + s already computed.
    pub fn with_disturbance(&self, v: &Variables, s: f64, d: f64) -> f64 {
        taylor(v.tau, &self.tau, s, 0) + d
    }

    /// d^k d / dt^k at t (k = 0..3).
    pub fn disturbance_rate(&self, v: &Variables, t: f64, k: u32) -> f64 {
        let input = taylor(v.tau_d, &self.tau_d, 0.0, k);
        if v.d_amplitude == 0.0 {
            return input;
        }
        let w = v.d_frequency;
        let phase = w * t + f64::from(k) * std::f64::consts::FRAC_PI_2;
        input + v.d_amplitude * w.powi(k as i32) * phase.sin()
    }

    /// d^k (tau + d) / dt^k at t (k = 0..3).
    pub fn total_rate(&self, v: &Variables, t: f64, k: u32) -> f64 {
        taylor(v.tau, &self.tau, 0.0, k) + self.disturbance_rate(v, t, k)
    }

    pub fn set_derivative(&mut self, input: ValueRef, order: i32, value: f64) {
        let slot = match input {
            vr::tau => &mut self.tau,
            vr::tau_d => &mut self.tau_d,
            _ => return,
        };
        if let Some(x) = slot.get_mut((order - 1) as usize) {
            *x = value;
        }
    }

    /// Setting an input again starts a new polynomial: its old derivatives no longer apply.
    pub fn value_set(&mut self, input: ValueRef) {
        match input {
            vr::tau => self.tau = [0.0; 3],
            vr::tau_d => self.tau_d = [0.0; 3],
            _ => {}
        }
    }

    pub fn step_done(&mut self) {
        *self = Torque::default();
    }
}

impl Persist for Torque {
    fn save(&self, w: &mut Writer) {
        w.f64s(&self.tau);
        w.f64s(&self.tau_d);
    }

    fn load(r: &mut Reader) -> Result<Self, String> {
        Ok(Torque {
            tau: r.finite_array("the derivatives of tau")?,
            tau_d: r.finite_array("the derivatives of tau_d")?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taylor_polynomial_and_its_derivatives() {
        let d = [2.0, 6.0, 12.0];
        // 1 + 2s + 3s^2 + 2s^3
        assert!((taylor(1.0, &d, 0.5, 0) - (1.0 + 1.0 + 0.75 + 0.25)).abs() < 1e-15);
        assert!((taylor(1.0, &d, 0.5, 1) - (2.0 + 3.0 + 1.5)).abs() < 1e-15);
        assert!((taylor(1.0, &d, 0.5, 2) - (6.0 + 6.0)).abs() < 1e-15);
        assert!((taylor(1.0, &d, 0.5, 3) - 12.0).abs() < 1e-15);
    }

    #[test]
    fn sinusoid_derivatives() {
        let v = Variables {
            d_amplitude: 0.3,
            d_frequency: 2.0,
            ..Variables::default()
        };
        let t = 0.7;
        let torque = Torque::default();
        let expected = [
            0.3 * (1.4f64).sin(),
            0.6 * (1.4f64).cos(),
            -1.2 * (1.4f64).sin(),
            -2.4 * (1.4f64).cos(),
        ];
        for (k, want) in expected.iter().enumerate() {
            assert!((torque.disturbance_rate(&v, t, k as u32) - want).abs() < 1e-14);
        }
    }
}
