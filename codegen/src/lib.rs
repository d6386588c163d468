//! The code generation of the runtime's `build.rs`: reads a model's FMI 2.0 description
//! (`modelDescription/<ModelIdentifier>.xml`, the single source of truth), refuses what the runtime
//! cannot serve with the line it concerns, and writes the Rust the model's crate includes (value
//! references, variable table, `Variables`, GUID, the description with it filled in) and the FMI 3.0
//! description generated from it. The XML and the code cannot drift.

mod description;
mod error;
mod fmi3;
mod rust;
pub mod xml;

pub use description::{Description, LOG_CATEGORIES, Unknown, Var, parse};
pub use error::Error;
pub use fmi3::{FMI3_TIME_VR, Fmi3, fmi3};

/// Namespace of the GUIDs and instantiation tokens: UUID v5 of this DNS name.
const GUID_NAMESPACE_NAME: &str = "sfjrm.fmu.models";
const GUID_PLACEHOLDER: &str = "guid=\"@GUID@\"";
/// Filled in with the runtime crate's version (`version` in Cargo.toml, the one source of it).
const VERSION_PLACEHOLDER: &str = "version=\"@VERSION@\"";

fn namespace() -> uuid::Uuid {
    uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_DNS, GUID_NAMESPACE_NAME.as_bytes())
}

/// What one description generates.
#[derive(Debug, Clone, PartialEq)]
pub struct Generated {
    pub model_identifier: String,
    /// `$OUT_DIR/<ModelIdentifier>.rs`.
    pub rust: String,
}

/// Reads, checks and generates one description; `version` is the runtime crate's version.
pub fn generate(text: &str, version: &str) -> Result<Generated, Error> {
    let desc = parse(text)?;
    let rust = rust::rust(text, &desc, version)?;
    Ok(Generated {
        model_identifier: desc.model_identifier,
        rust,
    })
}
