//! The libm functions the models call, over many arguments, for tests/c_master/test_win64.py: built with
//! rustc for the host and for x86_64-pc-windows-gnu (run under Wine), so that it links the same
//! math code as the FMU libraries of each platform. Prints one line per call,
//! `NAME ARG_BITS RESULT_BITS` (hex); the test compares the two platforms' lines in ulps.
//!
//!     libm_probe N
//!
//! Arguments: N per function from a fixed linear congruential sequence (the same on every
//! platform), in the ranges the models use: sin and cos of the link and motor angles (the link
//! swings to about 6 rad in the paper's output feedback), exp of the observer's scaled step,
//! powf of eps in the controller's trusted step.

use std::io::{BufWriter, Write};

struct Lcg(u64);

impl Lcg {
    /// Uniform in [lo, hi).
    fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("usage: libm_probe N");
    let mut out = BufWriter::new(std::io::stdout().lock());
    let mut rng = Lcg(12345);
    let mut line = |name: &str, x: f64, y: f64| {
        writeln!(out, "{name} {:016x} {:016x}", x.to_bits(), y.to_bits()).unwrap();
    };
    for _ in 0..n {
        let x = rng.next(-8.0, 8.0);
        line("sin", x, std::hint::black_box(x).sin());
        line("cos", x, std::hint::black_box(x).cos());
        let (s, c) = std::hint::black_box(x).sin_cos();
        line("sin_cos.sin", x, s);
        line("sin_cos.cos", x, c);
        let e = rng.next(-60.0, 0.0);
        line("exp", e, std::hint::black_box(e).exp());
        let eps = rng.next(1e-4, 1.0);
        line("powf", eps, std::hint::black_box(eps).powf(0.8));
    }
}
