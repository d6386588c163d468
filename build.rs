//! Reads every `modelDescription/<ModelIdentifier>.xml` and generates `$OUT_DIR/<ModelIdentifier>.rs`:
//! the value references, the variable table, a `Variables` struct with the start values and typed
//! access by value reference, the GUID (UUID v5 of the description text) and the description itself
//! with the GUID filled in, and the variables' part of a serialized FMU state. The XML is the single
//! source of truth: code and XML cannot drift.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;
use std::{env, fs};

use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};

/// The log categories the runtime implements; every description must declare exactly these.
const LOG_CATEGORIES: [&str; 6] = [
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logFmiCalls",
    "logAll",
];

/// Namespace of the GUIDs: UUID v5 of the DNS name below.
const GUID_NAMESPACE_NAME: &str = "sfjrm.fmu.models";
const GUID_PLACEHOLDER: &str = "guid=\"@GUID@\"";
/// Filled in with the crate's version (`version` in Cargo.toml, the one source of it).
const VERSION_PLACEHOLDER: &str = "version=\"@VERSION@\"";

struct Var {
    name: String,
    vr: u32,
    ty: &'static str,
    causality: String,
    variability: String,
    initial: Option<String>,
    start: Option<String>,
    min: Option<String>,
    max: Option<String>,
    nominal: Option<String>,
    /// The `derivative` attribute: the 1-based index of the variable this one is the derivative of.
    derivative: Option<usize>,
    description: String,
}

struct Description {
    model_identifier: String,
    can_interpolate_inputs: bool,
    max_output_derivative_order: i32,
    /// `<ModelExchange>` is declared (with the same modelIdentifier as `<CoSimulation>`).
    model_exchange: bool,
    number_of_event_indicators: usize,
    /// 1-based indices of `ModelStructure/Derivatives`.
    derivatives: Vec<usize>,
    categories: Vec<String>,
    vars: Vec<Var>,
}

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
    println!("cargo:rerun-if-changed={}", dir.display());
    let out = env::var("OUT_DIR").expect("OUT_DIR");
    let mut files: Vec<_> = fs::read_dir(&dir)
        .expect("modelDescription/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    files.sort();
    for path in files {
        println!("cargo:rerun-if-changed={}", path.display());
        let text = fs::read_to_string(&path).expect("readable model description");
        let desc = parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        assert_eq!(
            stem,
            desc.model_identifier,
            "{}: file name must be the modelIdentifier",
            path.display()
        );
        let code = generate(&text, &desc).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        fs::write(Path::new(&out).join(format!("{stem}.rs")), code).expect("write generated code");
    }
}

