//! The Python environment of the tests and the jobs: `.venv` with the pinned
//! `tests/requirements.txt`, then the package `python/` (`sfjrm_cosim`) installed editable
//! (`pip install -e python/`), refreshed when either file changes.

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
    Ok(python)
}
