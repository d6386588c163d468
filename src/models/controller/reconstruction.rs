//! What the observer sees of y inside a communication step [t, t+h]: a polynomial, given by its
//! Taylor coefficients (y, y', y'', y''') at t. Either the master's input derivatives, or the
//! polynomial through the controller's last samples (order 0 = hold, the plain FMI semantics).

use crate::fmi::persist::{Persist, Reader, Writer};

/// The last samples (t, y), newest first.
#[derive(Clone, Debug, Default)]
pub struct Samples {
    times: [f64; 4],
    values: [f64; 4],
    len: usize,
}

impl Samples {
    /// Record y(t); a sample at the time of the newest one replaces it.
    pub fn record(&mut self, t: f64, y: f64) {
        if self.len > 0 && t == self.times[0] {
            self.values[0] = y;
            return;
        }
        self.times.copy_within(0..3, 1);
        self.values.copy_within(0..3, 1);
        self.times[0] = t;
        self.values[0] = y;
        self.len = (self.len + 1).min(4);
    }

    /// Taylor coefficients at the newest sample of the polynomial of degree min(order, len-1)
    /// through the newest samples (Newton's divided differences, any spacing).
    pub fn extrapolation(&self, order: usize) -> [f64; 4] {
        let n = order.min(self.len.saturating_sub(1)) + 1;
        if self.len == 0 {
            return [0.0; 4];
        }
        // Divided differences on the nodes x_j = t_j - t_0 (x_0 = 0).
        let x: [f64; 4] = std::array::from_fn(|j| self.times[j] - self.times[0]);
        let mut dd = self.values;
        for level in 1..n {
            for j in (level..n).rev() {
                dd[j] = (dd[j] - dd[j - 1]) / (x[j] - x[j - level]);
            }
        }
        // P(s) = sum_k dd[k] prod_{j<k} (s - x_j), expanded in powers of s.
        let mut coeffs = [0.0; 4];
        let mut basis = [1.0, 0.0, 0.0, 0.0];
        for k in 0..n {
            for (c, b) in coeffs.iter_mut().zip(basis) {
                *c += dd[k] * b;
            }
            // basis *= (s - x_k)
            let mut next = [0.0; 4];
            for i in 0..3 {
                next[i + 1] += basis[i];
                next[i] -= x[k] * basis[i];
            }
            basis = next;
        }
        [coeffs[0], coeffs[1], 2.0 * coeffs[2], 6.0 * coeffs[3]]
    }
}

/// All four slots (unused ones are 0), then the number of samples.
impl Persist for Samples {
    fn save(&self, w: &mut Writer) {
        w.f64s(&self.times);
        w.f64s(&self.values);
        w.u64(self.len as u64);
    }

    fn load(r: &mut Reader) -> Result<Self, String> {
        let times: [f64; 4] = r.finite_array("the sample times")?;
        let values = r.finite_array("the samples of y")?;
        let len = r.u64("the number of samples")?;
        if len > 4 {
            return Err(format!("{len} samples of y, at most 4"));
        }
        let len = len as usize;
        for i in 0..len {
            if times[..i].contains(&times[i]) {
                return Err(format!("the sample times {:?} repeat", &times[..len]));
            }
        }
        Ok(Samples { times, values, len })
    }
}

/// The largest communication step trusted for an order-p reconstruction: the rule of thumb
/// h << eps^(4/(p+2)) of the spec (eps^2 for hold, eps for p = 2), as h <= 0.1 eps^(4/(p+2)).
pub fn trusted_step(eps: f64, order: usize) -> f64 {
    0.1 * eps.powf(4.0 / (order as f64 + 2.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic through unevenly spaced samples is reproduced exactly, derivatives included.
    #[test]
    fn cubic_extrapolation_is_exact_for_cubics() {
        let y = |t: f64| 0.5 - 2.0 * t + 3.0 * t * t + 0.7 * t * t * t;
        let mut s = Samples::default();
        for t in [0.0, 0.1, 0.25, 0.3] {
            s.record(t, y(t));
        }
        let t0 = 0.3f64;
        let want = [y(t0), -2.0 + 6.0 * t0 + 2.1 * t0 * t0, 6.0 + 4.2 * t0, 4.2];
        let got = s.extrapolation(3);
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "{got:?} vs {want:?}");
        }
    }

    #[test]
    fn lower_orders_and_startup() {
        let mut s = Samples::default();
        assert_eq!(s.extrapolation(3), [0.0; 4]);
        s.record(0.0, 1.0);
        assert_eq!(s.extrapolation(3), [1.0, 0.0, 0.0, 0.0], "one sample: hold");
        s.record(0.5, 2.0);
        assert_eq!(s.extrapolation(0), [2.0, 0.0, 0.0, 0.0]);
        assert_eq!(
            s.extrapolation(3),
            [2.0, 2.0, 0.0, 0.0],
            "two samples: a line"
        );
        s.record(0.5, 3.0);
        assert_eq!(
            s.extrapolation(1),
            [3.0, 4.0, 0.0, 0.0],
            "same time replaces"
        );
    }
}
