//! Project tasks: `cargo xtask <command>`.
//!
//! - `dist [--out-dir DIR] [--platform linux64|win64|aarch64-linux|all]`: build the FMU libraries
//!   in release mode for each platform (default `all`: the host's, win64 and aarch64-linux, the
//!   last in the FMI 3.0 archives only) and pack `DIR/<Model>.fmu`
//!   (default `dist/`), and the SSPs `DIR/SfjrmClosedLoop.ssp` (plant and controller) and
//!   `DIR/SfjrmClosedLoopEncoder.ssp` (the same loop through the encoder).
//! - `run [ARGS]`: the main job: `dist` for the host's platform only (all the jobs need), the
//!   Python venv, then the co-simulation job (`python -m sfjrm_cosim ARGS`, default
//!   `closed-loop`), writing into `results/`. `paper`, `campaign`, `sensor`, `design` and `bench` also pack
//!   the host's platform only.
//! - `paper [ARGS]`: `dist`, the venv, then the reproduction of the paper's section 5
//!   (`python -m sfjrm_cosim paper ARGS`), writing `results/paper/`.
//! - `campaign [ARGS]`: `dist`, the venv, then the robustness campaign on Dask
//!   (`python -m sfjrm_cosim campaign ARGS`), writing into `results/campaign/` (with
//!   `--sweep disturbance_bound=V1,V2,...`: `results/campaign/sweep/`).
//! - `sensor [ARGS]`: `dist`, the venv, then the sensor study on Dask (`python -m sfjrm_cosim
//!   sensor ARGS`): every eps with every encoder, writing `results/sensor/`.
//! - `design [ARGS]`: `dist`, the venv, then the controller design on Dask (`python -m sfjrm_cosim
//!   design ARGS`, e.g. `--sensor enc12` or `--sensor all`): the settings that work with an encoder,
//!   sample rate and uncertainty, verified on fresh sets, writing `results/design/`.
//! - `test [PYTEST ARGS]`: everything CI checks: first installs what the tests need
//!   (`setup.rs`: the win64 and aarch64 rustup targets, and as root Debian's binutils, gcc,
//!   valgrind, mingw-w64, Wine, the aarch64 cross gcc and C library, and qemu-user), then fmt,
//!   clippy, cargo tests, `dist` (every platform), the native master's command, the venv, and
//!   pytest on every core (pytest-xdist).
//! - `bench [--native-only] [ARGS]`: `dist`, the native benchmark of both FMUs through their C ABI
//!   (`results/bench_native.json`), then the fmpy/PythonFMU part (`python -m sfjrm_cosim bench`) that
//!   writes `results/bench.md` and `results/bench.json`, with the native master's benchmark
//!   (`results/bench_master.json`). `bench --callgrind [--dist DIR]`:
//!   instructions per call of the key cases (`results/bench_callgrind.json`).
//! - `venv`: create or refresh `.venv` from `tests/requirements.txt` and install the package
//!   `python/` (`sfjrm_cosim`) in it, editable, and the native master's binding (`master/python`,
//!   `sfjrm_native`, built by maturin; again when a source of the master changes).
//! - `publish`: copy the results files the docs quote from `results/` into `docs/results/`.
//! - `fuzz [--seconds N | --runs N] [TARGET ...]`: coverage-guided fuzzing of the C API with
//!   cargo fuzz (nightly), every target of `fuzz/` for N seconds each (default 25), see `fuzz.rs`.
//! - `new-model NAME`: the scaffold of a model (description, documentation page, Rust model, FMU
//!   crate, its line in the models' list) that builds, packs and validates as it is, see
//!   `new_model.rs` and `docs/adding-a-model.md`.

mod bench;
mod dist;
mod doc;
mod fuzz;
mod new_model;
mod publish;
mod python;
mod setup;
mod ssp;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

pub type Result<T = ()> = std::result::Result<T, String>;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask sits in the workspace")
        .to_path_buf()
}

/// Run a command in the workspace root; fail with its name if it fails.
pub fn run(cmd: &mut Command) -> Result {
    cmd.current_dir(root());
    let shown = format!("{cmd:?}");
    eprintln!("xtask: {shown}");
    let status = cmd.status().map_err(|e| format!("{shown}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{shown} failed: {status}"))
    }
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn test(pytest_args: &[String]) -> Result {
    setup::ensure(setup::TEST_PROGRAMS, setup::TEST_TARGETS)?;
    run(cargo().args(["fmt", "--all", "--", "--check"]))?;
    // The venv (pip, mostly unpacking wheels) is made while cargo compiles.
    let venv = std::thread::spawn(python::venv);
    let checked = cargo_checks();
    let python = venv
        .join()
        .map_err(|_| "the venv thread panicked".to_string())?;
    checked?;
    pytest(python?, pytest_args)
}