fn attr(e: &BytesStart, key: &str) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(|err| err.to_string())?;
        if a.key.as_ref() == key {
            let v = a
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|err| err.to_string())?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn parse(text: &str) -> Result<Description, String> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut desc = Description {
        model_identifier: String::new(),
        can_interpolate_inputs: false,
        max_output_derivative_order: 0,
        model_exchange: false,
        number_of_event_indicators: 0,
        derivatives: Vec::new(),
        categories: Vec::new(),
        vars: Vec::new(),
    };
    let mut me_identifier = None;
    let mut in_derivatives = false;
    let mut current: Option<Var> = None;
    loop {
        let event = reader.read_event().map_err(|e| e.to_string())?;
        let (e, closes) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) if e.name().as_ref() == "ScalarVariable" => {
                desc.vars
                    .push(current.take().ok_or("stray </ScalarVariable>")?);
                continue;
            }
            Event::End(e) if e.name().as_ref() == "Derivatives" => {
                in_derivatives = false;
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        match e.name().as_ref() {
            "fmiModelDescription" => {
                desc.number_of_event_indicators = attr(e, "numberOfEventIndicators")?
                    .map_or(Ok(0), |s| s.parse())
                    .map_err(|err| format!("numberOfEventIndicators: {err}"))?;
            }
            "Derivatives" => in_derivatives = !closes,
            "Unknown" if in_derivatives => desc.derivatives.push(
                attr(e, "index")?
                    .ok_or("a Derivatives/Unknown without index")?
                    .parse()
                    .map_err(|err| format!("Derivatives/Unknown index: {err}"))?,
            ),
            "CoSimulation" => {
                desc.model_identifier = attr(e, "modelIdentifier")?.ok_or("no modelIdentifier")?;
                desc.can_interpolate_inputs =
                    attr(e, "canInterpolateInputs")?.as_deref() == Some("true");
                desc.max_output_derivative_order = attr(e, "maxOutputDerivativeOrder")?
                    .map_or(Ok(0), |s| s.parse())
                    .map_err(|err| format!("maxOutputDerivativeOrder: {err}"))?;
            }
            "ModelExchange" => {
                desc.model_exchange = true;
                me_identifier = attr(e, "modelIdentifier")?;
            }
            "Category" => desc
                .categories
                .push(attr(e, "name")?.ok_or("Category without name")?),
            "ScalarVariable" => {
                let name = attr(e, "name")?.ok_or("ScalarVariable without name")?;
                let vr = attr(e, "valueReference")?
                    .ok_or_else(|| format!("{name}: no valueReference"))?
                    .parse()
                    .map_err(|err| format!("{name}: valueReference: {err}"))?;
                current = Some(Var {
                    vr,
                    ty: "",
                    causality: attr(e, "causality")?.unwrap_or_else(|| "local".into()),
                    variability: attr(e, "variability")?.unwrap_or_else(|| "continuous".into()),
                    initial: attr(e, "initial")?,
                    start: None,
                    min: None,
                    max: None,
                    nominal: None,
                    derivative: None,
                    description: attr(e, "description")?.unwrap_or_default(),
                    name,
                });
                if closes {
                    return Err("ScalarVariable without a type element".into());
                }
            }
            tag @ ("Real" | "Integer" | "Boolean" | "String") => {
                if let Some(v) = current.as_mut() {
                    v.ty = match tag {
                        "Real" => "Real",
                        "Integer" => "Integer",
                        "Boolean" => "Boolean",
                        _ => "String",
                    };
                    v.start = attr(e, "start")?;
                    v.min = attr(e, "min")?;
                    v.max = attr(e, "max")?;
                    v.nominal = attr(e, "nominal")?;
                    v.derivative = attr(e, "derivative")?
                        .map(|s| s.parse())
                        .transpose()
                        .map_err(|err| format!("derivative: {err}"))?;
                }
            }
            _ => {}
        }
    }
    if desc.model_identifier.is_empty() {
        return Err("no <CoSimulation> element".into());
    }
    if desc.model_exchange && me_identifier.as_deref() != Some(&desc.model_identifier) {
        return Err(format!(
            "<ModelExchange> must carry the modelIdentifier of <CoSimulation>, {} (one binary)",
            desc.model_identifier
        ));
    }
    let with_derivative = desc.vars.iter().filter(|v| v.derivative.is_some()).count();
    if with_derivative != desc.derivatives.len() {
        return Err(format!(
            "{with_derivative} variables carry a derivative attribute, but ModelStructure/Derivatives lists {}",
            desc.derivatives.len()
        ));
    }
    for &i in &desc.derivatives {
        let der = desc
            .vars
            .get(i.wrapping_sub(1))
            .ok_or_else(|| format!("Derivatives/Unknown index {i} is not a variable"))?;
        let state = der
            .derivative
            .and_then(|j| desc.vars.get(j.wrapping_sub(1)))
            .ok_or_else(|| format!("{}: no derivative attribute naming a variable", der.name))?;
        if der.ty != "Real" || state.ty != "Real" {
            return Err(format!("{}: states and derivatives must be Real", der.name));
        }
    }
    if !desc.model_exchange && !desc.derivatives.is_empty() {
        return Err("continuous states without <ModelExchange>".into());
    }
    if desc.categories != LOG_CATEGORIES {
        return Err(format!(
            "LogCategories must be exactly {LOG_CATEGORIES:?} (the runtime implements these)"
        ));
    }
    let mut seen = BTreeSet::new();
    for v in &desc.vars {
        if !seen.insert(v.vr) {
            return Err(format!("{}: valueReference {} used twice", v.name, v.vr));
        }
        if v.ty == "String" {
            return Err(format!("{}: String variables are not supported", v.name));
        }
        let needs_start = matches!(v.causality.as_str(), "parameter" | "input");
        if needs_start && v.start.is_none() {
            return Err(format!(
                "{}: parameters and inputs need a start value",
                v.name
            ));
        }
    }
    Ok(desc)
}

/// The standard's default for `initial` (FMI 2.0, section 2.2.7).
fn initial(v: &Var) -> &'static str {
    match v.initial.as_deref() {
        Some("exact") => "Exact",
        Some("approx") => "Approx",
        Some("calculated") => "Calculated",
        _ => match (v.causality.as_str(), v.variability.as_str()) {
            ("input", _) | ("independent", _) => "None",
            ("parameter", _) | (_, "constant") => "Exact",
            _ => "Calculated",
        },
    }
}

fn camel(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
        .unwrap_or_default()
        .replace("parameter", "Parameter")
}

