//! `cargo xtask fuzz [--seconds N | --runs N] [TARGET ...]`: coverage-guided fuzzing of the C API
//! with cargo fuzz (libFuzzer, nightly toolchain), each target for N seconds (default 25) or N
//! executions, from the committed seed corpus `fuzz/corpus/<target>/` (read only) into a work
//! corpus under `target/fuzz-corpus/<target>/`. Installs cargo-fuzz from crates.io when it is
//! missing. Fails when a target finds a crash (the input is left in `fuzz/artifacts/<target>/`).

use std::fs;
use std::process::{Command, Stdio};

use crate::{Result, root, run};

/// The targets, with the cargo fuzz and the libFuzzer flags each is run with. The call sequences
/// spend most of their time in the models' arithmetic, where comparison tracing costs much and
/// finds little, and their cost grows with the input: at most 64 bytes (about 20 calls).
type Target = (
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
);
const TARGETS: [Target; 2] = [
    ("deserialize_state", &[], &[]),
    ("call_sequence", &["--no-trace-compares"], &["-max_len=64"]),
];

/// `cargo +nightly ...` through rustup's proxy, without the variables of the stable cargo that
/// runs the xtask.
fn nightly_cargo() -> Command {
    let mut cmd = Command::new("cargo");
    cmd.arg("+nightly");
    for var in [
        "CARGO",
        "RUSTC",
        "RUSTDOC",
        "RUSTUP_TOOLCHAIN",
        "CARGO_MANIFEST_DIR",
    ] {
        cmd.env_remove(var);
    }
    cmd
}

fn cargo_fuzz_installed() -> bool {
    nightly_cargo()
        .args(["fuzz", "--version"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

pub fn fuzz(args: &[String]) -> Result {
    let usage = "usage: cargo xtask fuzz [--seconds N | --runs N] [TARGET ...]";
    let mut limit = ("-max_total_time", 25u64);
    let mut targets = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--seconds" | "--runs" => {
                let n = it
                    .next()
                    .and_then(|n| n.parse().ok())
                    .ok_or_else(|| usage.to_string())?;
                let flag = if a == "--seconds" {
                    "-max_total_time"
                } else {
                    "-runs"
                };
                limit = (flag, n);
            }
            name => match TARGETS.iter().find(|(t, _, _)| *t == name) {
                Some(t) => targets.push(*t),
                None => {
                    return Err(format!(
                        "{usage}; targets: deserialize_state, call_sequence"
                    ));
                }
            },
        }
    }
    if targets.is_empty() {
        targets = TARGETS.to_vec();
    }
    if !cargo_fuzz_installed() {
        run(nightly_cargo().args(["install", "cargo-fuzz", "--locked"]))?;
    }
    let root = root();
    for (target, flags, libfuzzer) in targets {
        let work = root.join("target/fuzz-corpus").join(target);
        fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
        let seeds = root.join("fuzz/corpus").join(target);
        run(nightly_cargo()
            .args(["fuzz", "run", "--sanitizer", "none", "--release"])
            .args(flags)
            .arg(target)
            .arg(&work)
            .arg(&seeds)
            .arg("--")
            .arg(format!("{}={}", limit.0, limit.1))
            .args(libfuzzer)
            .args(["-timeout=10", "-print_final_stats=1"]))?;
    }
    Ok(())
}
