//! The paper's equations of the single-link flexible-joint manipulator, shared by the plant
//! (with its true parameters) and the controller (with its nominal ones).

use nalgebra::Vector4;

/// The physical parameters of the manipulator (the symbols of Table 1 of the paper).
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters {
    /// Link mass M (kg).
    pub M: f64,
    /// Distance of the link's mass from the joint L (m).
    pub L: f64,
    /// Gravitational acceleration g (m/s2).
    pub g: f64,
    /// Spring stiffness K (N.m/rad).
    pub K: f64,
    /// Link inertia I (kg.m2).
    pub I: f64,
    /// Motor inertia J (kg.m2).
    pub J: f64,
}

/// The [`Parameters`] held by the fields `M`, `L`, `g`, `K`, `I`, `J` of a value, e.g. a model's
/// generated `Variables` (the plant's true model and the controller's nominal one are read alike).
macro_rules! parameters_of {
    ($variables:expr) => {{
        let v = $variables;
        $crate::models::dynamics::Parameters {
            M: v.M,
            L: v.L,
            g: v.g,
            K: v.K,
            I: v.I,
            J: v.J,
        }
    }};
}
pub(crate) use parameters_of;

impl Parameters {
    /// Table 1 of the paper (also the start values of both model descriptions).
    pub const TABLE1: Parameters = Parameters {
        M: 1.0,
        L: 1.0,
        g: 9.8,
        K: 0.3,
        I: 0.5,
        J: 0.008,
    };

    /// M g L / I.
    pub fn gravity(&self) -> f64 {
        self.M * self.g * self.L / self.I
    }

    /// b = K / (I J), the input gain of the normal form (eq 19).
    pub fn b(&self) -> f64 {
        self.K / (self.I * self.J)
    }

    /// Eqs 3-6: z = (theta1, omega1, theta2, omega2), `torque` = tau + d at the motor shaft.
    pub fn rhs(&self, z: &Vector4<f64>, torque: f64) -> Vector4<f64> {
        let spring = z[0] - z[2];
        Vector4::new(
            z[1],
            -self.gravity() * z[0].sin() - self.K / self.I * spring,
            z[3],
            self.motor_acceleration(z, torque),
        )
    }

    /// Eq 6: omega2' = (K / J)(theta1 - theta2) + torque / J.
    pub fn motor_acceleration(&self, z: &Vector4<f64>, torque: f64) -> f64 {
        self.K / self.J * (z[0] - z[2]) + torque / self.J
    }

    /// Eqs 12-15: the normal-form state xi = T(z): link angle, rate, acceleration, jerk.
    pub fn normal_form(&self, z: &Vector4<f64>) -> Vector4<f64> {
        let a = self.gravity();
        Vector4::new(
            z[0],
            z[1],
            -a * z[0].sin() - self.K / self.I * (z[0] - z[2]),
            -a * z[0].cos() * z[1] - self.K / self.I * (z[1] - z[3]),
        )
    }

    /// Eq 21: F(xi), so that xi4' = F(xi) + b (tau + d).
    pub fn f(&self, xi: &Vector4<f64>) -> f64 {
        let a = self.gravity();
        let (k_i, k_j) = (self.K / self.I, self.K / self.J);
        -a * xi[0].sin() * (k_j - xi[1] * xi[1]) - (k_i + k_j + a * xi[0].cos()) * xi[2]
    }

    /// dF/dt along the normal form (xi1' = xi2, xi2' = xi3, xi3' = xi4).
    pub fn f_rate(&self, xi: &Vector4<f64>) -> f64 {
        let a = self.gravity();
        let (k_i, k_j) = (self.K / self.I, self.K / self.J);
        let (s, c) = xi[0].sin_cos();
        -a * c * xi[1] * (k_j - xi[1] * xi[1]) + 3.0 * a * s * xi[1] * xi[2]
            - (k_i + k_j + a * c) * xi[3]
    }

