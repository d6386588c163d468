//! The classical 4th-order Runge-Kutta method.

use nalgebra::SVector;

/// One RK4 step of `y' = f(t, y)` from `(t, y)` over `h`. Local error O(h^5), global O(h^4).
pub fn step<const N: usize>(
    f: impl Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    y: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = f(t, y);
    let k2 = f(t + 0.5 * h, &(y + k1 * (0.5 * h)));
    let k3 = f(t + 0.5 * h, &(y + k2 * (0.5 * h)));
    let k4 = f(t + h, &(y + k3 * h));
    y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// The number of equal substeps no longer than `max_step` that cover `h` (at least 1). A ratio
/// within 1e-9 of an integer counts as that integer, so h = 10 max_step gives 10, not 11.
pub fn substeps(h: f64, max_step: f64) -> f64 {
    (h / max_step - 1e-9).ceil().max(1.0)
}

/// `substeps(h, max_step) > limit` for an integer `limit`, without the `ceil` (a library call on
/// baseline x86-64, which the checks before every step paid twice): ceil(x) > N <=> x > N.
pub fn too_many_substeps(h: f64, max_step: f64, limit: f64) -> bool {
    h / max_step - 1e-9 > limit
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// y'' = -y from (1, 0): exact solution (cos t, -sin t). Halving h must cut the error 16x.
    #[test]
    fn fourth_order_on_the_harmonic_oscillator() {
        let f = |_t: f64, y: &Vector2<f64>| Vector2::new(y[1], -y[0]);
        let error = |n: usize| {
            let h = 1.0 / n as f64;
            let mut y = Vector2::new(1.0, 0.0);
            for k in 0..n {
                y = step(f, k as f64 * h, &y, h);
            }
            (y - Vector2::new(1f64.cos(), -1f64.sin())).norm()
        };
        let ratio = error(20) / error(40);
        assert!((ratio - 16.0).abs() < 0.5, "ratio {ratio}");
    }

    #[test]
    fn the_substep_limit_agrees_with_the_count() {
        for (h, m) in [
            (1.0, 1e-7),
            (1.0 + 1e-9, 1e-7),
            (1.0000002, 1e-7),
            (0.5, 1e-7),
            (1e-3, 1e-3),
        ] {
            for limit in [1.0, 1e7, 1e7 - 1.0] {
                assert_eq!(
                    too_many_substeps(h, m, limit),
                    substeps(h, m) > limit,
                    "{h} {m} {limit}"
                );
            }
        }
    }

    #[test]
    fn substeps_cover_the_step() {
        assert_eq!(substeps(1e-2, 1e-3), 10.0);
        assert_eq!(substeps(1e-4, 1e-3), 1.0);
        assert_eq!(substeps(0.0105, 1e-3), 11.0);
        assert_eq!(substeps(0.1 * 3.0, 0.1), 3.0);
    }
}
