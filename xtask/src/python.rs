//! The Python environment of the tests and the jobs: `.venv` with the pinned
//! `tests/requirements.txt`, then the package `python/` (`sfjrm_cosim`) installed editable
//! (`pip install -e python/`), refreshed when either file changes; then the native master's binding
//! (`master/python`, `sfjrm_native`) built by maturin into the venv, rebuilt when a source of the
//! master changes.

use std::fs;
use std::path::PathBuf;
use std::process::Command;

use crate::{Result, root, run};

/// Creates or refreshes `.venv` and returns its interpreter.
pub fn venv() -> Result<PathBuf> {
    let root = root();
    let venv = root.join(".venv");
    let python = venv.join("bin/python");
    let requirements = root.join("tests/requirements.txt");
    let package = root.join("python");
    let pyproject = package.join("pyproject.toml");
    let mut wanted = String::new();
    for file in [&requirements, &pyproject] {
        let text = fs::read_to_string(file).map_err(|e| format!("{}: {e}", file.display()))?;
        wanted += &format!("# {}\n{text}", file.display());
    }
    let stamp = venv.join("requirements.installed");
    if python.exists() && fs::read_to_string(&stamp).is_ok_and(|s| s == wanted) {
        native(&venv)?;
        return Ok(python);
    }
    if !python.exists() {
        let base = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
        run(Command::new(base).args(["-m", "venv"]).arg(&venv))?;
    }
    let pip = |args: &[&str]| {
        let mut cmd = Command::new(&python);
        cmd.args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
        ])
        .args(args);
        cmd
    };
    run(pip(&["-r"]).arg(&requirements))?;
    // Editable: the jobs' default paths (dist/, results/) resolve to this repository. pip's build
    // isolation fetches setuptools for the build from the index.
    run(pip(&["-e"]).arg(&package))?;
    fs::write(&stamp, wanted).map_err(|e| format!("{}: {e}", stamp.display()))?;
    native(&venv)?;
    Ok(python)
}

/// Every file that the binding is built from, in a stable order.
fn native_sources(dir: &std::path::Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    paths.sort();
    for path in paths {
        if path.is_dir() {
            native_sources(&path, out);
        } else if path
            .extension()
            .is_some_and(|e| e == "rs" || e == "toml" || e == "c")
        {
            out.push(path);
        }
    }
}

/// `maturin develop --release` of `master/python` into the venv, when its sources (or Cargo.lock)
/// differ from the last build's.
fn native(venv: &std::path::Path) -> Result<()> {
    use std::hash::{DefaultHasher, Hash, Hasher};
    let root = root();
    let mut files = Vec::new();
    native_sources(&root.join("master"), &mut files);
    files.push(root.join("Cargo.lock"));
    let mut hasher = DefaultHasher::new();
    for file in &files {
        file.hash(&mut hasher);
        fs::read(file)
            .map_err(|e| format!("{}: {e}", file.display()))?
            .hash(&mut hasher);
    }
    let wanted = format!("{:016x}\n", hasher.finish());
    let stamp = venv.join("native.installed");
    if fs::read_to_string(&stamp).is_ok_and(|s| s == wanted) {
        return Ok(());
    }
    let bin = venv.join("bin");
    let path = std::env::join_paths(std::iter::once(bin.clone()).chain(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    )))
    .map_err(|e| e.to_string())?;
    run(Command::new(bin.join("maturin"))
        .args(["develop", "--release", "--quiet", "-m"])
        .arg(root.join("master/python/Cargo.toml"))
        .env("VIRTUAL_ENV", venv)
        .env("PATH", path))?;
    fs::write(&stamp, wanted).map_err(|e| format!("{}: {e}", stamp.display()))
}
