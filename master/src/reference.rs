//! The rest-to-rest reference of the Python package (`sfjrm_cosim.trajectory.RestToRest`), computed
//! with the same operations in the same order, so that r..r'''' agree bit for bit:
//!
//! r(t) = r0 + (r1 - r0) p(tau), tau = (t - start) / duration,
//! p(tau) = 126 tau^5 - 420 tau^6 + 540 tau^7 - 315 tau^8 + 70 tau^9.

/// p's coefficients, lowest power first.
const SMOOTHSTEP9: [f64; 10] = [0.0, 0.0, 0.0, 0.0, 0.0, 126.0, -420.0, 540.0, -315.0, 70.0];

#[derive(Clone, Debug, PartialEq)]
pub struct RestToRest {
    pub r0: f64,
    pub r1: f64,
    pub start: f64,
    pub duration: f64,
    /// p^(k) / duration^k for k = 0..4 (numpy's polyder, then the coefficients divided).
    derivatives: [Vec<f64>; 5],
}

impl RestToRest {
    pub fn new(r0: f64, r1: f64, start: f64, duration: f64) -> Result<Self, String> {
        if duration.is_nan() || duration <= 0.0 {
            return Err(format!("duration must be > 0 (got {duration})"));
        }
        let mut poly = SMOOTHSTEP9.to_vec();
        let derivatives = std::array::from_fn(|k| {
            // duration**k is Python's float power, the C library's pow.
            let scale = duration.powf(k as f64);
            let divided = poly.iter().map(|c| c / scale).collect();
            poly = (1..poly.len()).map(|j| j as f64 * poly[j]).collect();
            divided
        });
        Ok(RestToRest {
            r0,
            r1,
            start,
            duration,
            derivatives,
        })
    }

    /// [r, r', r'', r''', r''''] at time t.
    pub fn at(&self, t: f64) -> [f64; 5] {
        let tau = (t - self.start) / self.duration;
        if tau <= 0.0 {
            return [self.r0, 0.0, 0.0, 0.0, 0.0];
        }
        if tau >= 1.0 {
            return [self.r1, 0.0, 0.0, 0.0, 0.0];
        }
        let span = self.r1 - self.r0;
        let mut values = self.derivatives.each_ref().map(|c| span * horner(c, tau));
        values[0] += self.r0;
        values
    }
}

/// numpy's polyval: c0 = c[-1] + x * 0, then c0 = c[-i] + c0 * x (no fused multiply-add).
fn horner(c: &[f64], x: f64) -> f64 {
    let mut c0 = c[c.len() - 1] + x * 0.0;
    for i in (0..c.len() - 1).rev() {
        c0 = c[i] + c0 * x;
    }
    c0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rests_at_both_ends_and_moves_between() {
        let r = RestToRest::new(0.0, 1.0, 0.5, 2.0).unwrap();
        assert_eq!(r.at(0.0), [0.0; 5]);
        assert_eq!(r.at(3.0), [1.0, 0.0, 0.0, 0.0, 0.0]);
        // The middle: p(1/2) = 1/2 by symmetry, p'(1/2) = 315/128, over a duration of 2 s.
        let mid = r.at(1.5);
        assert!((mid[0] - 0.5).abs() < 1e-15 && (mid[1] - 315.0 / 256.0).abs() < 1e-14);
        assert!(RestToRest::new(0.0, 1.0, 0.0, 0.0).is_err());
    }
}
