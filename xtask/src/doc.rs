//! `documentation/index.html`: the hand-written page `modelDescription/doc/<Model>.html` with
//! the variable table, generated from the model description, put in at `<!-- VARIABLES -->`, and
//! the shared `modelDescription/doc/style.css` at `<!-- STYLE -->`.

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

pub fn index_html(m: &ModelInfo) -> Result<String> {
    let path = root().join(format!("modelDescription/doc/{}.html", m.model_identifier));
    let page = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    for marker in ["<!-- VARIABLES -->", "<!-- STYLE -->"] {
        if !page.contains(marker) {
            return Err(format!("{}: no {marker} marker", path.display()));
        }
    }
    let style_path = root().join("modelDescription/doc/style.css");
    let style =
        fs::read_to_string(&style_path).map_err(|e| format!("{}: {e}", style_path.display()))?;
    Ok(page
        .replace("<!-- STYLE -->", &format!("<style>\n{style}</style>"))
        .replace("<!-- VARIABLES -->", &variable_table(m))
        .replace("<!-- GUID -->", m.guid))
}
