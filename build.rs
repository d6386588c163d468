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
    unit: Option<String>,
    display_unit: Option<String>,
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
    /// The attributes of the root, `<ModelExchange>` and `<CoSimulation>` elements, in order.
    root_attrs: Vec<(String, String)>,
    me_attrs: Vec<(String, String)>,
    cs_attrs: Vec<(String, String)>,
    /// `ModelStructure`: (section, 1-based index, dependencies as 1-based indices).
    structure: Vec<(String, usize, Option<Vec<usize>>)>,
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

/// Every attribute of an element, in document order.
fn attrs(e: &BytesStart) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| err.to_string())?;
        let v = a
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|err| err.to_string())?;
        out.push((a.key.as_ref().to_string(), v.into_owned()));
    }
    Ok(out)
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
        root_attrs: Vec::new(),
        me_attrs: Vec::new(),
        cs_attrs: Vec::new(),
        structure: Vec::new(),
    };
    let mut section: Option<String> = None;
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
                section = None;
                continue;
            }
            Event::End(e)
                if e.name().as_ref() == "Outputs" || e.name().as_ref() == "InitialUnknowns" =>
            {
                section = None;
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        match e.name().as_ref() {
            "fmiModelDescription" => {
                desc.root_attrs = attrs(e)?;
                desc.number_of_event_indicators = attr(e, "numberOfEventIndicators")?
                    .map_or(Ok(0), |s| s.parse())
                    .map_err(|err| format!("numberOfEventIndicators: {err}"))?;
            }
            "Derivatives" => {
                in_derivatives = !closes;
                section = (!closes).then(|| "Derivatives".to_string());
            }
            tag @ ("Outputs" | "InitialUnknowns") => {
                section = (!closes).then(|| tag.to_string());
            }
            "Unknown" => {
                let index: usize = attr(e, "index")?
                    .ok_or("a ModelStructure Unknown without index")?
                    .parse()
                    .map_err(|err| format!("Unknown index: {err}"))?;
                let dependencies = attr(e, "dependencies")?
                    .map(|d| {
                        d.split_whitespace()
                            .map(|i| i.parse::<usize>())
                            .collect::<Result<Vec<_>, _>>()
                    })
                    .transpose()
                    .map_err(|err| format!("Unknown dependencies: {err}"))?;
                if in_derivatives {
                    desc.derivatives.push(index);
                }
                let section = section
                    .clone()
                    .ok_or("an Unknown outside a ModelStructure list")?;
                desc.structure.push((section, index, dependencies));
            }
            "CoSimulation" => {
                desc.cs_attrs = attrs(e)?;
                desc.model_identifier = attr(e, "modelIdentifier")?.ok_or("no modelIdentifier")?;
                desc.can_interpolate_inputs =
                    attr(e, "canInterpolateInputs")?.as_deref() == Some("true");
                desc.max_output_derivative_order = attr(e, "maxOutputDerivativeOrder")?
                    .map_or(Ok(0), |s| s.parse())
                    .map_err(|err| format!("maxOutputDerivativeOrder: {err}"))?;
            }
            "ModelExchange" => {
                desc.me_attrs = attrs(e)?;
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
                    unit: None,
                    display_unit: None,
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
                    v.unit = attr(e, "unit")?;
                    v.display_unit = attr(e, "displayUnit")?;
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
    let fmi3 = fmi3(text, desc)?;
    let _ = writeln!(
        w,
        "/// FMI 3.0: the instantiation token (UUID v5 of the generated FMI 3.0 description).\n\
         pub const INSTANTIATION_TOKEN: &str = {:?};",
        fmi3.token
    );
    let _ = writeln!(
        w,
        "/// FMI 3.0: the model description generated from the FMI 2.0 one.\n\
         pub const MODEL_DESCRIPTION_FMI3: &str = {:?};\n",
        fmi3.xml
    );
    let _ = writeln!(
        w,
        "/// FMI 3.0: the variables its description adds (time, then the event indicators).\n\
         pub static FMI3_VARIABLES: &[Variable] = &["
    );
    for (name, vr, causality, description) in &fmi3.extra {
        let (causality, initial) = match *causality {
            "independent" => ("Independent", "None"),
            _ => ("Local", "Calculated"),
        };
        let _ = writeln!(
            w,
            "    Variable {{ name: {name:?}, vr: {vr}, ty: VarType::Real, causality: Causality::{causality}, \
             variability: Variability::Continuous, initial: Initial::{initial}, min: None, max: None, \
             description: {description:?} }},"
        );
    }
    let _ = writeln!(w, "];\n");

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
         nominals: &[{}], event_indicators: N_EVENT_INDICATORS, lookup, \
         instantiation_token: INSTANTIATION_TOKEN, model_description_fmi3: MODEL_DESCRIPTION_FMI3, \
         fmi3_variables: FMI3_VARIABLES }};\n",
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

/// FMI 3.0 needs variables the FMI 2.0 description does not have: the independent variable and one
/// local variable per event indicator (FMI 3.0 `ModelStructure/EventIndicator` names a variable).
/// They take value references from here on; the FMI 2.0 descriptions stay below it.
const FMI3_TIME_VR: u32 = 1000;
const TOKEN_PLACEHOLDER: &str = "instantiationToken=\"@TOKEN@\"";

/// An attribute value in XML.
fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn write_attrs(w: &mut String, attrs: &[(String, String)], indent: &str) {
    for (k, v) in attrs {
        let _ = write!(w, "\n{indent}{k}=\"{}\"", xml_escape(v));
    }
}

/// The element `<name ...>...</name>` (or `<name .../>`) of the FMI 2.0 text, as it is written.
fn raw_element<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    let start = text.find(&format!("<{name}"))?;
    let rest = &text[start..];
    let end = match rest.find(&format!("</{name}>")) {
        Some(i) => i + name.len() + 3,
        None => rest.find("/>")? + 2,
    };
    Some(&rest[..end])
}

