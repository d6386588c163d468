//! `cargo xtask bench [--native-only] [BENCH ARGS]`: `dist`, then the native benchmark
//! (`benches/native`, release) on the shared libraries taken out of the packed `dist/*.fmu`,
//! writing `results/bench_native.json`; then, unless `--native-only`, the fmpy and PythonFMU
//! measurements of `python -m cosim bench`, which merge it into `results/bench.md` and
//! `results/bench.json`. BENCH ARGS go to the native benchmark (`--runs N`, `--batch-ms MS`,
//! `--filter TEXT`).

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{Result, cargo, python, root, run};

/// The FMU's shared library as an importer finds it: `binaries/linux64/<id>.so` of the zip,
/// written to `dir`.
fn extract_library(fmu: &Path, model_identifier: &str, dir: &Path) -> Result<PathBuf> {
    let file = fs::File::open(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let entry = format!("binaries/linux64/{model_identifier}.so");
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

pub fn bench(args: &[String]) -> Result {
    let native_only = args.iter().any(|a| a == "--native-only");
    let bench_args: Vec<&String> = args.iter().filter(|a| *a != "--native-only").collect();
    let root = root();
    let dist = root.join("dist");
    crate::dist::dist(&dist)?;
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
    let libs = target.join("bench-fmus");
    let library = |info: &sfjrm::fmi::ModelInfo| {
        let fmu = dist.join(format!("{}.fmu", info.model_identifier));
        extract_library(&fmu, info.model_identifier, &libs)
    };
    let plant = library(&sfjrm::models::plant::INFO)?;
    let controller = library(&sfjrm::models::controller::INFO)?;
    let native = root.join("results/bench_native.json");
    let mut cmd = cargo();
    cmd.args(["bench", "--quiet", "--bench", "native", "--"])
        .arg("--plant")
        .arg(&plant)
        .arg("--controller")
        .arg(&controller)
        .arg("--out")
        .arg(&native)
        .args(bench_args);
    run(&mut cmd)?;
    if native_only {
        return Ok(());
    }
    let python = python::venv()?;
    let mut job = Command::new(python);
    job.args(["-m", "cosim", "bench", "--native"])
        .arg(&native)
        .arg("--out-dir")
        .arg(root.join("results"))
        .env("PYTHONPATH", root.join("tests"));
    run(&mut job)
}
