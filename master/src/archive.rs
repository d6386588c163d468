//! An `.fmu` unpacked into a temporary folder (removed when the archive is dropped), its model
//! description read and the binary of this platform loaded, with the FMI functions the master calls.

use std::fs;
use std::path::{Path, PathBuf};

use crate::description::{Description, Standard};
use crate::error::Error;
use crate::{fmi2, fmi3};

/// The functions of the loaded binary, by standard.
pub(crate) enum Api {
    Fmi2(fmi2::Api),
    Fmi3(fmi3::Api),
}

pub struct Archive {
    pub path: PathBuf,
    pub description: Description,
    pub(crate) api: Api,
    /// The unpacked files: `resources/` is what the instances are given.
    pub(crate) unpacked: tempfile::TempDir,
    // Declared last: the functions in `api` are dropped before the library is unloaded.
    _library: libloading::Library,
}

/// The folder under `binaries/` of this platform in an archive of `standard`, and the binary's
/// extension.
pub fn platform_folder(standard: Standard) -> (&'static str, &'static str) {
    let fmi3 = standard == Standard::Fmi3;
    match (std::env::consts::ARCH, std::env::consts::OS) {
        ("x86_64", "linux") => (if fmi3 { "x86_64-linux" } else { "linux64" }, "so"),
        ("x86_64", "windows") => (if fmi3 { "x86_64-windows" } else { "win64" }, "dll"),
        ("aarch64", "linux") => ("aarch64-linux", "so"),
        ("x86_64", "macos") => (if fmi3 { "x86_64-darwin" } else { "darwin64" }, "dylib"),
        ("aarch64", "macos") => ("aarch64-darwin", "dylib"),
        (_, os) => ("unknown", if os == "windows" { "dll" } else { "so" }),
    }
}

impl Archive {
    /// Unpack and load `path`; an error says what is missing or damaged.
    pub fn open(path: &Path) -> Result<Self, Error> {
        let archive_error = |reason: String| Error::Archive {
            path: path.to_path_buf(),
            reason,
        };
        let file = fs::File::open(path)
            .map_err(|e| archive_error(format!("cannot open the archive: {e}")))?;
        let mut zip = zip::ZipArchive::new(file)
            .map_err(|e| archive_error(format!("not a valid FMU (zip) archive: {e}")))?;
        let unpacked = tempfile::Builder::new()
            .prefix("sfjrm_master_")
            .tempdir()
            .map_err(|e| archive_error(format!("cannot make a temporary folder: {e}")))?;
        zip.extract(unpacked.path())
            .map_err(|e| archive_error(format!("cannot unpack: {e}")))?;
        let description_error = |reason: String| Error::Description {
            path: path.to_path_buf(),
            reason,
        };
        let text = fs::read_to_string(unpacked.path().join("modelDescription.xml"))
            .map_err(|e| description_error(format!("cannot read it: {e}")))?;
        let description = Description::parse(&text).map_err(description_error)?;
        let (folder, extension) = platform_folder(description.standard);
        let binary = unpacked
            .path()
            .join("binaries")
            .join(folder)
            .join(format!("{}.{extension}", description.model_identifier));
        let binary_error = |reason: String| Error::Binary {
            path: path.to_path_buf(),
            reason,
        };
        if !binary.is_file() {
            return Err(binary_error(format!(
                "has no binary for this platform (binaries/{folder}/{}.{extension})",
                description.model_identifier
            )));
        }
        // SAFETY: loading runs the library's initializers; an FMU's binary is code the user chose
        // to run, as with any importer.
        let library = unsafe { libloading::Library::new(&binary) }
            .map_err(|e| binary_error(format!("cannot load binaries/{folder}: {e}")))?;
        let api = match description.standard {
            Standard::Fmi2 => fmi2::Api::load(&library).map(Api::Fmi2),
            Standard::Fmi3 => fmi3::Api::load(&library).map(Api::Fmi3),
        }
        .map_err(|e| binary_error(format!("binaries/{folder}: {e}")))?;
        Ok(Archive {
            path: path.to_path_buf(),
            description,
            api,
            unpacked,
            _library: library,
        })
    }

    /// The unpacked `resources/` folder.
    pub(crate) fn resources(&self) -> PathBuf {
        self.unpacked.path().join("resources")
    }
}
