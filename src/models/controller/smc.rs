//! The sliding-mode control law (eqs 25, 28, 29) with the boundary layer and the clamp, and its
//! tracking form: the same law on the error e = xi - (r, r', r'', r''') with r'''' fed forward.

use nalgebra::Vector4;

use crate::models::dynamics::Parameters;

/// The SMC design of Table 2 and the spec.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Design {
    /// Sliding-surface coefficients c1, c2, c3 (eq 25).
    pub c: [f64; 3],
    /// beta = disturbance_bound + reaching_gain (eq 34).
    pub beta: f64,
    /// Boundary-layer width phi; 0 selects sgn(s).
    pub boundary_layer: f64,
    /// Clamp u to +-u_max when set.
    pub u_max: Option<f64>,
}

/// The reference to track and its derivatives, `[r, r', r'', r''', r'''']`; all 0 is the
/// paper's regulation to the origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reference(pub [f64; 5]);

impl Reference {
    /// Regulation to theta1 = 0, as in the paper.
    pub const ZERO: Reference = Reference([0.0; 5]);

    /// The tracking error e = xi - (r, r', r'', r''').
    pub fn error(&self, xi: &Vector4<f64>) -> Vector4<f64> {
        let r = &self.0;
        Vector4::new(xi[0] - r[0], xi[1] - r[1], xi[2] - r[2], xi[3] - r[3])
    }
}

/// What the control law gives for one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Sliding variable s (eq 25, on the tracking error).
    pub s: f64,
    /// Eq 28 before the clamp.
    pub u_smc: f64,
    /// The applied command.
    pub u: f64,
}

