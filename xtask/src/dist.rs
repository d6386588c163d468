//! `cargo xtask dist`: release build of every FMU crate for each platform and a reproducible
//! `.fmu` zip each (sorted entries, fixed timestamps and permissions), holding the model
//! description embedded in the binary's crate, one shared library per platform, the
//! documentation and the icon `model.png`; then the SSPs of the closed loop, without and
//! with the encoder (`ssp.rs`).
//!
//! Beside each FMI 2.0 archive `dist/<Model>.fmu`, an FMI 3.0 archive `dist/fmi3/<Model>.fmu` of the
//! same binaries (each exports both standards' functions) with the FMI 3.0 description build.rs
//! generated, its platform folders (`binaries/x86_64-linux`, `binaries/x86_64-windows`,
//! `binaries/aarch64-linux`), the same documentation and the icon where FMI 3.0 puts it
//! (`terminalsAndIcons/icon.png`).
//!
//! Platforms (`--platform linux64|win64|aarch64-linux|all`, default `all`): the host's, built by a
//! plain `cargo build` (`linux64`, `.so`; on a macOS host `darwin64`, `.dylib`, untested), `win64`,
//! cross-built for `x86_64-pc-windows-gnu` with mingw-w64, and `aarch64-linux`, cross-built for
//! `aarch64-unknown-linux-gnu` with Debian's gcc-aarch64-linux-gnu, which FMI 2.0 has no folder for:
//! only the FMI 3.0 archives carry it (the linkers and their flags are in `.cargo/config.toml`).

use std::fs;
use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

use sfjrm::fmi::ModelInfo;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::{Result, cargo, doc, root, run, setup, ssp};

/// The cargo package of an FMU: its model identifier in snake case.
pub fn package_name(model_identifier: &str) -> String {
    let mut name = String::new();
    for (i, c) in model_identifier.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            name.push('_');
        }
        name.push(c.to_ascii_lowercase());
    }
    name
}

/// A platform an FMU carries a library for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Platform {
    /// Its name for `--platform`.
    pub name: &'static str,
    /// The folder under `binaries/` of an FMI 2.0 archive (FMI 2.0, section 2.2.4); `None`: FMI
    /// 2.0 has no name for the platform, only the FMI 3.0 archives carry it.
    pub folder: Option<&'static str>,
    /// The folder under `binaries/` of an FMI 3.0 archive (its platform tuple, FMI 3.0 section
    /// 2.5.1.4).
    pub folder3: &'static str,
    /// The cargo target to cross-build for, and its linker (with what it links against); `None`: the host's (`target/release`).
    target: Option<(&'static str, &'static [setup::Program])>,
    /// The library's file name is `{prefix}{package}.{extension}` as cargo writes it.
    prefix: &'static str,
    pub extension: &'static str,
}

pub const WIN64: Platform = Platform {
    name: "win64",
    folder: Some("win64"),
    folder3: "x86_64-windows",
    target: Some((setup::WIN64_TARGET, setup::MINGW)),
    prefix: "",
    extension: "dll",
};

pub const LINUX64: Platform = Platform {
    name: "linux64",
    folder: Some("linux64"),
    folder3: "x86_64-linux",
    target: None,
    prefix: "lib",
    extension: "so",
};

/// aarch64 Linux (a Raspberry Pi, a Jetson, an ARM cloud machine): cross-built with Debian's
/// gcc-aarch64-linux-gnu as the linker, in the FMI 3.0 archives only.
pub const AARCH64_LINUX: Platform = Platform {
    name: "aarch64-linux",
    folder: None,
    folder3: "aarch64-linux",
    target: Some((setup::AARCH64_TARGET, setup::AARCH64_GCC)),
    prefix: "lib",
    extension: "so",
};

/// The host's platform, built without `--target`.
pub fn host() -> Platform {
    if cfg!(target_os = "macos") {
        let arm = cfg!(target_arch = "aarch64");
        Platform {
            name: if arm { "aarch64-darwin" } else { "darwin64" },
            folder: if arm { None } else { Some("darwin64") },
            folder3: if arm {
                "aarch64-darwin"
            } else {
                "x86_64-darwin"
            },
            target: None,
            prefix: "lib",
            extension: "dylib",
        }
    } else if cfg!(windows) {
        Platform {
            target: None,
            ..WIN64
        }
    } else if cfg!(target_arch = "aarch64") {
        Platform {
            target: None,
            ..AARCH64_LINUX
        }
    } else {
        LINUX64
    }
}

/// The platforms named by `--platform`: `all` (the default) is the host's, win64 and aarch64-linux
/// (each once).
pub fn platforms(name: &str) -> Result<Vec<Platform>> {
    let host = host();
    let cross = [WIN64, AARCH64_LINUX];
    if name == "all" {
        let mut all = vec![host];
        all.extend(cross.into_iter().filter(|p| p.name != host.name));
        return Ok(all);
    }
    if name == host.name {
        return Ok(vec![host]);
    }
    match cross.into_iter().find(|p| p.name == name) {
        Some(p) => Ok(vec![p]),
        None => Err(format!(
            "unknown platform {name:?}: one of {}, {}, all",
            host.name,
            cross.map(|p| p.name).join(", ")
        )),
    }
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root().join("target"), PathBuf::from)
}

