//! The high-gain observer (eqs 35-39) and its integration over a communication step.
//!
//! xi_hat' = (A - H C) xi_hat + H y(t) + B (F(xi_hat) + b u),  H_i = alpha_i / eps^i.
//!
//! Scheme. Over a step, y(t + s) is a cubic with Taylor chain Y(s) = (y, y', y'', y''')(s). The
//! observer keeps its state as the deviation d = xi_hat - Y from that chain, which obeys
//!
//!   d' = (A - HC) d + B (F(Y + d) + b u)        (y itself drops out: Y' = A Y for a cubic)
//!
//! so the huge gains H ~ 1/eps^4 only ever multiply the small d, never y (no cancellation of
//! y against xi_hat1 in floating point). F is split into its linearization at the origin, L xi,
//! and the remainder R = F - L xi. The linear part, with the cubic forcing L Y(s), is integrated
//! exactly: the state is augmented with the chain Y and with the forcing R + b u as a line
//! w0 + w1 s, and the 10x10 augmented matrix is exponentiated (nalgebra's Pade exponential, in
//! the scaled coordinates eps^(i-1) d_i and time s/eps where the entries are O(1); cached per
//! substep length). R + b u enters by the exponential time differencing scheme ETD2RK (Cox and
//! Matthews 2002): a predictor with w = G(x_n), a corrector with the slope
//! (G(x_pred) - G(x_n)) / dt. The scheme is stable for any step (the stiff part is exact); its
//! error is that of ETD2RK in the remainder R, O(dt^3) per substep (R vanishes to second order
//! at the origin), with substeps dt <= min(eps, 1 ms). At a communication point the chain is
//! replaced by the next step's and d re-based, so xi_hat is continuous.

use nalgebra::{SMatrix, Vector4};

use crate::models::dynamics::Parameters;

const N: usize = 10;
/// Positions in the augmented state [d (4), Y (4), w0, w1].
const Y0: usize = 4;
const W0: usize = 8;
const W1: usize = 9;

/// The observer's design: eps and the polynomial alpha (Table 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    pub eps: f64,
    pub alpha: [f64; 4],
}

/// The observer's vector field (eqs 35-38), for model exchange:
/// xi_hat' = A xi_hat + B (F(xi_hat) + b u) + H (y - xi_hat1),  H_i = alpha_i / eps^i.
/// `f` is F(xi_hat) with the nominal parameters `p`.
pub fn rate(
    gains: &Gains,
    p: &Parameters,
    xi_hat: &Vector4<f64>,
    f: f64,
    y: f64,
    u: f64,
) -> Vector4<f64> {
    let innovation = y - xi_hat[0];
    let [a1, a2, a3, a4] = gains.alpha;
    let eps = gains.eps;
    let (e2, e3, e4) = (eps * eps, eps * eps * eps, eps * eps * eps * eps);
    Vector4::new(
        xi_hat[1] + a1 / eps * innovation,
        xi_hat[2] + a2 / e2 * innovation,
        xi_hat[3] + a3 / e3 * innovation,
        f + p.b() * u + a4 / e4 * innovation,
    )
}

/// Longest substep: the observer's time constant eps, and at most 1 ms for the remainder R.
pub fn max_substep(eps: f64) -> f64 {
    eps.min(1e-3)
}

/// The linearization of F (eq 21) at xi = 0: F ~ l1 xi1 + l3 xi3.
fn linear_f(p: &Parameters) -> [f64; 4] {
    let a = p.gravity();
    let (k_i, k_j) = (p.K / p.I, p.K / p.J);
    [-a * k_j, 0.0, -(k_i + k_j + a), 0.0]
}

/// exp(M dt) restricted to the xi_hat rows, for one substep length.
#[derive(Clone, Debug)]
struct Propagator {
    dt: f64,
    rows: SMatrix<f64, 4, N>,
}

