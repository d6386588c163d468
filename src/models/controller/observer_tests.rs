//! The observer alone (u = 0), as a user of the FMU runs it: y sampled at communication points,
//! reconstructed by the controller's own extrapolation or from exact derivatives.

use nalgebra::{Complex, Vector4};

use super::observer::{Gains, Observer};
use super::reconstruction::Samples;
use crate::models::dynamics::Parameters;

const ALPHA: [f64; 4] = [4.0, 6.0, 4.0, 1.0];
const AMPLITUDE: f64 = 0.1;
const OMEGA: f64 = 2.0;
const PHASE: f64 = 0.3;

/// With g = 0 and K = 0 the nominal F vanishes: the observer is a pure linear differentiator.
const NO_F: Parameters = Parameters {
    g: 0.0,
    K: 0.0,
    ..Parameters::TABLE1
};

/// The k-th derivative of y = A sin(w t + phase).
fn y(t: f64, k: i32) -> f64 {
    AMPLITUDE
        * OMEGA.powi(k)
        * (OMEGA * t + PHASE + f64::from(k) * std::f64::consts::FRAC_PI_2).sin()
}

/// The continuous observer's lag behind the derivatives of y, E_i = (jw)^i - G_i(jw), from the
/// closed form with sigma = eps s and p(sigma) = sigma^4 + a1 sigma^3 + a2 sigma^2 + a3 sigma + a4:
/// E_1 = sigma^4 / p, E_(i+1) = s E_i + (a_i / eps^i) E_1 (from xi_hat_(i+1) = xi_hat_i' - h_i e_1).
fn lag(eps: f64) -> [Complex<f64>; 4] {
    let s = Complex::new(0.0, OMEGA);
    let sigma = s * eps;
    let p = (((sigma + ALPHA[0]) * sigma + ALPHA[1]) * sigma + ALPHA[2]) * sigma + ALPHA[3];
    let e1 = sigma.powi(4) / p;
    let mut lag = [e1; 4];
    for i in 1..4 {
        lag[i] = s * lag[i - 1] + e1 * (ALPHA[i - 1] / eps.powi(i as i32));
    }
    lag
}

/// Steady-state response of the linear observer to y: Im[G(jw) A e^(j(wt + phase))].
fn steady_state(eps: f64, t: f64) -> Vector4<f64> {
    let s = Complex::new(0.0, OMEGA);
    let lag = lag(eps);
    let phasor = Complex::from_polar(AMPLITUDE, OMEGA * t + PHASE);
    Vector4::from_fn(|i, _| ((s.powi(i as i32) - lag[i]) * phasor).im)
}

struct Run {
    /// Max |xi_hat_i - steady state_i| after the transient, per component.
    from_filter: Vector4<f64>,
    /// Max |xi_hat_i - y^(i-1)| after the transient, per component.
    from_truth: Vector4<f64>,
}

/// Observe y over [0, t_end] at communication step h, with order-3 extrapolation or with the
/// exact Taylor chain; errors are measured at the communication points in [settle, t_end].
fn observe(eps: f64, h: f64, exact_chain: bool, settle: f64, t_end: f64) -> Run {
    let mut obs = Observer::new(Gains { eps, alpha: ALPHA }, NO_F, Vector4::zeros());
    let mut samples = Samples::default();
    let n = (t_end / h).ceil() as usize;
    let mut run = Run {
        from_filter: Vector4::zeros(),
        from_truth: Vector4::zeros(),
    };
    for k in 0..n {
        let t = k as f64 * h;
        samples.record(t, y(t, 0));
        let chain = if exact_chain {
            [y(t, 0), y(t, 1), y(t, 2), y(t, 3)]
        } else {
            samples.extrapolation(3)
        };
        obs.advance(0.0, chain, h);
        let t1 = (k + 1) as f64 * h;
        let xi_hat = obs.xi_hat();
        assert!(
            xi_hat.iter().all(|x| x.is_finite()),
            "eps {eps} h {h}: {xi_hat:?}"
        );
        if t1 >= settle {
            let truth = Vector4::from_fn(|i, _| y(t1, i as i32));
            run.from_filter = run.from_filter.sup(&(xi_hat - steady_state(eps, t1)).abs());
            run.from_truth = run.from_truth.sup(&(xi_hat - truth).abs());
        }
    }
    run
}

