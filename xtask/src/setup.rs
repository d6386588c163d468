//! What a command needs on the machine beyond Rust and Python, and its installation: the one place
//! that knows which tool comes from which package.
//!
//! `cargo xtask dist` for win64 needs the target's standard library and mingw-w64, for aarch64-linux
//! the target's standard library and Debian's gcc-aarch64-linux-gnu; `cargo xtask test` needs both
//! standard libraries (`rustup target add`), and the programs the tests call: `nm` (binutils),
//! `gcc`, `valgrind`, `x86_64-w64-mingw32-gcc` (mingw-w64), Wine, `aarch64-linux-gnu-gcc` and
//! `qemu-aarch64` (qemu-user).
//! What is missing is installed before anything is built: the rustup target with rustup, the
//! programs with one `apt-get update` and one `apt-get install` when the xtask runs as root on a
//! machine with apt-get. When it cannot install something (not root, no apt-get, no rustup), it
//! stops with one message that names the commands to run.

use std::path::Path;
use std::process::{Command, Stdio};

use crate::{Result, run};

/// A program a command calls, and the Debian packages that provide it.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Program {
    pub name: &'static str,
    /// Other names or paths under which the program counts as installed.
    pub also: &'static [&'static str],
    pub packages: &'static [&'static str],
}

/// The win64 cross linker (`.cargo/config.toml`).
pub const MINGW: &[Program] = &[Program {
    name: "x86_64-w64-mingw32-gcc",
    also: &[],
    packages: &["gcc-mingw-w64-x86-64"],
}];

/// The aarch64-linux cross linker (`.cargo/config.toml`), its binutils (`aarch64-linux-gnu-nm`,
/// `-readelf`) with it, and the aarch64 C library it links against and QEMU runs the tests'
/// programs on: a recommendation of the compiler's package only, which `--no-install-recommends`
/// leaves out, so it is looked for by one of its files.
pub const AARCH64_GCC: &[Program] = &[
    Program {
        name: "aarch64-linux-gnu-gcc",
        also: &[],
        packages: &["gcc-aarch64-linux-gnu"],
    },
    Program {
        name: "/usr/aarch64-linux-gnu/lib/crti.o",
        also: &[],
        packages: &["libc6-dev-arm64-cross"],
    },
];

/// The programs the tests call (tests/fmus/test_exports.py, test_memory.py, test_win64.py), the cross
/// linker of the win64 archives among them.
pub const TEST_PROGRAMS: &[&[Program]] = &[
    &[
        Program {
            name: "nm",
            also: &[],
            packages: &["binutils"],
        },
        Program {
            name: "gcc",
            also: &[],
            packages: &["gcc"],
        },
        Program {
            name: "valgrind",
            also: &[],
            packages: &["valgrind"],
        },
        Program {
            name: "wine",
            also: &["wine64", "/usr/lib/wine/wine64"],
            packages: &["wine", "wine64"],
        },
        Program {
            name: "qemu-aarch64",
            also: &[],
            packages: &["qemu-user"],
        },
    ],
    MINGW,
    AARCH64_GCC,
];

/// The rustup target of the win64 archives.
pub const WIN64_TARGET: &str = "x86_64-pc-windows-gnu";

/// The rustup target of the aarch64-linux libraries (FMI 3.0 archives only).
pub const AARCH64_TARGET: &str = "aarch64-unknown-linux-gnu";

/// The rustup targets whose standard library the tests' `dist` needs.
pub const TEST_TARGETS: &[&str] = &[WIN64_TARGET, AARCH64_TARGET];

fn found(program: &str) -> bool {
    if program.contains('/') {
        return Path::new(program).is_file();
    }
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(program).is_file()))
}

fn quiet(cmd: &mut Command) -> Option<String> {
    let out = cmd.stderr(Stdio::null()).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}

fn is_root() -> bool {
    quiet(Command::new("id").arg("-u")).is_some_and(|uid| uid.trim() == "0")
}

/// The rustup targets of `wanted` whose standard library is not installed; `None`: no rustup.
fn missing_targets(wanted: &[&'static str]) -> Option<Vec<&'static str>> {
    let installed = quiet(Command::new("rustup").args(["target", "list", "--installed"]))?;
    Some(
        wanted
            .iter()
            .copied()
            .filter(|t| !installed.lines().any(|line| line.trim() == *t))
            .collect(),
    )
}

/// Makes sure `programs` and `targets` are installed, installing what is missing, or stops with
/// the commands that would install it.
pub fn ensure(programs: &[&[Program]], targets: &[&'static str]) -> Result {
    let mut packages: Vec<&str> = Vec::new();
    for p in programs.iter().copied().flatten() {
        if !found(p.name) && !p.also.iter().any(|a| found(a)) {
            packages.extend(p.packages);
        }
    }
    let rustup = missing_targets(targets);
    let targets_missing = rustup.clone().unwrap_or_else(|| targets.to_vec());
    if packages.is_empty() && targets_missing.is_empty() {
        return Ok(());
    }
    let root = is_root();
    let apt = found("apt-get");
    let can_apt = packages.is_empty() || (apt && root);
    let can_rustup = targets_missing.is_empty() || rustup.is_some();
    if !(can_apt && can_rustup) {
        let mut why = Vec::new();
        let mut commands = Vec::new();
        if !packages.is_empty() {
            if !apt {
                why.push("no apt-get (install the same programs with this system's packages)");
            } else if !root {
                why.push("not root");
            }
            let sudo = if root { "" } else { "sudo " };
            commands.push(format!(
                "{sudo}apt-get update && {sudo}apt-get install -y --no-install-recommends {}",
                packages.join(" ")
            ));
        }
        if !targets_missing.is_empty() {
            if !can_rustup {
                why.push("no rustup (install the targets' standard library with your toolchain)");
            }
            commands.push(format!("rustup target add {}", targets_missing.join(" ")));
        }
        let mut lacking = Vec::new();
        if !packages.is_empty() {
            lacking.push(format!("the Debian packages {}", packages.join(", ")));
        }
        if !targets_missing.is_empty() {
            lacking.push(format!(
                "the standard library of {}",
                targets_missing.join(", ")
            ));
        }
        return Err(format!(
            "this machine lacks {}, and the xtask cannot install them here ({}); run\n    {}\n\
             then the command again",
            lacking.join(" and "),
            why.join("; "),
            commands.join("\n    ")
        ));
    }
    if !targets_missing.is_empty() {
        run(Command::new("rustup")
            .args(["target", "add"])
            .args(&targets_missing))?;
    }
    if !packages.is_empty() {
        let apt_get = || {
            let mut cmd = Command::new("apt-get");
            cmd.env("DEBIAN_FRONTEND", "noninteractive");
            cmd
        };
        run(apt_get().args(["update", "-qq"]))?;
        run(apt_get()
            .args(["install", "-y", "-qq", "--no-install-recommends"])
            .args(&packages))?;
    }
    Ok(())
}