impl Propagator {
    fn new(gains: &Gains, p: &Parameters, dt: f64) -> Self {
        let eps = gains.eps;
        let mut m = SMatrix::<f64, N, N>::zeros();
        // d~4 and the chain feed dd~4/dtau by eps^4 l_j x_j = eps^(4 - j) l_j x~_j (0-based j).
        for (j, l) in linear_f(p).iter().enumerate() {
            m[(3, j)] = eps.powi(4 - j as i32) * l;
            m[(3, Y0 + j)] = eps.powi(4 - j as i32) * l;
        }
        for i in 0..4 {
            m[(i, 0)] -= gains.alpha[i];
            if i < 3 {
                m[(i, i + 1)] = 1.0;
            }
        }
        m[(3, W0)] = 1.0;
        for k in Y0..Y0 + 3 {
            m[(k, k + 1)] = 1.0;
        }
        m[(W0, W1)] = 1.0;
        let m = m * (dt / eps);
        // The substeps make the entries of m dt / eps of order 1 for any physical parameters.
        // For parameters whose products overflow or nearly (a norm beyond MAX_NORM, where the
        // exponential overflows anyway), nalgebra's scaling and squaring does not end (found by
        // cargo fuzz): NaN rows instead, so that the step fails with a non-finite state.
        const MAX_NORM: f64 = 1e6;
        let norm = m.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max);
        let scaled = if norm <= MAX_NORM && m.iter().all(|x| x.is_finite()) {
            m.exp()
        } else {
            SMatrix::<f64, N, N>::from_element(f64::NAN)
        };
        // Scale of each augmented coordinate: eps^(i-1) for xi_hat_i, eps^k for y^(k), eps^4
        // and eps^5 for w0, w1. Unscaled entry (i, j) = scaled (i, j) * scale_j / scale_i.
        let powers = [0, 1, 2, 3, 0, 1, 2, 3, 4, 5];
        let scale: [f64; N] = std::array::from_fn(|j| eps.powi(powers[j]));
        let rows = SMatrix::<f64, 4, N>::from_fn(|i, j| scaled[(i, j)] * scale[j] / scale[i]);
        Propagator { dt, rows }
    }
}

#[derive(Clone, Debug)]
pub struct Observer {
    /// Deviation of the estimate from the chain: xi_hat = chain + d.
    d: Vector4<f64>,
    /// Taylor chain of y's polynomial at the current time.
    chain: Vector4<f64>,
    gains: Gains,
    /// The nominal model of F and b.
    p: Parameters,
    linear: [f64; 4],
    /// The propagators of the last substep lengths, most recent first. Two, because a master
    /// that counts time in integer nanoseconds (libcosim) gives steps t_(k+1) - t_k that
    /// alternate between neighbouring doubles: each gets its own exact propagator.
    propagators: [Option<Propagator>; 2],
}

/// Taylor shift: the chain (y, y', y'', y''') of a cubic, `dt` later.
fn shift(y: &Vector4<f64>, dt: f64) -> Vector4<f64> {
    Vector4::new(
        y[0] + dt * (y[1] + dt * (y[2] / 2.0 + dt * y[3] / 6.0)),
        y[1] + dt * (y[2] + dt * y[3] / 2.0),
        y[2] + dt * y[3],
        y[3],
    )
}

impl Observer {
    pub fn new(gains: Gains, p: Parameters, xi_hat: Vector4<f64>) -> Self {
        Observer {
            d: xi_hat,
            chain: Vector4::zeros(),
            gains,
            p,
            linear: linear_f(&p),
            propagators: [None, None],
        }
    }

    /// An observer with the deviation `d` from the Taylor chain `chain` (what `parts` gave).
    pub fn from_parts(gains: Gains, p: Parameters, d: Vector4<f64>, chain: Vector4<f64>) -> Self {
        let mut observer = Observer::new(gains, p, d);
        observer.chain = chain;
        observer
    }

    /// The state that depends on y and u, not on the gains: (d, chain). The rest of the observer
    /// is its design and a cache.
    pub fn parts(&self) -> (Vector4<f64>, Vector4<f64>) {
        (self.d, self.chain)
    }

    pub fn set_parts(&mut self, (d, chain): (Vector4<f64>, Vector4<f64>)) {
        self.d = d;
        self.chain = chain;
    }

    /// Continue from the estimate `xi_hat` (model exchange: no chain, the deviation is all).
    pub fn set_xi_hat(&mut self, xi_hat: Vector4<f64>) {
        self.d = xi_hat;
        self.chain = Vector4::zeros();
    }