/// clippy, the cargo tests, `dist` for every platform and the native master's command (which the
/// tests run).
fn cargo_checks() -> Result {
    run(cargo().args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ]))?;
    run(cargo().args(["test", "--workspace"]))?;
    dist::dist(&root().join("dist"), &dist::platforms("all")?)?;
    run(cargo().args([
        "build",
        "--release",
        "-p",
        "sfjrm_master",
        "--bin",
        "sfjrm-master",
    ]))
}

fn pytest(python: PathBuf, pytest_args: &[String]) -> Result {
    // One worker per core (pytest-xdist), each module on one worker (its module fixtures built
    // once), in the order of tests/conftest.py's SLOWEST_FIRST; `-n 0` in PYTEST ARGS runs serially.
    let mut pytest = Command::new(python);
    pytest
        .args(["-m", "pytest", "tests", "-n", "auto", "--dist", "loadfile"])
        .arg("--no-loadscope-reorder")
        .args(pytest_args);
    run(&mut pytest)
}

/// The job's record of how it was started (`SFJRM_COSIM_LAUNCHER`, read by
/// `sfjrm_cosim.provenance`): `cargo xtask TASK ARGS`, written at the top of its results.
pub fn launcher(job: &mut Command, task: &str, args: &[String]) {
    let line = std::iter::once(format!("cargo xtask {task}"))
        .chain(args.iter().cloned())
        .collect::<Vec<_>>()
        .join(" ");
    job.env("SFJRM_COSIM_LAUNCHER", line);
}

/// `dist` (the host's platform), the venv, then `python -m sfjrm_cosim <default> ARGS` (with `prepend`), or
/// `python -m sfjrm_cosim ARGS` (`default` alone when there are none).
fn cosim_job(task: &str, default: &str, args: &[String], prepend: bool) -> Result {
    host_dist()?;
    let python = python::venv()?;
    let mut job = Command::new(python);
    job.args(["-m", "sfjrm_cosim"]);
    launcher(&mut job, task, args);
    if prepend || args.is_empty() {
        job.arg(default);
    }
    job.args(args);
    run(&mut job)
}

/// `cargo xtask dist --platform <host>`: what the jobs run, into `dist/`. It needs nothing but
/// Rust; `cargo xtask dist` without `--platform` packs every platform.
pub fn host_dist() -> Result {
    dist::dist(&root().join("dist"), &[dist::host()])
}

/// `dist [--out-dir DIR] [--platform NAME]`.
fn dist_command(args: &[String]) -> Result {
    let usage =
        "usage: cargo xtask dist [--out-dir DIR] [--platform linux64|win64|aarch64-linux|all]";
    let (mut out_dir, mut platform) = (root().join("dist"), "all".to_string());
    let mut rest = args.iter();
    while let Some(flag) = rest.next() {
        let value = rest.next().ok_or(usage)?;
        match flag.as_str() {
            "--out-dir" => out_dir = PathBuf::from(value),
            "--platform" => platform.clone_from(value),
            _ => return Err(usage.into()),
        }
    }
    dist::dist(&out_dir, &dist::platforms(&platform)?)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rest = args.get(1..).unwrap_or_default();
    let result = match args.first().map(String::as_str) {
        Some("dist") => dist_command(rest),
        Some("run") => cosim_job("run", "closed-loop", rest, false),
        Some("paper") => cosim_job("paper", "paper", rest, true),
        Some("campaign") => cosim_job("campaign", "campaign", rest, true),
        Some("sensor") => cosim_job("sensor", "sensor", rest, true),
        Some("design") => cosim_job("design", "design", rest, true),
        Some("test") => test(rest),
        Some("bench") => bench::bench(rest),
        Some("venv") => python::venv().map(|_| ()),
        Some("publish") => publish::publish(),
        Some("fuzz") => fuzz::fuzz(rest),
        Some("new-model") => new_model::new_model(rest),
        _ => Err(
            "usage: cargo xtask <dist [--out-dir DIR] [--platform linux64|win64|aarch64-linux|all] | run [ARGS] | paper [ARGS] | campaign [ARGS] | sensor [ARGS] | design [ARGS] | test [PYTEST ARGS] | bench [--native-only | --callgrind] [ARGS] | venv | publish | fuzz [--seconds N | --runs N] [TARGET ...] | new-model NAME>"
                .into(),
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e}");
            ExitCode::FAILURE
        }
    }
}
