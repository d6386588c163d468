//! Interleaved timing of the three drivers of one benchmark case: each run times one batch of
//! each side back to back (rotating which goes first), so that the machine's load, shared with
//! other processes, weighs on all three alike, and each side's figure is the median over runs.

use std::time::{Duration, Instant};

/// A side of a comparison: runs its operation `n` times.
pub type Side<'a> = &'a mut dyn FnMut(u64);

/// Medians in ns per call of each side, and the batch size used.
pub struct Timing {
    pub ns: Vec<f64>,
    pub batch: u64,
    pub runs: usize,
}

fn time(side: &mut dyn FnMut(u64), n: u64) -> Duration {
    let start = Instant::now();
    side(n);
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

/// Calibrates a batch on the first side to last about `target`, runs every side the same
/// number of times (so that all follow the same trajectory), then `runs` timed rounds.
pub fn compare(sides: &mut [Side], runs: usize, target: Duration) -> Timing {
    let mut n = 1u64;
    let batch = loop {
        let t0 = time(sides[0], n);
        for side in sides.iter_mut().skip(1) {
            side(n);
        }
        if t0 >= target / 8 || n >= 1 << 30 {
            let per_call = t0.as_secs_f64() / n as f64;
            break ((target.as_secs_f64() / per_call.max(1e-12)) as u64).max(1);
        }
        n *= 2;
    };
    for side in sides.iter_mut() {
        side(batch);
    }
    let k = sides.len();
    let mut samples = vec![Vec::with_capacity(runs); k];
    for r in 0..runs {
        for j in 0..k {
            let i = (r + j) % k;
            let d = time(sides[i], batch);
            samples[i].push(d.as_secs_f64() * 1e9 / batch as f64);
        }
    }
    Timing {
        ns: samples.into_iter().map(median).collect(),
        batch,
        runs,
    }
}