/// sgn(s) of eq 29 for phi = 0, else sat(s / phi).
pub fn switching(s: f64, boundary_layer: f64) -> f64 {
    if boundary_layer > 0.0 {
        (s / boundary_layer).clamp(-1.0, 1.0)
    } else if s > 0.0 {
        1.0
    } else if s < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Design {
    /// s = c1 e1 + c2 e2 + c3 e3 + e4 (eq 25; e = xi when regulating).
    pub fn sliding_variable(&self, e: &Vector4<f64>) -> f64 {
        self.c[0] * e[0] + self.c[1] * e[1] + self.c[2] * e[2] + e[3]
    }

    /// u = (-c1 xi2 - c2 xi3 - c3 xi4 - F(xi) - beta sw(s)) / b (eq 28), then the clamp,
    /// with F and b from the nominal parameters `p`.
    pub fn command(&self, p: &Parameters, xi: &Vector4<f64>) -> Command {
        self.command_with_f(p, xi, p.f(xi), &Reference::ZERO)
    }

    /// The tracking law on e = xi - (r, r', r'', r'''):
    /// u = (r'''' - c1 e2 - c2 e3 - c3 e4 - F(xi) - beta sw(s)) / b, then the clamp, with F(xi)
    /// already computed (`f` = `p.f(xi)`). With the reference 0 it is eq 28 bit for bit: x - 0 = x
    /// for every x, and the feed-forward is added only when it is not 0 (adding +0 would turn a
    /// numerator of -0 into +0).
    pub fn command_with_f(
        &self,
        p: &Parameters,
        xi: &Vector4<f64>,
        f: f64,
        reference: &Reference,
    ) -> Command {
        let e = reference.error(xi);
        let s = self.sliding_variable(&e);
        let [c1, c2, c3] = self.c;
        let mut numerator =
            -c1 * e[1] - c2 * e[2] - c3 * e[3] - f - self.beta * switching(s, self.boundary_layer);
        let feed_forward = reference.0[4];
        if feed_forward != 0.0 {
            numerator += feed_forward;
        }
        let u_smc = numerator / p.b();
        let u = match self.u_max {
            Some(limit) => u_smc.clamp(-limit, limit),
            None => u_smc,
        };
        Command { s, u_smc, u }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: Parameters = Parameters::TABLE1;
    const DESIGN: Design = Design {
        c: [6.0, 11.0, 6.0],
        beta: 15.0,
        boundary_layer: 0.05,
        u_max: Some(10.0),
    };

    /// On the nominal model, eq 28 gives s' = -beta sw(s) (eq 30 with Y = 0).
    #[test]
    fn the_law_makes_s_decay_at_rate_beta() {
        let design = Design {
            u_max: None,
            ..DESIGN
        };
        let xi = Vector4::new(0.05, -0.1, 0.3, -0.2);
        let cmd = design.command(&P, &xi);
        let xi4_rate = P.f(&xi) + P.b() * cmd.u_smc;
        let s_rate = 6.0 * xi[1] + 11.0 * xi[2] + 6.0 * xi[3] + xi4_rate;
        let want = -15.0 * (cmd.s / 0.05).clamp(-1.0, 1.0);
        assert!((s_rate - want).abs() < 1e-10, "{s_rate} vs {want}");
    }

    /// On the nominal model the tracking law gives e4' = F + b u - r'''' and so
    /// s' = c1 e2 + c2 e3 + c3 e4 + e4' = -beta sw(s): the error obeys eq 30.
    #[test]
    fn the_tracking_law_makes_s_of_the_error_decay_at_rate_beta() {
        let design = Design {
            u_max: None,
            ..DESIGN
        };
        let xi = Vector4::new(0.4, 0.9, -1.5, 3.0);
        let reference = Reference([0.5, 0.7, -1.2, 2.5, -4.0]);
        let cmd = design.command_with_f(&P, &xi, P.f(&xi), &reference);
        let e = xi - Vector4::new(0.5, 0.7, -1.2, 2.5);
        let e4_rate = P.f(&xi) + P.b() * cmd.u_smc - (-4.0);
        let s_rate = 6.0 * e[1] + 11.0 * e[2] + 6.0 * e[3] + e4_rate;
        let want = -15.0 * (cmd.s / 0.05).clamp(-1.0, 1.0);
        assert!((s_rate - want).abs() < 1e-10, "{s_rate} vs {want}");
        assert_eq!(cmd.s, 6.0 * e[0] + 11.0 * e[1] + 6.0 * e[2] + e[3]);
    }

    /// Eq 28 as the paper writes it, term by term in its order.
    fn eq28(design: &Design, xi: &Vector4<f64>) -> (f64, f64) {
        let [c1, c2, c3] = design.c;
        let s = c1 * xi[0] + c2 * xi[1] + c3 * xi[2] + xi[3];
        let sw = switching(s, design.boundary_layer);
        let u = (-c1 * xi[1] - c2 * xi[2] - c3 * xi[3] - P.f(xi) - design.beta * sw) / P.b();
        (s, u)
    }

    /// With the reference 0 the tracking law is eq 28 bit for bit, signed zeros included.
    #[test]
    fn a_zero_reference_is_eq28_bit_for_bit() {
        let values = [0.0, -0.0, 1e-300, -2.5e-7, 0.1, -3.0, 1e3];
        for boundary_layer in [0.0, 0.05] {
            let design = Design {
                boundary_layer,
                u_max: None,
                ..DESIGN
            };
            for k in 0..values.len().pow(4) {
                let pick = |d: u32| values[k / values.len().pow(d) % values.len()];
                let xi = Vector4::new(pick(0), pick(1), pick(2), pick(3));
                let cmd = design.command(&P, &xi);
                let (s, u) = eq28(&design, &xi);
                assert_eq!(cmd.s.to_bits(), s.to_bits(), "s at {xi:?}");
                assert_eq!(cmd.u_smc.to_bits(), u.to_bits(), "u at {xi:?}");
            }
        }
    }

    #[test]
    fn sgn_sat_and_clamp() {
        assert_eq!(switching(0.01, 0.0), 1.0);
        assert_eq!(switching(-0.01, 0.0), -1.0);
        assert_eq!(switching(0.0, 0.0), 0.0);
        assert!((switching(0.01, 0.05) - 0.2).abs() < 1e-15);
        assert_eq!(switching(-1.0, 0.05), -1.0);
        let far = Vector4::new(0.0, 0.0, 0.0, 200.0);
        let cmd = DESIGN.command(&P, &far);
        assert!(cmd.u_smc.abs() > 10.0);
        assert_eq!(cmd.u, 10.0 * cmd.u_smc.signum());
    }
}
