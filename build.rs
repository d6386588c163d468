//! Generates `$OUT_DIR/<ModelIdentifier>.rs` from every `modelDescription/<ModelIdentifier>.xml`,
//! by the code-generation crate `codegen/` (its tests hold the parser and the generated code).

use std::path::Path;
use std::{env, fs};

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
    println!("cargo:rerun-if-changed={}", dir.display());
    let out = env::var("OUT_DIR").expect("OUT_DIR");
    let version = env::var("CARGO_PKG_VERSION").expect("CARGO_PKG_VERSION");
    let mut files: Vec<_> = fs::read_dir(&dir)
        .expect("modelDescription/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    files.sort();
    for path in files {
        println!("cargo:rerun-if-changed={}", path.display());
        let text = fs::read_to_string(&path).expect("readable model description");
        let generated = sfjrm_codegen::generate(&text, &version)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        assert_eq!(
            stem,
            generated.model_identifier,
            "{}: file name must be the modelIdentifier",
            path.display()
        );
        let code = Path::new(&out).join(format!("{stem}.rs"));
        fs::write(code, generated.rust).expect("write generated code");
    }
}