    /// Total mechanical energy of the unforced system (a conserved quantity for tau = d = 0).
    pub fn energy(&self, z: &Vector4<f64>) -> f64 {
        0.5 * self.I * z[1] * z[1]
            + 0.5 * self.J * z[3] * z[3]
            + 0.5 * self.K * (z[0] - z[2]).powi(2)
            + self.M * self.g * self.L * (1.0 - z[0].cos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix4;

    /// Both model descriptions start from Table 1, and both models read their parameters alike.
    #[test]
    fn both_models_start_from_table1() {
        use crate::fmi::model::Model;
        use crate::models::{controller, plant};
        let plant = plant::FlexibleJointPlant::new(plant::Variables::default());
        let controller = controller::SmcHgoController::new(controller::Variables::default());
        assert_eq!(plant.parameters(), Parameters::TABLE1);
        assert_eq!(controller.parameters(), Parameters::TABLE1);
    }

    /// Linearized about the origin, I th1'' = -(MgL + K) th1 + K th2 and J th2'' = K (th1 - th2):
    /// omega^2 = (a +- sqrt(a^2 - 4 c)) / 2, a = (MgL + K)/I + K/J, c = MgL K / (I J).
    #[test]
    fn linearized_natural_frequencies_match_the_closed_form() {
        let p = Parameters::TABLE1;
        let delta = 1e-6;
        let mut jac = Matrix4::zeros();
        for col in 0..4 {
            let mut e = Vector4::zeros();
            e[col] = delta;
            jac.set_column(col, &((p.rhs(&e, 0.0) - p.rhs(&-e, 0.0)) / (2.0 * delta)));
        }
        let mut omegas: Vec<f64> = jac
            .complex_eigenvalues()
            .iter()
            .map(|l| l.im.abs())
            .collect();
        omegas.sort_by(f64::total_cmp);
        let mgl = p.M * p.g * p.L;
        let a = (mgl + p.K) / p.I + p.K / p.J;
        let c = mgl * p.K / (p.I * p.J);
        let disc = (a * a - 4.0 * c).sqrt();
        let expected = [((a - disc) / 2.0).sqrt(), ((a + disc) / 2.0).sqrt()];
        for (i, w) in omegas.iter().enumerate() {
            let want = expected[i / 2];
            assert!((w - want).abs() < 1e-6 * want, "omega {w} vs {want}");
        }
        for l in jac.complex_eigenvalues().iter() {
            assert!(l.re.abs() < 1e-8, "undamped: {l}");
        }
    }

    /// The normal form is the chain of time derivatives of theta1 (eqs 16-19).
    #[test]
    fn normal_form_is_the_chain_of_derivatives() {
        let p = Parameters::TABLE1;
        let z = Vector4::new(0.3, -0.7, 0.1, 1.3);
        let torque = 0.4;
        let xi = p.normal_form(&z);
        let zdot = p.rhs(&z, torque);
        let jac_t = |v: &Vector4<f64>| {
            let delta = 1e-6;
            let mut d = Vector4::zeros();
            for i in 0..4 {
                let mut e = Vector4::zeros();
                e[i] = delta;
                d += (p.normal_form(&(z + e)) - p.normal_form(&(z - e))) / (2.0 * delta) * v[i];
            }
            d
        };
        let xidot = jac_t(&zdot);
        assert!((xidot[0] - xi[1]).abs() < 1e-8);
        assert!((xidot[1] - xi[2]).abs() < 1e-8);
        assert!((xidot[2] - xi[3]).abs() < 1e-8);
        assert!((xidot[3] - (p.f(&xi) + p.b() * torque)).abs() < 1e-6);
    }

    #[test]
    fn f_rate_is_the_time_derivative_of_f() {
        let p = Parameters::TABLE1;
        let xi = Vector4::new(0.4, -0.2, 0.9, -1.1);
        let xidot = Vector4::new(xi[1], xi[2], xi[3], 2.5);
        let delta = 1e-6;
        let numeric = (p.f(&(xi + xidot * delta)) - p.f(&(xi - xidot * delta))) / (2.0 * delta);
        assert!(
            (numeric - p.f_rate(&xi)).abs() < 1e-7,
            "{numeric} vs {}",
            p.f_rate(&xi)
        );
    }
}