/// The attributes of an interface element in FMI 3.0 form: renamed where FMI 3.0 renamed them,
/// dropped where it has no such attribute, `extra` appended.
fn fmi3_interface_attrs(
    attrs: &[(String, String)],
    extra: &[(&str, &str)],
) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for (k, v) in attrs {
        let (name, value) = match k.as_str() {
            "modelIdentifier"
            | "needsExecutionTool"
            | "canBeInstantiatedOnlyOncePerProcess"
            | "canHandleVariableCommunicationStepSize"
            | "maxOutputDerivativeOrder" => (k.as_str(), v.clone()),
            "canGetAndSetFMUstate" => ("canGetAndSetFMUState", v.clone()),
            "canSerializeFMUstate" => ("canSerializeFMUState", v.clone()),
            "providesDirectionalDerivative" => ("providesDirectionalDerivatives", v.clone()),
            "completedIntegratorStepNotNeeded" => (
                "needsCompletedIntegratorStep",
                if v == "true" { "false" } else { "true" }.to_string(),
            ),
            // No counterpart in FMI 3.0: memory callbacks and asynchronous steps are gone, input
            // interpolation is intermediate update (not provided).
            "canNotUseMemoryManagementFunctions"
            | "canRunAsynchronuously"
            | "canInterpolateInputs" => continue,
            other => return Err(format!("no FMI 3.0 form known for the attribute {other}")),
        };
        out.push((name.to_string(), value));
    }
    out.extend(extra.iter().map(|(k, v)| (k.to_string(), v.to_string())));
    Ok(out)
}