    /// The estimate xi_hat now.
    pub fn xi_hat(&self) -> Vector4<f64> {
        self.chain + self.d
    }

    /// The remainder R(xi) = F(xi) - L xi, integrated explicitly.
    fn remainder(&self, xi: &Vector4<f64>) -> f64 {
        self.p.f(xi) - self.linear[0] * xi[0] - self.linear[2] * xi[2]
    }

    /// The rows of exp(M dt), from the cache or computed (and cached in place of the older one).
    fn propagator(&mut self, dt: f64) -> SMatrix<f64, 4, N> {
        let hit = |p: &Option<Propagator>| p.as_ref().is_some_and(|p| p.dt == dt);
        if !hit(&self.propagators[0]) {
            if !hit(&self.propagators[1]) {
                self.propagators[1] = Some(Propagator::new(&self.gains, &self.p, dt));
            }
            self.propagators.swap(0, 1);
        }
        self.propagators[0].as_ref().expect("set above").rows
    }

    /// Advance over `h` with y(t + s) the cubic of Taylor chain `y` and u held.
    pub fn advance(&mut self, u: f64, y: [f64; 4], h: f64) {
        let n = crate::numerics::rk4::substeps(h, max_substep(self.gains.eps)) as u64;
        let dt = h / n as f64;
        let rows = self.propagator(dt);
        let bu = self.p.b() * u;
        let mut chain = Vector4::from(y);
        self.d += self.chain - chain;
        let mut z = SMatrix::<f64, N, 1>::zeros();
        for _ in 0..n {
            let g0 = self.remainder(&(chain + self.d)) + bu;
            z.fixed_rows_mut::<4>(0).copy_from(&self.d);
            z.fixed_rows_mut::<4>(Y0).copy_from(&chain);
            z[W0] = g0;
            z[W1] = 0.0;
            let predicted: Vector4<f64> = rows * z;
            let next_chain = shift(&chain, dt);
            let slope = (self.remainder(&(next_chain + predicted)) + bu - g0) / dt;
            self.d = predicted + rows.column(W1) * slope;
            chain = next_chain;
        }
        self.chain = chain;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: Parameters = Parameters::TABLE1;
    const ALPHA: [f64; 4] = [4.0, 6.0, 4.0, 1.0];

    /// The observer's gains h_i = alpha_i / eps^i.
    fn gain_vector(eps: f64) -> Vector4<f64> {
        Vector4::from_fn(|i, _| ALPHA[i] / eps.powi(i as i32 + 1))
    }

    /// `obs`'s estimate agrees to `tol` (relative to 1 + |x|) with `n` RK4 steps of `rhs` from
    /// `x` at 0 over `t`.
    fn assert_matches_fine_rk4(
        obs: &Observer,
        rhs: impl Fn(f64, &Vector4<f64>) -> Vector4<f64>,
        mut x: Vector4<f64>,
        t: f64,
        n: u32,
        tol: f64,
    ) {
        for k in 0..n {
            x = crate::numerics::rk4::step(&rhs, k as f64 * t / n as f64, &x, t / n as f64);
        }
        let rel = (obs.xi_hat() - x)
            .abs()
            .component_div(&x.abs().add_scalar(1.0));
        assert!(rel.max() < tol, "{:?} vs {:?}", obs.xi_hat(), x);
    }

    /// With g = 0 and K -> 0, F vanishes and the observer is linear with a cubic input: the
    /// augmented exponential must agree with a fine RK4 of the same ODE to rounding.
    #[test]
    fn exact_linear_part_matches_a_fine_explicit_solution() {
        let p = Parameters {
            g: 0.0,
            K: 1e-12,
            ..P
        };
        let eps = 0.05;
        let gains = Gains { eps, alpha: ALPHA };
        let mut obs = Observer::new(gains, p, Vector4::new(0.0, 1.0, -2.0, 3.0));
        let y = [0.2, 0.5, -0.3, 0.1];
        obs.advance(0.0, y, 0.3);
        let h = gain_vector(eps);
        let rhs = |t: f64, x: &Vector4<f64>| {
            let yt = shift(&Vector4::from(y), t)[0];
            Vector4::new(x[1], x[2], x[3], p.f(x)) + h * (yt - x[0])
        };
        let start = Vector4::new(0.0, 1.0, -2.0, 3.0);
        assert_matches_fine_rk4(&obs, rhs, start, 0.3, 30_000, 1e-9);
    }

    /// Steps whose lengths alternate in their last bits (a master in integer nanoseconds) and
    /// now and then a longer one: the cached propagators give bit for bit what an observer
    /// computing its propagator afresh for every step gives.
    #[test]
    fn cached_propagators_change_nothing() {
        let gains = Gains {
            eps: 0.01,
            alpha: ALPHA,
        };
        let mut cached = Observer::new(gains, P, Vector4::new(0.1, 0.0, 0.0, 0.0));
        let mut t: f64 = 0.0;
        for k in 0..300u64 {
            let h = if k % 50 == 7 {
                2.5e-3
            } else {
                ((k + 1) * 100_000) as f64 * 1e-9 - (k * 100_000) as f64 * 1e-9
            };
            let y = [0.1 * t.cos(), -0.1 * t.sin(), -0.1 * t.cos(), 0.1 * t.sin()];
            let (d, chain) = cached.parts();
            let mut fresh = Observer::from_parts(gains, P, d, chain);
            cached.advance(0.3, y, h);
            fresh.advance(0.3, y, h);
            assert_eq!(cached.parts(), fresh.parts(), "step {k}");
            t += h;
        }
    }

    /// With the nonlinear F: ETD2RK against a fine RK4 of the full observer ODE.
    #[test]
    fn nonlinear_observer_matches_a_fine_explicit_solution() {
        let eps = 0.02;
        let gains = Gains { eps, alpha: ALPHA };
        let start = Vector4::new(0.0, 0.0, 0.0, 0.0);
        let y = [0.1, -0.2, 0.4, 0.3];
        let u = 0.5;
        let mut obs = Observer::new(gains, P, start);
        obs.advance(u, y, 0.2);
        let h = gain_vector(eps);
        let rhs = |t: f64, x: &Vector4<f64>| {
            Vector4::new(x[1], x[2], x[3], P.f(x) + P.b() * u)
                + h * (shift(&Vector4::from(y), t)[0] - x[0])
        };
        assert_matches_fine_rk4(&obs, rhs, start, 0.2, 20_000, 1e-4);
    }

    /// No step-size limit on stability: eps = 1e-4 and one step of 0.1 s stays bounded and lands
    /// on the derivatives of the cubic y less the high-gain observer's quasi-steady bias. With
    /// e = x - xi_hat, e' = M e + B D(t), M = A - HC, D = y'''' - F(xi_hat) = -F(xi_hat):
    /// e = -M^-1 B D - M^-2 B D' + O(eps^3 D'').
    #[test]
    fn stiff_observer_is_stable_for_long_steps() {
        let eps = 1e-4;
        let gains = Gains { eps, alpha: ALPHA };
        let mut obs = Observer::new(gains, P, Vector4::zeros());
        let y = [0.1, 0.2, -0.3, 0.4];
        obs.advance(0.0, y, 0.1);
        let truth = shift(&Vector4::from(y), 0.1);
        let xi_hat = obs.xi_hat();
        let h = gain_vector(eps);
        let m = nalgebra::Matrix4::from_fn(|i, j| {
            let feedback = if j == 0 { -h[i] } else { 0.0 };
            feedback + if j == i + 1 { 1.0 } else { 0.0 }
        });
        let m_inv = m.try_inverse().unwrap();
        let b = Vector4::new(0.0, 0.0, 0.0, 1.0);
        let d = -P.f(&xi_hat);
        let d_rate = -P.f_rate(&xi_hat);
        let e = -(m_inv * b) * d - (m_inv * m_inv * b) * d_rate;
        let want = truth - e;
        for i in 0..4 {
            assert!(
                (xi_hat[i] - want[i]).abs() < 1e-6 * (1.0 + want[i].abs()),
                "{i}: {xi_hat:?} vs {want:?}"
            );
        }
    }
}