/// The Rust identifier of a variable: its name, with a derivative's `der(x)` as `der_x`.
fn ident(name: &str) -> String {
    match name.strip_prefix("der(").and_then(|n| n.strip_suffix(')')) {
        Some(state) => format!("der_{state}"),
        None => name.to_string(),
    }
}

fn rust_type(ty: &str) -> &'static str {
    match ty {
        "Real" => "f64",
        "Integer" => "i32",
        _ => "bool",
    }
}

fn start_literal(v: &Var) -> Result<String, String> {
    let s = v.start.as_deref();
    Ok(match v.ty {
        "Real" => {
            let x: f64 = s
                .unwrap_or("0")
                .parse()
                .map_err(|e| format!("{}: {e}", v.name))?;
            format!("{x:?}")
        }
        "Integer" => {
            let x: i32 = s
                .unwrap_or("0")
                .parse()
                .map_err(|e| format!("{}: {e}", v.name))?;
            x.to_string()
        }
        _ => match s.unwrap_or("false") {
            "true" | "1" => "true".into(),
            "false" | "0" => "false".into(),
            other => return Err(format!("{}: bad Boolean start {other}", v.name)),
        },
    })
}

fn bound(v: &Option<String>, name: &str) -> Result<String, String> {
    match v {
        None => Ok("None".into()),
        Some(s) => {
            let x: f64 = s.parse().map_err(|e| format!("{name}: bound: {e}"))?;
            Ok(format!("Some({x:?})"))
        }
    }
}

