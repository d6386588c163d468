//! The FMI 2.0 description read into what the generators need, and refused where the runtime cannot
//! serve it (each refusal names the line of the element concerned).

use std::collections::BTreeSet;

use quick_xml::events::{BytesStart, Event};

use crate::error::{Error, line_of};
use crate::xml::{attribute, attributes};

/// The log categories the runtime implements; every description must declare exactly these.
pub const LOG_CATEGORIES: [&str; 6] = [
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logFmiCalls",
    "logAll",
];

/// One `ScalarVariable`.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    /// `Real`, `Integer`, `Boolean` (or `String`, which is refused).
    pub ty: &'static str,
    pub causality: String,
    pub variability: String,
    pub initial: Option<String>,
    pub start: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
    pub nominal: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    /// The `derivative` attribute: the 1-based index of the variable this one is the derivative of.
    pub derivative: Option<usize>,
    pub description: String,
    /// The line of its `<ScalarVariable>`.
    pub line: usize,
}

/// A `ModelStructure` entry: its list, its 1-based index and its dependencies (1-based indices).
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub section: String,
    pub index: usize,
    pub dependencies: Option<Vec<usize>>,
}

/// The parts of a description the generators use.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Description {
    pub model_identifier: String,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: i32,
    /// `<ModelExchange>` is declared (with the same modelIdentifier as `<CoSimulation>`).
    pub model_exchange: bool,
    pub number_of_event_indicators: usize,
    /// 1-based indices of `ModelStructure/Derivatives`.
    pub derivatives: Vec<usize>,
    pub categories: Vec<String>,
    pub vars: Vec<Var>,
    /// The attributes of the root, `<ModelExchange>` and `<CoSimulation>` elements, in order.
    pub root_attrs: Vec<(String, String)>,
    pub me_attrs: Vec<(String, String)>,
    pub cs_attrs: Vec<(String, String)>,
    pub structure: Vec<Unknown>,
}

/// Reads and checks an FMI 2.0 description.
pub fn parse(text: &str) -> Result<Description, Error> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut p = Parser::default();
    loop {
        let pos = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            Error::at(
                line_of(text, reader.error_position() as usize),
                e.to_string(),
            )
        })?;
        let line = line_of(text, pos);
        let done = match &event {
            Event::Start(e) => p.element(e, false, line),
            Event::Empty(e) => p.element(e, true, line),
            Event::End(e) => p.end(e.name().as_ref()),
            Event::Eof => break,
            _ => Ok(()),
        };
        done.map_err(|message| Error::at(line, message))?;
    }
    p.finish()
}

#[derive(Default)]
struct Parser {
    desc: Description,
    section: Option<String>,
    me_identifier: Option<String>,
    me_line: usize,
    categories_line: usize,
    current: Option<Var>,
}

impl Parser {
    fn end(&mut self, name: &str) -> Result<(), String> {
        match name {
            "ScalarVariable" => {
                let v = self.current.take().ok_or("stray </ScalarVariable>")?;
                self.desc.vars.push(v);
            }
            "Derivatives" | "Outputs" | "InitialUnknowns" => self.section = None,
            _ => {}
        }
        Ok(())
    }

