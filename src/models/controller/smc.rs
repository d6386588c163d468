//! The sliding-mode control law (eqs 25, 28, 29) with the boundary layer and the clamp.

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

/// What the control law gives for one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Sliding variable s (eq 25).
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
    /// s = c1 xi1 + c2 xi2 + c3 xi3 + xi4 (eq 25).
    pub fn sliding_variable(&self, xi: &Vector4<f64>) -> f64 {
        self.c[0] * xi[0] + self.c[1] * xi[1] + self.c[2] * xi[2] + xi[3]
    }

    /// u = (-c1 xi2 - c2 xi3 - c3 xi4 - F(xi) - beta sw(s)) / b (eq 28), then the clamp,
    /// with F and b from the nominal parameters `p`.
    pub fn command(&self, p: &Parameters, xi: &Vector4<f64>) -> Command {
        self.command_with_f(p, xi, p.f(xi))
    }

    /// [`command`](Self::command) with F(xi) already computed (`f` = `p.f(xi)`).
    pub fn command_with_f(&self, p: &Parameters, xi: &Vector4<f64>, f: f64) -> Command {
        let s = self.sliding_variable(xi);
        let [c1, c2, c3] = self.c;
        let u_smc = (-c1 * xi[1]
            - c2 * xi[2]
            - c3 * xi[3]
            - f
            - self.beta * switching(s, self.boundary_layer))
            / p.b();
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
