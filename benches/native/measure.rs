//! Interleaved timing of the three drivers of each benchmark case. A round times one batch of
//! each side back to back (rotating which goes first); the rounds of all cases are spread over
//! several passes through the case list, so that a burst of load from other processes on this
//! shared machine weighs on the three sides, and on all cases, alike. Each figure is the median
//! over a case's rounds.

use std::time::{Duration, Instant};

/// A case whose sides can be run: `side` in 0..sides(), `n` calls.
pub trait Sides {
    fn sides(&self) -> usize;
    fn run(&mut self, side: usize, n: u64);
}

fn time(s: &mut dyn Sides, side: usize, n: u64) -> Duration {
    let start = Instant::now();
    s.run(side, n);
    start.elapsed()
}

pub fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

/// The median of the samples of a side the case has (`None` for one it has not: no samples).
pub fn median_of_some(xs: Vec<f64>) -> Option<f64> {
    (!xs.is_empty()).then(|| median(xs))
}

/// A batch size for which side 0 takes about `target`; every side runs the same calls (so that
/// all follow the same trajectory), then one batch each as a warm-up.
pub fn calibrate(s: &mut dyn Sides, target: Duration) -> u64 {
    let mut n = 1u64;
    let batch = loop {
        let t0 = time(s, 0, n);
        for side in 1..s.sides() {
            s.run(side, n);
        }
        if t0 >= target / 8 || n >= 1 << 30 {
            let per_call = t0.as_secs_f64() / n as f64;
            break ((target.as_secs_f64() / per_call.max(1e-12)) as u64).max(1);
        }
        n *= 2;
    };
    for side in 0..s.sides() {
        s.run(side, batch);
    }
    batch
}

/// `rounds` rounds of one batch per side, appending ns per call to `samples[side]`.
pub fn sample(s: &mut dyn Sides, batch: u64, rounds: usize, samples: &mut [Vec<f64>]) {
    let k = s.sides();
    let offset = samples[0].len();
    for r in 0..rounds {
        for j in 0..k {
            let side = (offset + r + j) % k;
            let d = time(s, side, batch);
            samples[side].push(d.as_secs_f64() * 1e9 / batch as f64);
        }
    }
}
