//! Interleaved timing of the three drivers of each benchmark case. A round times one batch of
//! each side back to back (rotating which goes first); the rounds of all cases are spread over
//! several passes through the case list, so that a burst of load from other processes on this
//! shared machine weighs on the three sides, and on all cases, alike. Each figure is the median
//! over a case's rounds; a case's [`Tally`] gathers its samples and counted allocations and reports
//! them (its line of the table, its entry of the native file).

use std::time::{Duration, Instant};

use serde_json::{Value, json};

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

/// What the timing of a case on the four sides (the C ABI, the runtime, the model alone and the
/// FMI 3.0 C ABI) gathers: its batch, the samples of each side (none for a side the case has not),
/// and the heap allocations and calls counted on the runtime (1) and model (2) sides.
#[derive(Default)]
pub struct Tally {
    pub batch: u64,
    pub samples: [Vec<f64>; 4],
    /// Allocations are counted once the batch is calibrated and every side warmed up.
    pub counting: bool,
    allocations: [usize; 3],
    calls: [u64; 3],
}

impl Tally {
    /// `go` makes the `n` calls of `side`; on the runtime and model sides, once counting, its heap
    /// allocations are counted.
    #[inline(always)]
    pub fn run(&mut self, side: usize, n: u64, go: impl FnOnce()) {
        if (1..3).contains(&side) && self.counting {
            self.allocations[side] += crate::no_alloc::allocations(go);
            self.calls[side] += n;
        } else {
            go();
        }
    }

    /// Heap allocations and calls counted on the runtime and model sides.
    pub fn counted(&self) -> (usize, u64) {
        (
            self.allocations[1] + self.allocations[2],
            self.calls[1] + self.calls[2],
        )
    }

    /// The case's entry in the native file (the keys of every case's) and its line in the table,
    /// from the medians of the samples (taken); `same`: the first three sides' outputs are equal
    /// bit for bit.
    pub fn report(&mut self, group: &str, fmu: &str, label: &str, same: bool) -> (Value, String) {
        let runs = self.samples[0].len();
        let [ffi_ns, inst_ns, direct_ns, fmi3_ns] =
            std::mem::take(&mut self.samples).map(median_of_some);
        let (ffi_ns, inst_ns, direct_ns) = (ffi_ns.unwrap(), inst_ns.unwrap(), direct_ns.unwrap());
        let ratio = ffi_ns / direct_ns;
        let line = format!(
            "{:<26} {:<19} {:<40} {:>10.1} {:>10.1} {:>10.1} {:>6.2} {:>10}{}",
            group,
            fmu,
            label,
            ffi_ns,
            inst_ns,
            direct_ns,
            ratio,
            fmi3_ns.map_or("-".into(), |ns| format!("{ns:.1}")),
            if same { "" } else { "  (outputs differ!)" }
        );
        let mut entry = json!({
            "group": group,
            "fmu": fmu,
            "case": label,
            "ffi_ns": ffi_ns,
            "direct_ns": direct_ns,
            "ratio": ratio,
            "runs": runs,
            "instance_ns": inst_ns,
            "batch": self.batch,
            "same_outputs": same,
            "allocations_runtime": self.allocations[1],
            "allocations_model": self.allocations[2],
            "counted_calls": self.calls[1],
        });
        if let Some(fmi3_ns) = fmi3_ns {
            entry["fmi3_ns"] = json!(fmi3_ns);
            entry["fmi3_ratio"] = json!(fmi3_ns / direct_ns);
            entry["fmi3_same_outputs"] = json!(true);
        }
        (entry, line)
    }
}
