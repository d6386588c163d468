//! `documentation/index.html`: the hand-written text of the model, `modelDescription/doc/<Model>.html`
//! (the body of the page below its heading), in the page this writes around it: the head, with the
//! model's name as the title and the shared `modelDescription/doc/style.css`, and the name as the
//! heading. The variable table, generated from the model description, goes in at
//! `<!-- VARIABLES -->`, the GUID at `<!-- GUID -->`.

use std::fmt::Write as _;
use std::fs;

use sfjrm::fmi::ModelInfo;
use sfjrm::fmi::description::{Causality, Variability};

use crate::{Result, root};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn variable_table(m: &ModelInfo) -> String {
    let mut t = String::from(
        "<table>\n<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th>\
         <th>variability</th><th>description</th></tr>\n",
    );
    for v in m.variables {
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        };
        let variability = match v.variability {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        };
        let _ = writeln!(
            t,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{causality}</td><td>{variability}</td><td>{}</td></tr>",
            v.name,
            v.vr,
            v.ty.name(),
            escape(v.description)
        );
    }
    t.push_str("</table>\n");
    t
}

/// The page of a model around its own text `body`: the head (the name as the title, the style) and
/// the name as the heading.
fn page(name: &str, style: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{name}</title>\n\
         <style>\n{style}</style>\n</head>\n<body>\n<h1>{name}</h1>\n{body}</body>\n</html>\n"
    )
}

pub fn index_html(m: &ModelInfo) -> Result<String> {
    let path = root().join(format!("modelDescription/doc/{}.html", m.model_identifier));
    let body = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    if !body.contains("<!-- VARIABLES -->") {
        return Err(format!("{}: no <!-- VARIABLES --> marker", path.display()));
    }
    if body.contains("<body") {
        return Err(format!(
            "{}: holds a whole page; it is the body below the heading (the head, title and heading \
             are written from the model's name)",
            path.display()
        ));
    }
    let style_path = root().join("modelDescription/doc/style.css");
    let style =
        fs::read_to_string(&style_path).map_err(|e| format!("{}: {e}", style_path.display()))?;
    Ok(page(m.model_identifier, &style, &body)
        .replace("<!-- VARIABLES -->", &variable_table(m))
        .replace("<!-- GUID -->", m.guid))
}