/// The FMI 3.0 model description generated from the FMI 2.0 one (which stays the source of
/// truth), its instantiation token (a UUID v5 of the generated text, as the GUID is of the FMI 2.0
/// text) and the variables it adds.
struct Fmi3 {
    token: String,
    xml: String,
    /// (name, value reference, causality, description) of the added variables.
    extra: Vec<(String, u32, &'static str, String)>,
}

fn fmi3(text: &str, desc: &Description) -> Result<Fmi3, String> {
    let version = env!("CARGO_PKG_VERSION");
    if let Some(v) = desc.vars.iter().find(|v| v.vr >= FMI3_TIME_VR) {
        return Err(format!(
            "{}: value references from {FMI3_TIME_VR} on are the FMI 3.0 description's",
            v.name
        ));
    }
    let mut extra = vec![(
        "time".to_string(),
        FMI3_TIME_VR,
        "independent",
        "Simulation time".to_string(),
    )];
    for k in 1..=desc.number_of_event_indicators {
        extra.push((
            format!("event_indicator_{k}"),
            FMI3_TIME_VR + k as u32,
            "local",
            format!(
                "Event indicator {k} of {} (element {} of fmi3GetEventIndicators); the model's documentation says where it changes sign",
                desc.model_identifier,
                k - 1
            ),
        ));
    }
    for (name, ..) in &extra {
        if desc.vars.iter().any(|v| &v.name == name) {
            return Err(format!(
                "{name}: the FMI 3.0 description adds a variable of this name"
            ));
        }
    }
    let vr_of = |index: usize| -> Result<u32, String> {
        desc.vars
            .get(index.wrapping_sub(1))
            .map(|v| v.vr)
            .ok_or_else(|| format!("index {index} is not a variable"))
    };

    let mut w = String::new();
    let _ = writeln!(w, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        w,
        "<!-- Generated by build.rs from modelDescription/{}.xml (FMI 2.0, the source of truth). -->",
        desc.model_identifier
    );
    let mut root = vec![("fmiVersion".to_string(), "3.0".to_string())];
    for (k, v) in &desc.root_attrs {
        match k.as_str() {
            "fmiVersion" | "guid" | "numberOfEventIndicators" => {}
            "version" => root.push((k.clone(), version.to_string())),
            _ => root.push((k.clone(), v.clone())),
        }
        if k == "modelName" {
            root.push(("instantiationToken".into(), "@TOKEN@".into()));
        }
    }
    w.push_str("<fmiModelDescription");
    write_attrs(&mut w, &root, "  ");
    w.push_str(">\n\n");
    if desc.model_exchange {
        w.push_str("  <ModelExchange");
        write_attrs(&mut w, &fmi3_interface_attrs(&desc.me_attrs, &[])?, "    ");
        w.push_str("/>\n\n");
    }
    w.push_str("  <CoSimulation");
    let cs_extra = [
        ("providesIntermediateUpdate", "false"),
        ("hasEventMode", "false"),
    ];
    write_attrs(
        &mut w,
        &fmi3_interface_attrs(&desc.cs_attrs, &cs_extra)?,
        "    ",
    );
    w.push_str("/>\n\n");
    for name in ["UnitDefinitions", "LogCategories", "DefaultExperiment"] {
        if let Some(raw) = raw_element(text, name) {
            let _ = writeln!(w, "  {raw}\n");
        }
    }
    w.push_str("  <ModelVariables>\n");
    let time = &extra[0];
    let _ = writeln!(
        w,
        "    <Float64 name=\"{}\" valueReference=\"{}\" causality=\"independent\" variability=\"continuous\" description=\"{}\"/>",
        time.0,
        time.1,
        xml_escape(&time.3)
    );
    for v in &desc.vars {
        let tag = match v.ty {
            "Real" => "Float64",
            "Integer" => "Int32",
            _ => "Boolean",
        };
        let mut a: Vec<(String, String)> = vec![
            ("name".into(), v.name.clone()),
            ("valueReference".into(), v.vr.to_string()),
            ("causality".into(), v.causality.clone()),
            ("variability".into(), v.variability.clone()),
        ];
        let opt = |a: &mut Vec<(String, String)>, k: &str, v: &Option<String>| {
            if let Some(v) = v {
                a.push((k.to_string(), v.clone()));
            }
        };
        opt(&mut a, "initial", &v.initial);
        opt(&mut a, "unit", &v.unit);
        opt(&mut a, "displayUnit", &v.display_unit);
        opt(&mut a, "start", &v.start);
        opt(&mut a, "min", &v.min);
        opt(&mut a, "max", &v.max);
        opt(&mut a, "nominal", &v.nominal);
        if let Some(i) = v.derivative {
            a.push(("derivative".into(), vr_of(i)?.to_string()));
        }
        if !v.description.is_empty() {
            a.push(("description".into(), v.description.clone()));
        }
        let _ = write!(w, "    <{tag}");
        for (k, x) in &a {
            let _ = write!(w, " {k}=\"{}\"", xml_escape(x));
        }
        w.push_str("/>\n");
    }
    for (name, vr, _, description) in &extra[1..] {
        let _ = writeln!(
            w,
            "    <Float64 name=\"{name}\" valueReference=\"{vr}\" causality=\"local\" variability=\"continuous\" initial=\"calculated\" description=\"{}\"/>",
            xml_escape(description)
        );
    }
    w.push_str("  </ModelVariables>\n\n  <ModelStructure>\n");
    for wanted in ["Outputs", "Derivatives", "InitialUnknowns"] {
        let tag = match wanted {
            "Outputs" => "Output",
            "Derivatives" => "ContinuousStateDerivative",
            _ => "InitialUnknown",
        };
        for (section, index, deps) in desc.structure.iter().filter(|s| s.0 == wanted) {
            let _ = section;
            let _ = write!(w, "    <{tag} valueReference=\"{}\"", vr_of(*index)?);
            if let Some(deps) = deps {
                let vrs = deps
                    .iter()
                    .map(|&i| vr_of(i).map(|vr| vr.to_string()))
                    .collect::<Result<Vec<_>, _>>()?;
                let _ = write!(w, " dependencies=\"{}\"", vrs.join(" "));
            }
            w.push_str("/>\n");
        }
    }
    for (_, vr, ..) in &extra[1..] {
        let _ = writeln!(w, "    <EventIndicator valueReference=\"{vr}\"/>");
    }
    w.push_str("  </ModelStructure>\n</fmiModelDescription>\n");

    let ns = uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_DNS, GUID_NAMESPACE_NAME.as_bytes());
    if w.matches(TOKEN_PLACEHOLDER).count() != 1 {
        return Err("the FMI 3.0 description must carry its token placeholder once".into());
    }
    let token = format!("{{{}}}", uuid::Uuid::new_v5(&ns, w.as_bytes()));
    let xml = w.replace(
        TOKEN_PLACEHOLDER,
        &format!("instantiationToken=\"{token}\""),
    );
    Ok(Fmi3 { token, xml, extra })
}