fn generate(text: &str, desc: &Description) -> Result<String, String> {
    if text.matches(GUID_PLACEHOLDER).count() != 1 {
        return Err(format!(
            "the root element must carry {GUID_PLACEHOLDER} exactly once"
        ));
    }
    if text.matches(VERSION_PLACEHOLDER).count() != 1 {
        return Err(format!(
            "the root element must carry {VERSION_PLACEHOLDER} exactly once"
        ));
    }
    let text = &text.replace(
        VERSION_PLACEHOLDER,
        &format!("version=\"{}\"", env!("CARGO_PKG_VERSION")),
    );
    let ns = uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_DNS, GUID_NAMESPACE_NAME.as_bytes());
    let guid = format!("{{{}}}", uuid::Uuid::new_v5(&ns, text.as_bytes()));
    let xml = text.replace(GUID_PLACEHOLDER, &format!("guid=\"{guid}\""));

    let mut o = String::new();
    let w = &mut o;
    let _ = writeln!(
        w,
        "// Generated by build.rs from modelDescription/{}.xml.",
        desc.model_identifier
    );
    let _ = writeln!(w, "use crate::fmi::description::*;\n");
    let _ = writeln!(
        w,
        "pub const MODEL_IDENTIFIER: &str = {:?};",
        desc.model_identifier
    );
    let _ = writeln!(w, "pub const GUID: &str = {guid:?};");
    let _ = writeln!(w, "pub const MODEL_DESCRIPTION: &str = {xml:?};\n");

    let _ = writeln!(
        w,
        "/// Value references.\n#[allow(non_upper_case_globals, dead_code)]\npub mod vr {{"
    );
    for v in &desc.vars {
        let _ = writeln!(
            w,
            "    /// {}\n    pub const {}: u32 = {};",
            v.description,
            ident(&v.name),
            v.vr
        );
    }
    let _ = writeln!(w, "}}\n");

    let _ = writeln!(w, "pub static VARIABLES: &[Variable] = &[");
    for v in &desc.vars {
        let _ = writeln!(
            w,
            "    Variable {{ name: {:?}, vr: {}, ty: VarType::{}, causality: Causality::{}, \
             variability: Variability::{}, initial: Initial::{}, min: {}, max: {}, description: {:?} }},",
            v.name,
            v.vr,
            v.ty,
            camel(&v.causality),
            camel(&v.variability),
            initial(v),
            bound(&v.min, &v.name)?,
            bound(&v.max, &v.name)?,
            v.description
        );
    }
    let _ = writeln!(w, "];\n");

    let _ = writeln!(
        w,
        "fn lookup(vr: ValueRef) -> Option<usize> {{\n    match vr {{"
    );
    for (i, v) in desc.vars.iter().enumerate() {
        let _ = writeln!(w, "        {} => Some({i}),", v.vr);
    }
    let _ = writeln!(w, "        _ => None,\n    }}\n}}\n");

    // Model Exchange: the continuous states in the order of ModelStructure/Derivatives, their
    // derivatives and nominals.
    let der_vars: Vec<&Var> = desc
        .derivatives
        .iter()
        .map(|&i| &desc.vars[i - 1])
        .collect();
    let state_vars: Vec<&Var> = der_vars
        .iter()
        .map(|d| &desc.vars[d.derivative.expect("checked") - 1])
        .collect();
    let vrs = |vars: &[&Var]| {
        vars.iter()
            .map(|v| v.vr.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut nominals = Vec::new();
    for v in &state_vars {
        let x: f64 = v
            .nominal
            .as_deref()
            .unwrap_or("1")
            .parse()
            .map_err(|e| format!("{}: nominal: {e}", v.name))?;
        if !(x.is_finite() && x > 0.0) {
            return Err(format!("{}: nominal must be finite and > 0", v.name));
        }
        nominals.push(format!("{x:?}"));
    }
    let _ = writeln!(
        w,
        "/// Number of event indicators (Model Exchange).\npub const N_EVENT_INDICATORS: usize = {};\n",
        desc.number_of_event_indicators
    );
    let _ = writeln!(
        w,
        "pub static INFO: ModelInfo = ModelInfo {{ model_identifier: MODEL_IDENTIFIER, guid: GUID, \
         model_description: MODEL_DESCRIPTION, variables: VARIABLES, can_interpolate_inputs: {}, \
         max_output_derivative_order: {}, model_exchange: {}, states: &[{}], derivatives: &[{}], \
         nominals: &[{}], event_indicators: N_EVENT_INDICATORS, lookup }};\n",
        desc.can_interpolate_inputs,
        desc.max_output_derivative_order,
        desc.model_exchange,
        vrs(&state_vars),
        vrs(&der_vars),
        nominals.join(", ")
    );

    let _ = writeln!(
        w,
        "/// Every variable of the model, by name, holding its start value after `default()`.\n\
         #[allow(non_snake_case)]\n#[derive(Clone, Debug, PartialEq)]\npub struct Variables {{"
    );
    for v in &desc.vars {
        let _ = writeln!(
            w,
            "    /// {}\n    pub {}: {},",
            v.description,
            ident(&v.name),
            rust_type(v.ty)
        );
    }
    let _ = writeln!(
        w,
        "}}\n\nimpl Default for Variables {{\n    fn default() -> Self {{\n        Self {{"
    );
    for v in &desc.vars {
        let _ = writeln!(w, "            {}: {},", ident(&v.name), start_literal(v)?);
    }
    let _ = writeln!(
        w,
        "        }}\n    }}\n}}\n\nimpl VariableStore for Variables {{"
    );
    for (ty, rust, getter) in [
        ("Real", "f64", "real"),
        ("Integer", "i32", "integer"),
        ("Boolean", "bool", "boolean"),
    ] {
        let of_type: Vec<_> = desc.vars.iter().filter(|v| v.ty == ty).collect();
        for (suffix, ret, access) in [
            ("", rust.to_string(), ""),
            ("_mut", format!("&mut {rust}"), "&mut "),
        ] {
            let self_ref = if suffix.is_empty() {
                "&self"
            } else {
                "&mut self"
            };
            let _ = writeln!(
                w,
                "    fn {getter}{suffix}({self_ref}, vr: ValueRef) -> Option<{ret}> {{"
            );
            if of_type.is_empty() {
                let _ = writeln!(w, "        let _ = vr;\n        None\n    }}");
                continue;
            }
            let _ = writeln!(w, "        match vr {{");
            for v in &of_type {
                let _ = writeln!(
                    w,
                    "            {} => Some({access}self.{}),",
                    v.vr,
                    ident(&v.name)
                );
            }
            let _ = writeln!(w, "            _ => None,\n        }}\n    }}");
        }
    }
    let _ = writeln!(w, "}}\n");

    // The variables' part of a serialized FMU state: every variable in XML order, by the
    // `Writer`/`Reader` method named as its Rust type. Values are read as they are; the runtime
    // checks parameters and inputs as it checks a set value.
    let _ = writeln!(
        w,
        "impl crate::fmi::fmu_state::Persist for Variables {{\n    \
         fn save(&self, w: &mut crate::fmi::fmu_state::Writer) {{"
    );
    for v in &desc.vars {
        let _ = writeln!(w, "        w.{}(self.{});", rust_type(v.ty), ident(&v.name));
    }
    let _ = writeln!(
        w,
        "    }}\n\n    fn load(r: &mut crate::fmi::fmu_state::Reader) -> Result<Self, String> {{\n        \
         Ok(Self {{"
    );
    for v in &desc.vars {
        let _ = writeln!(
            w,
            "            {}: r.{}({:?})?,",
            ident(&v.name),
            rust_type(v.ty),
            format!("variable \"{}\"", v.name)
        );
    }
    let _ = writeln!(w, "        }})\n    }}\n}}");
    Ok(o)
}