impl Platform {
    fn library(&self, model_identifier: &str) -> PathBuf {
        let mut dir = target_dir();
        if let Some((target, _)) = self.target {
            dir.push(target);
        }
        dir.join("release").join(format!(
            "{}{}.{}",
            self.prefix,
            package_name(model_identifier),
            self.extension
        ))
    }

    /// A cross build needs the target's standard library and its linker: install them
    /// (`setup.rs`) or say how, rather than let cargo fail deep inside the build.
    fn check_tools(&self) -> Result {
        match self.target {
            Some((target, linker)) => setup::ensure(&[linker], &[target]),
            None => Ok(()),
        }
    }
}

pub fn dist(out_dir: &Path, platforms: &[Platform]) -> Result {
    let models = sfjrm::fmus();
    for p in platforms {
        p.check_tools()?;
    }
    for p in platforms {
        let mut build = cargo();
        build.args(["build", "--release"]);
        if let Some((target, _)) = p.target {
            build.args(["--target", target]);
        }
        for m in models {
            build.args(["--package", &package_name(m.model_identifier)]);
        }
        run(&mut build)?;
    }
    let fmi3_dir = out_dir.join("fmi3");
    fs::create_dir_all(&fmi3_dir).map_err(|e| format!("{}: {e}", fmi3_dir.display()))?;
    let fmi2 = platforms.iter().any(|p| p.folder.is_some());
    if !fmi2 {
        eprintln!(
            "xtask: FMI 2.0 has no platform folder for these platforms: FMI 3.0 archives only"
        );
    }
    let mut fmus = Vec::new();
    for m in models {
        if fmi2 {
            let bytes = pack(m, platforms)?;
            write(&out_dir.join(format!("{}.fmu", m.model_identifier)), &bytes)?;
            fmus.push((m.model_identifier.to_string(), bytes));
        }
        let bytes = pack_fmi3(m, platforms)?;
        write(
            &fmi3_dir.join(format!("{}.fmu", m.model_identifier)),
            &bytes,
        )?;
    }
    if fmi2 {
        for system in ssp::SYSTEMS {
            let archive = zip(ssp::entries(system, models, &fmus)?)?;
            write(&out_dir.join(system.file_name), &archive)?;
        }
    }
    Ok(())
}

fn write(path: &Path, bytes: &[u8]) -> Result {
    fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("xtask: wrote {}", path.display());
    Ok(())
}

/// The model's icon, drawn by `python -m sfjrm_cosim.icons` and committed beside its description
/// (optional: without it the archives have none).
pub fn icon_path(model_identifier: &str) -> PathBuf {
    root()
        .join("modelDescription/icon")
        .join(format!("{model_identifier}.png"))
}

fn read(path: &Path) -> Result<Vec<u8>> {
    fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// `(entry, icon)` when the model has an icon (it is optional: an archive without one is valid).
fn icon_entry(m: &ModelInfo, entry: &str) -> Result<Option<(String, Vec<u8>)>> {
    let path = icon_path(m.model_identifier);
    if !path.exists() {
        return Ok(None);
    }
    Ok(Some((entry.to_string(), read(&path)?)))
}

/// The FMI 2.0 archive: the description, the libraries under the FMI 2.0 platform folders (none
/// for a platform FMI 2.0 has no name for), the documentation, the icon as `model.png`.
fn pack(m: &ModelInfo, platforms: &[Platform]) -> Result<Vec<u8>> {
    pack_with(m, platforms, m.model_description, "model.png", |p| p.folder)
}

/// The FMI 3.0 archive: the generated FMI 3.0 description, the same libraries under the FMI 3.0
/// platform folders, the same documentation, the icon as `terminalsAndIcons/icon.png`.
fn pack_fmi3(m: &ModelInfo, platforms: &[Platform]) -> Result<Vec<u8>> {
    pack_with(
        m,
        platforms,
        m.model_description_fmi3,
        "terminalsAndIcons/icon.png",
        |p| Some(p.folder3),
    )
}

/// An archive of `m`: `description` as `modelDescription.xml`, the documentation, the icon (if
/// any) as `icon`, and the library of each platform under `binaries/<folder>` (`folder`: the
/// platform's folder in the archive's standard, `None` to leave the platform out).
fn pack_with(
    m: &ModelInfo,
    platforms: &[Platform],
    description: &str,
    icon: &str,
    folder: impl Fn(&Platform) -> Option<&'static str>,
) -> Result<Vec<u8>> {
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        (
            "modelDescription.xml".into(),
            description.as_bytes().to_vec(),
        ),
        (
            "documentation/index.html".into(),
            doc::index_html(m)?.into_bytes(),
        ),
    ];
    entries.extend(icon_entry(m, icon)?);
    for p in platforms {
        let Some(folder) = folder(p) else { continue };
        entries.push((
            format!("binaries/{folder}/{}.{}", m.model_identifier, p.extension),
            read(&p.library(m.model_identifier))?,
        ));
    }
    zip(entries)
}

/// A reproducible zip: sorted entries, fixed timestamps and permissions.
fn zip(mut entries: Vec<(String, Vec<u8>)>) -> Result<Vec<u8>> {
    entries.sort();
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(9))
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    for (name, data) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("{name}: {e}"))?;
        zip.write_all(&data).map_err(|e| format!("{name}: {e}"))?;
    }
    Ok(zip.finish().map_err(|e| e.to_string())?.into_inner())
}