/// The scale of the i-th derivative of y: A w^i.
fn scale(i: usize) -> f64 {
    AMPLITUDE * OMEGA.powi(i as i32)
}

/// Long enough for the peaking transient (~ e1(0) / eps^3 (t/eps)^3 e^(-t/eps)) to be gone, then at least
/// 0.2 s or 20 steps of measurement.
fn span(eps: f64, h: f64) -> (f64, f64) {
    let settle = 70.0 * eps + 4.0 * h;
    (settle, settle + (20.0 * h).max(0.2))
}

/// The error of a cubic over one step h, r = A w^4 h^4, seen in the i-th output: for h > eps the
/// observer follows the cubic within the step (error ~ r / h^i); for h < eps it averages the
/// remainder with gain ~ 1 / eps^i.
fn cubic_error(eps: f64, h: f64, i: usize) -> f64 {
    AMPLITUDE * OMEGA.powi(4) * h.powi(4) / eps.max(h).powi(i as i32)
}

/// Rounding of y (~1e-17) amplified by the gains alpha_i / eps^i.
fn rounding(eps: f64, i: usize) -> f64 {
    1e-15 / eps.powi(i as i32)
}

/// With the exact chain, the scheme reproduces the continuous observer's steady state for every
/// eps and step: the linear part is integrated exactly, whatever h / eps.
#[test]
fn exact_input_gives_the_continuous_observer_for_any_step() {
    for eps in [1e-4f64, 1e-3, 1e-2, 1e-1] {
        for h in [1e-5f64, 1e-4, 1e-3, 1e-2, 1e-1] {
            let (settle, end) = span(eps, h);
            let run = observe(eps, h, true, settle, end);
            for i in 0..4 {
                let tol = cubic_error(eps, h, i) + rounding(eps, i) + 1e-12 * scale(i);
                assert!(
                    run.from_filter[i] < tol,
                    "eps {eps} h {h} xi_hat{}: {:e} > {tol:e}",
                    i + 1,
                    run.from_filter[i]
                );
            }
        }
    }
}

/// Sampled y, cubic extrapolation: estimates stay bounded for every eps and step (1e-5..0.1 s),
/// and converge to the true derivatives as eps and h shrink.
#[test]
#[allow(clippy::needless_range_loop)] // i indexes the derivative order of several quantities
fn sampled_input_converges_to_the_derivatives_with_no_step_limit() {
    for eps in [1e-4f64, 1e-3, 1e-2, 1e-1] {
        for h in [1e-5f64, 1e-4, 1e-3, 1e-2, 1e-1] {
            let (settle, end) = span(eps, h);
            let run = observe(eps, h, false, settle, end);
            let lag = lag(eps);
            for i in 0..4 {
                // The continuous observer's own lag behind the i-th derivative (its amplitude,
                // exact: |E_i(jw)| A), plus the extrapolation's error.
                let tol = 1.01 * lag[i].norm() * AMPLITUDE
                    + 30.0 * cubic_error(eps, h, i)
                    + rounding(eps, i)
                    + 1e-12 * scale(i);
                assert!(
                    run.from_truth[i] < tol,
                    "eps {eps} h {h} xi_hat{}: {:e} > {tol:e}",
                    i + 1,
                    run.from_truth[i]
                );
            }
        }
    }
    // Convergence: at eps = 1e-3, h = 1e-4 the estimates are within 1 % of each derivative's scale.
    let (settle, end) = span(1e-3, 1e-4);
    let run = observe(1e-3, 1e-4, false, settle, end);
    for i in 0..4 {
        assert!(
            run.from_truth[i] < 0.01 * scale(i),
            "xi_hat{}: {:e}",
            i + 1,
            run.from_truth[i]
        );
    }
}
