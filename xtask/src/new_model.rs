//! `cargo xtask new-model NAME`: the scaffold of a model in one command. Writes the model
//! description, its documentation page, the Rust model and its FMU crate, and adds the model to
//! the list in `src/models/mod.rs`; the result builds, packs and passes the validators as it is (a
//! first-order lag, to be replaced by the model's own equations). The templates are in
//! `xtask/templates/`.

use std::fs;
use std::path::{Path, PathBuf};

use crate::dist::package_name;
use crate::{Result, root};

const MODEL_XML: &str = include_str!("../templates/model.xml");
const DOC_HTML: &str = include_str!("../templates/doc.html");
const MODEL_RS: &str = include_str!("../templates/model.rs.in");
const CARGO_TOML: &str = include_str!("../templates/Cargo.toml.in");
const LIB_RS: &str = include_str!("../templates/lib.rs.in");

/// The marker after which the models' list in `src/models/mod.rs` starts.
const LIST: &str = "models! {\n";

/// Rust's keywords: a module cannot be named so.
const KEYWORDS: &[&str] = &[
    "as", "async", "await", "box", "break", "const", "continue", "crate", "do", "dyn", "else",
    "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl", "in", "let", "loop",
    "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref", "return", "self",
    "static", "struct", "super", "trait", "true", "try", "type", "typeof", "unsafe", "unsized",
    "use", "virtual", "where", "while", "yield",
];

pub fn new_model(args: &[String]) -> Result {
    let [name] = args else {
        return Err(
            "usage: cargo xtask new-model NAME (the modelIdentifier, e.g. FirstOrderLag)".into(),
        );
    };
    let files = scaffold(&root(), name)?;
    for f in &files {
        eprintln!("xtask: wrote {}", f.display());
    }
    eprintln!(
        "xtask: {name} is a first-order lag; `cargo xtask dist` packs it. Next: its equations in \
         src/models/{}/mod.rs, its variables in modelDescription/{name}.xml, its page in \
         modelDescription/doc/{name}.html, and if wanted an icon modelDescription/icon/{name}.png \
         (docs/adding-a-model.md)",
        package_name(name)
    );
    Ok(())
}

/// Checks `name` and writes the model under `root`; the paths it wrote or changed.
pub fn scaffold(root: &Path, name: &str) -> Result<Vec<PathBuf>> {
    let module = check_name(name)?;
    let xml = root.join(format!("modelDescription/{name}.xml"));
    let doc = root.join(format!("modelDescription/doc/{name}.html"));
    let model = root.join(format!("src/models/{module}/mod.rs"));
    let crate_dir = root.join(format!("fmus/{module}"));
    for path in [&xml, &doc, &model, &crate_dir] {
        if path.exists() {
            return Err(format!(
                "{}: exists already (a model of that name?)",
                path.display()
            ));
        }
    }
    let list_path = root.join("src/models/mod.rs");
    let list =
        fs::read_to_string(&list_path).map_err(|e| format!("{}: {e}", list_path.display()))?;
    let list = add_to_list(&list, &module).map_err(|e| format!("{}: {e}", list_path.display()))?;

    let fill = |t: &str| t.replace("{{Name}}", name).replace("{{name}}", &module);
    let files = [
        (xml, fill(MODEL_XML)),
        (doc, fill(DOC_HTML)),
        (model, fill(MODEL_RS)),
        (crate_dir.join("Cargo.toml"), fill(CARGO_TOML)),
        (crate_dir.join("src/lib.rs"), fill(LIB_RS)),
        (list_path, list),
    ];
    let mut written = Vec::new();
    for (path, text) in files {
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// The module (and FMU crate) name of a model identifier, or why the identifier cannot be one.
pub fn check_name(name: &str) -> Result<String> {
    let mut chars = name.chars();
    let first_upper = chars.next().is_some_and(|c| c.is_ascii_uppercase());
    if !first_upper || !chars.all(|c| c.is_ascii_alphanumeric()) || name.len() > 64 {
        return Err(format!(
            "{name:?}: a model name is a Rust type name and the FMU's modelIdentifier: an ASCII \
             capital, then letters and digits (at most 64), e.g. FirstOrderLag"
        ));
    }
    let module = package_name(name);
    if KEYWORDS.contains(&module.as_str()) || module == "dynamics" {
        return Err(format!(
            "{name:?}: its module would be named {module}, which Rust or the crate already uses"
        ));
    }
    Ok(module)
}

/// `src/models/mod.rs` with `module` added at the end of the `models! { ... }` list.
fn add_to_list(text: &str, module: &str) -> Result<String> {
    let start = text.find(LIST).ok_or("no `models! {` list")? + LIST.len();
    let end = start
        + text[start..]
            .find('}')
            .ok_or("the `models! {` list is not closed")?;
    let listed: Vec<&str> = text[start..end]
        .split(',')
        .map(str::trim)
        .filter(|m| !m.is_empty())
        .collect();
    if listed.contains(&module) {
        return Err(format!("{module} is listed already"));
    }
    Ok(format!("{}    {module},\n{}", &text[..end], &text[end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_must_be_a_type_name_whose_module_is_free() {
        assert_eq!(check_name("FirstOrderLag").unwrap(), "first_order_lag");
        for bad in ["", "lag", "First_Lag", "Lag-2", "Läg", "Type", "Dynamics"] {
            assert!(check_name(bad).is_err(), "{bad}");
        }
        assert!(check_name(&format!("A{}", "b".repeat(64))).is_err());
    }

    #[test]
    fn the_model_is_added_at_the_end_of_the_list() {
        let text = "pub mod dynamics;\nmodels! {\n    plant,\n    sensor,\n}\n";
        let added = add_to_list(text, "lag").unwrap();
        assert_eq!(
            added,
            "pub mod dynamics;\nmodels! {\n    plant,\n    sensor,\n    lag,\n}\n"
        );
        assert!(
            add_to_list(&added, "lag")
                .unwrap_err()
                .contains("listed already")
        );
        assert!(add_to_list("pub mod plant;\n", "lag").is_err());
    }

    #[test]
    fn the_repositorys_list_takes_a_model() {
        let path = root().join("src/models/mod.rs");
        let text = fs::read_to_string(path).unwrap();
        let added = add_to_list(&text, "first_order_lag").unwrap();
        assert_eq!(added.len(), text.len() + "    first_order_lag,\n".len());
    }

    #[test]
    fn a_model_that_exists_is_refused_before_anything_is_written() {
        let dir = std::env::temp_dir().join(format!("sfjrm-new-model-{}", std::process::id()));
        fs::create_dir_all(dir.join("modelDescription")).unwrap();
        fs::write(dir.join("modelDescription/Lag.xml"), "").unwrap();
        let err = scaffold(&dir, "Lag").unwrap_err();
        assert!(err.contains("exists already"), "{err}");
        assert!(!dir.join("src").exists());
        fs::remove_dir_all(&dir).unwrap();
    }
}
