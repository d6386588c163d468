//! `cargo xtask bench [--native-only] [--dist DIR] [--out FILE] [BENCH ARGS]`: `dist`, then the native
//! benchmark (`benches/native`, release) on the shared libraries taken out of the packed
//! `dist/*.fmu` (FMI 2.0) and `dist/fmi3/*.fmu` (FMI 3.0, the same cases through `fmi3*`), writing
//! `results/bench_native.json`; then, unless `--native-only`, the fmpy and
//! PythonFMU measurements of `python -m sfjrm_cosim bench`, which merge it into `results/bench.md` and
//! `results/bench.json`, with the native master's benchmark (`master/benches/closed_loop.rs` on the
//! packed archives, `results/bench_master.json`). BENCH ARGS go to the native benchmark (`--runs N`, `--batch-ms MS`,
//! `--filter TEXT`); `--out` writes the native figures elsewhere (with `--native-only`). Before
//! the native benchmark the PythonFMU plant is packed (`python/sfjrm_cosim/pyfmu/build.py` through the venv)
//! and extracted, so that the benchmark also steps it through its C ABI; if that fails, the
//! benchmark runs without it and its file says why.
//!
//! `cargo xtask bench --callgrind [--dist DIR] [--out FILE]`: instructions per call of the key
//! cases through the C ABI (the model-exchange right-hand side also on the model alone), counted by valgrind's callgrind (independent of the machine's load),
//! written to `results/bench_callgrind.json` (or FILE). `--dist DIR` takes the FMUs packed in DIR
//! instead of building them (e.g. those of an older commit, for a before/after comparison).

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{Result, cargo, python, root, run};

/// The cases whose instructions `--callgrind` counts (keys of the native benchmark).
const CALLGRIND_CASES: [&str; 10] = [
    "doStep FlexibleJointPlant h=1e-3",
    "doStep FlexibleJointPlant h=1e-2",
    "doStep SmcHgoController SFC h=1e-3",
    "doStep SmcHgoController OFC eps=0.001 order 3 h=1e-3",
    "doStep SmcHgoController OFC eps=0.01 input derivatives h=1e-3",
    "doStep SmcHgoController OFC eps=0.01 order 3 h=1e-4 from integer ns",
    "getReal SmcHgoController all 7 outputs",
    "setReal SmcHgoController all 5 inputs",
    "getRealOutputDerivatives FlexibleJointPlant theta1 orders 1..3",
    "closedLoop both OFC eps=0.01 order 3 h=1e-4",
];
/// The model-exchange cases, counted twice: through the C ABI and on the model alone (the
/// floor), instructions per right-hand-side evaluation (`fmi2SetTime` +
/// `fmi2SetContinuousStates` + `fmi2GetDerivatives`).
const CALLGRIND_ME_CASES: [&str; 3] = [
    "modelExchange FlexibleJointPlant RHS",
    "modelExchange SmcHgoController RHS OFC eps=0.01",
    "modelExchange SmcHgoController RHS SFC",
];
const CALLGRIND_CALLS: u64 = 2000;

