//! `cargo xtask dist`: release build of every FMU crate and a reproducible `.fmu` zip each
//! (sorted entries, fixed timestamps and permissions), holding the model description embedded
//! in the binary's crate, the shared library and the documentation; then the SSP of the closed
//! loop holding both (`ssp.rs`).

use std::fs;
use std::io::{Cursor, Write};
use std::path::Path;

use sfjrm::fmi::ModelInfo;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::{Result, cargo, doc, root, run, ssp};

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

pub fn dist(out_dir: &Path) -> Result {
    let models = sfjrm::fmus();
    let mut build = cargo();
    build.args(["build", "--release"]);
    for m in &models {
        build.args(["--package", &package_name(m.model_identifier)]);
    }
    run(&mut build)?;
    fs::create_dir_all(out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let mut fmus = Vec::new();
    for m in &models {
        let bytes = pack(m)?;
        write(&out_dir.join(format!("{}.fmu", m.model_identifier)), &bytes)?;
        fmus.push((m.model_identifier.to_string(), bytes));
    }
    let archive = zip(ssp::entries(&models, &fmus)?)?;
    write(&out_dir.join(ssp::FILE_NAME), &archive)
}

fn write(path: &Path, bytes: &[u8]) -> Result {
    fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("xtask: wrote {}", path.display());
    Ok(())
}

fn pack(m: &ModelInfo) -> Result<Vec<u8>> {
    let library = root().join(format!(
        "target/release/lib{}.so",
        package_name(m.model_identifier)
    ));
    let binary = fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    let entries: Vec<(String, Vec<u8>)> = vec![
        (
            "modelDescription.xml".into(),
            m.model_description.as_bytes().to_vec(),
        ),
        (
            format!("binaries/linux64/{}.so", m.model_identifier),
            binary,
        ),
        (
            "documentation/index.html".into(),
            doc::index_html(m)?.into_bytes(),
        ),
    ];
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