    fn element(&mut self, e: &BytesStart, closes: bool, line: usize) -> Result<(), String> {
        let desc = &mut self.desc;
        match e.name().as_ref() {
            "fmiModelDescription" => {
                desc.root_attrs = attributes(e)?;
                desc.number_of_event_indicators = attribute(e, "numberOfEventIndicators")?
                    .map_or(Ok(0), |s| s.parse())
                    .map_err(|err| format!("numberOfEventIndicators: {err}"))?;
            }
            tag @ ("Derivatives" | "Outputs" | "InitialUnknowns") => {
                self.section = (!closes).then(|| tag.to_string());
            }
            "Unknown" => {
                let index: usize = attribute(e, "index")?
                    .ok_or("a ModelStructure Unknown without index")?
                    .parse()
                    .map_err(|err| format!("Unknown index: {err}"))?;
                let dependencies = attribute(e, "dependencies")?
                    .map(|d| {
                        d.split_whitespace()
                            .map(|i| i.parse::<usize>())
                            .collect::<Result<Vec<_>, _>>()
                    })
                    .transpose()
                    .map_err(|err| format!("Unknown dependencies: {err}"))?;
                let section = self
                    .section
                    .clone()
                    .ok_or("an Unknown outside a ModelStructure list")?;
                if section == "Derivatives" {
                    desc.derivatives.push(index);
                }
                desc.structure.push(Unknown {
                    section,
                    index,
                    dependencies,
                });
            }
            "CoSimulation" => {
                desc.cs_attrs = attributes(e)?;
                desc.model_identifier =
                    attribute(e, "modelIdentifier")?.ok_or("no modelIdentifier")?;
                desc.can_interpolate_inputs =
                    attribute(e, "canInterpolateInputs")?.as_deref() == Some("true");
                desc.max_output_derivative_order = attribute(e, "maxOutputDerivativeOrder")?
                    .map_or(Ok(0), |s| s.parse())
                    .map_err(|err| format!("maxOutputDerivativeOrder: {err}"))?;
            }
            "ModelExchange" => {
                desc.me_attrs = attributes(e)?;
                desc.model_exchange = true;
                self.me_identifier = attribute(e, "modelIdentifier")?;
                self.me_line = line;
            }
            "LogCategories" => self.categories_line = line,
            "Category" => desc
                .categories
                .push(attribute(e, "name")?.ok_or("Category without name")?),
            "ScalarVariable" => {
                if self.current.is_some() {
                    return Err("a ScalarVariable inside another".into());
                }
                let name = attribute(e, "name")?.ok_or("ScalarVariable without name")?;
                let vr = attribute(e, "valueReference")?
                    .ok_or_else(|| format!("{name}: no valueReference"))?
                    .parse()
                    .map_err(|err| format!("{name}: valueReference: {err}"))?;
                if closes {
                    return Err("ScalarVariable without a type element".into());
                }
                self.current = Some(Var {
                    vr,
                    ty: "",
                    causality: attribute(e, "causality")?.unwrap_or_else(|| "local".into()),
                    variability: attribute(e, "variability")?
                        .unwrap_or_else(|| "continuous".into()),
                    initial: attribute(e, "initial")?,
                    start: None,
                    min: None,
                    max: None,
                    nominal: None,
                    unit: None,
                    display_unit: None,
                    derivative: None,
                    description: attribute(e, "description")?.unwrap_or_default(),
                    name,
                    line,
                });
            }
            tag @ ("Real" | "Integer" | "Boolean" | "String") => {
                if let Some(v) = self.current.as_mut() {
                    v.ty = match tag {
                        "Real" => "Real",
                        "Integer" => "Integer",
                        "Boolean" => "Boolean",
                        _ => "String",
                    };
                    v.start = attribute(e, "start")?;
                    v.min = attribute(e, "min")?;
                    v.max = attribute(e, "max")?;
                    v.nominal = attribute(e, "nominal")?;
                    v.unit = attribute(e, "unit")?;
                    v.display_unit = attribute(e, "displayUnit")?;
                    v.derivative = attribute(e, "derivative")?
                        .map(|s| s.parse())
                        .transpose()
                        .map_err(|err| format!("derivative: {err}"))?;
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The checks that need the whole description.
    fn finish(self) -> Result<Description, Error> {
        let desc = self.desc;
        if desc.model_identifier.is_empty() {
            return Err(Error::whole("no <CoSimulation> element"));
        }
        if desc.model_exchange && self.me_identifier.as_deref() != Some(&desc.model_identifier) {
            return Err(Error::at(
                self.me_line,
                format!(
                    "<ModelExchange> must carry the modelIdentifier of <CoSimulation>, {} (one binary)",
                    desc.model_identifier
                ),
            ));
        }
        let with_derivative = desc.vars.iter().filter(|v| v.derivative.is_some()).count();
        if with_derivative != desc.derivatives.len() {
            return Err(Error::whole(format!(
                "{with_derivative} variables carry a derivative attribute, but ModelStructure/Derivatives lists {}",
                desc.derivatives.len()
            )));
        }
        for &i in &desc.derivatives {
            let der = desc.vars.get(i.wrapping_sub(1)).ok_or_else(|| {
                Error::whole(format!("Derivatives/Unknown index {i} is not a variable"))
            })?;
            let state = der
                .derivative
                .and_then(|j| desc.vars.get(j.wrapping_sub(1)))
                .ok_or_else(|| {
                    Error::at(
                        der.line,
                        format!("{}: no derivative attribute naming a variable", der.name),
                    )
                })?;
            if der.ty != "Real" || state.ty != "Real" {
                return Err(Error::at(
                    der.line,
                    format!("{}: states and derivatives must be Real", der.name),
                ));
            }
        }
        if !desc.model_exchange && !desc.derivatives.is_empty() {
            return Err(Error::whole("continuous states without <ModelExchange>"));
        }
        if desc.categories != LOG_CATEGORIES {
            return Err(Error {
                line: (self.categories_line > 0).then_some(self.categories_line),
                message: format!(
                    "LogCategories must be exactly {LOG_CATEGORIES:?} (the runtime implements these)"
                ),
            });
        }
        let mut seen = BTreeSet::new();
        for v in &desc.vars {
            let here = |message: String| Err(Error::at(v.line, message));
            if !seen.insert(v.vr) {
                return here(format!("{}: valueReference {} used twice", v.name, v.vr));
            }
            if v.ty == "String" {
                return here(format!("{}: String variables are not supported", v.name));
            }
            if v.ty.is_empty() {
                return here(format!("{}: no type element", v.name));
            }
            let needs_start = matches!(v.causality.as_str(), "parameter" | "input");
            if needs_start && v.start.is_none() {
                return here(format!(
                    "{}: parameters and inputs need a start value",
                    v.name
                ));
            }
        }
        Ok(desc)
    }
}