/// The FMU's shared library as an importer finds it: `binaries/<platform>/<id>.so` of the zip
/// (`linux64` in an FMI 2.0 archive, `x86_64-linux` in an FMI 3.0 one), written to `dir`.
fn extract_library(
    fmu: &Path,
    platform: &str,
    model_identifier: &str,
    dir: &Path,
) -> Result<PathBuf> {
    let file = fs::File::open(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let entry = format!("binaries/{platform}/{model_identifier}.so");
    let mut bytes = Vec::new();
    zip.by_name(&entry)
        .map_err(|e| format!("{}: {entry}: {e}", fmu.display()))?
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{}: {entry}: {e}", fmu.display()))?;
    fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join(format!("{model_identifier}.so"));
    fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

struct Options {
    native_only: bool,
    callgrind: bool,
    dist: Option<PathBuf>,
    out: Option<PathBuf>,
    rest: Vec<String>,
}

fn options(args: &[String]) -> Result<Options> {
    let mut o = Options {
        native_only: false,
        callgrind: false,
        dist: None,
        out: None,
        rest: Vec::new(),
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--native-only" => o.native_only = true,
            "--callgrind" => o.callgrind = true,
            "--dist" | "--out" => {
                let value = it.next().ok_or(format!("bench: {a} needs a value"))?;
                let slot = if a == "--dist" {
                    &mut o.dist
                } else {
                    &mut o.out
                };
                *slot = Some(PathBuf::from(value));
            }
            _ => o.rest.push(a.clone()),
        }
    }
    Ok(o)
}

/// The FMUs' libraries: those of the FMI 2.0 archives and, when the directory has them, of the
/// FMI 3.0 archives (`fmi3/<Model>.fmu`).
struct Libraries {
    plant: PathBuf,
    controller: PathBuf,
    fmi3: Option<(PathBuf, PathBuf)>,
}

/// The FMUs' libraries, from `dist` (built now) or from the given directory of `.fmu` files.
fn libraries(dist: Option<&Path>, tag: &str) -> Result<Libraries> {
    let root = root();
    let dir = match dist {
        Some(d) => d.to_path_buf(),
        None => {
            let d = root.join("dist");
            crate::host_dist()?;
            d
        }
    };
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
    let libs = target.join("bench-fmus").join(tag);
    let library = |info: &sfjrm::fmi::ModelInfo| {
        let fmu = dir.join(format!("{}.fmu", info.model_identifier));
        extract_library(&fmu, "linux64", info.model_identifier, &libs)
    };
    let library3 = |info: &sfjrm::fmi::ModelInfo| {
        let fmu = dir
            .join("fmi3")
            .join(format!("{}.fmu", info.model_identifier));
        extract_library(
            &fmu,
            "x86_64-linux",
            info.model_identifier,
            &libs.join("fmi3"),
        )
    };
    let (plant, controller) = (
        &sfjrm::models::plant::INFO,
        &sfjrm::models::controller::INFO,
    );
    let fmi3 = if dir.join("fmi3").is_dir() {
        Some((library3(plant)?, library3(controller)?))
    } else {
        eprintln!(
            "xtask: {} has no fmi3/: the FMI 3.0 sides are not measured",
            dir.display()
        );
        None
    };
    Ok(Libraries {
        plant: library(plant)?,
        controller: library(controller)?,
        fmi3,
    })
}

/// Packs the PythonFMU plant (`python/sfjrm_cosim/pyfmu/build.py`, `pythonfmu build` into target/pythonfmu),
/// extracts the whole `.fmu` (its `resources/` hold the Python class and the `pythonfmu` package)
/// and finds the venv's libpython, which the PythonFMU's C++ wrapper needs in the process.
/// Returns the native benchmark's arguments for it.
fn python_fmu() -> Result<Vec<String>> {
    let python = python::venv()?;
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root().join("target"), PathBuf::from);
    let script = "import sys, sysconfig, pathlib\n\
                  from sfjrm_cosim.pyfmu.build import build\n\
                  print(build(pathlib.Path(sys.argv[1])))\n\
                  print(pathlib.Path(sysconfig.get_config_var('LIBDIR')) / sysconfig.get_config_var('LDLIBRARY'))\n";
    let out = Command::new(python)
        .args(["-c", script])
        .arg(target.join("pythonfmu"))
        .output()
        .map_err(|e| format!("python: {e}"))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let mut lines = stdout.lines().rev();
    let (Some(libpython), Some(fmu), true) = (lines.next(), lines.next(), out.status.success())
    else {
        return Err(format!(
            "building the PythonFMU plant failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    };
    let dir = target.join("bench-fmus").join("pythonfmu");
    let _ = fs::remove_dir_all(&dir);
    let file = fs::File::open(fmu).map_err(|e| format!("{fmu}: {e}"))?;
    zip::ZipArchive::new(file)
        .and_then(|mut z| z.extract(&dir))
        .map_err(|e| format!("{fmu}: {e}"))?;
    Ok(vec![
        "--pyfmu".into(),
        dir.display().to_string(),
        "--libpython".into(),
        libpython.into(),
    ])
}

fn native_bench(plant: &Path, controller: &Path) -> Command {
    let mut cmd = cargo();
    cmd.current_dir(root())
        .args(["bench", "--quiet", "--bench", "native", "--"])
        .arg("--plant")
        .arg(plant)
        .arg("--controller")
        .arg(controller);
    cmd
}

pub fn bench(args: &[String]) -> Result {
    let o = options(args)?;
    if o.callgrind {
        return callgrind(&o);
    }
    let libs = libraries(o.dist.as_deref(), "current")?;
    let native = o
        .out
        .clone()
        .unwrap_or_else(|| root().join("results/bench_native.json"));
    let pyfmu = python_fmu().unwrap_or_else(|why| {
        eprintln!("xtask: the PythonFMU plant is not measured: {why}");
        vec!["--pyfmu-skip".into(), why]
    });
    let mut cmd = native_bench(&libs.plant, &libs.controller);
    if let Some((plant3, controller3)) = &libs.fmi3 {
        cmd.arg("--plant3")
            .arg(plant3)
            .arg("--controller3")
            .arg(controller3);
    }
    cmd.arg("--out").arg(&native).args(&pyfmu).args(&o.rest);
    run(&mut cmd)?;
    if o.native_only {
        return Ok(());
    }
    // The native master's loop against the FMUs' own calls, on the packed archives.
    let master = root().join("results/bench_master.json");
    let dist = o.dist.clone().unwrap_or_else(|| root().join("dist"));
    run(cargo()
        .current_dir(root())
        .args([
            "bench",
            "--quiet",
            "-p",
            "sfjrm_master",
            "--bench",
            "closed_loop",
            "--",
        ])
        .arg(&dist)
        .arg("--out")
        .arg(&master))?;
    let python = python::venv()?;
    let mut job = Command::new(python);
    job.args(["-m", "sfjrm_cosim", "bench", "--native"])
        .arg(&native)
        .arg("--master")
        .arg(&master)
        .arg("--out-dir")
        .arg(root().join("results"));
    crate::launcher(&mut job, "bench", args);
    run(&mut job).map_err(|e| {
        format!(
            "{e}\n(the fmpy/PythonFMU part is `python -m sfjrm_cosim bench`; the native figures are in {}; \
             `cargo xtask bench --native-only` runs the native part alone)",
            native.display()
        )
    })
}

/// Instructions per call of each key case under callgrind, counted inside the benchmark's
/// `profiled` function only (the warm-up and the setup are not counted).
fn callgrind(o: &Options) -> Result {
    let tag = if o.dist.is_some() { "other" } else { "current" };
    let Libraries {
        plant, controller, ..
    } = libraries(o.dist.as_deref(), tag)?;
    // Build first, so that the runner below only runs the benchmark.
    run(cargo().args(["bench", "--quiet", "--bench", "native", "--no-run"]))?;
    let runner = "valgrind --tool=callgrind --callgrind-out-file=/dev/null \
                  --collect-atstart=no --toggle-collect=*profiled*";
    let mut rows = Vec::new();
    let runs = CALLGRIND_CASES.iter().map(|c| (*c, "ffi")).chain(
        CALLGRIND_ME_CASES
            .iter()
            .flat_map(|c| [(*c, "ffi"), (*c, "model")]),
    );
    for (case, side) in runs {
        let mut cmd = native_bench(&plant, &controller);
        cmd.args(["--only", case, "--callgrind", &CALLGRIND_CALLS.to_string()])
            .args(["--callgrind-side", side])
            .env("CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER", runner);
        let out = cmd.output().map_err(|e| format!("valgrind: {e}"))?;
        let stderr = String::from_utf8_lossy(&out.stderr);
        let collected = stderr
            .lines()
            .find_map(|l| l.split("Collected :").nth(1))
            .and_then(|n| n.trim().replace(',', "").parse::<u64>().ok())
            .filter(|_| out.status.success())
            .ok_or_else(|| format!("callgrind of \"{case}\" failed:\n{stderr}"))?;
        let per_call = collected as f64 / CALLGRIND_CALLS as f64;
        println!("{per_call:>10.0} instructions per call  {case} ({side})");
        rows.push(format!(
            "  {{\"case\": \"{case}\", \"side\": \"{side}\", \"instructions_per_call\": {per_call:.1}, \"calls\": {CALLGRIND_CALLS}}}"
        ));
    }
    let path = o
        .out
        .clone()
        .unwrap_or_else(|| root().join("results/bench_callgrind.json"));
    if let Some(dir) = path.parent() {
        fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let text = format!("[\n{}\n]\n", rows.join(",\n"));
    fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("xtask: wrote {}", path.display());
    Ok(())
}
