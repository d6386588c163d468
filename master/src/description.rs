//! What the master reads of a model description: the standard, the token the binary checks, the
//! co-simulation model identifier, and each variable's value reference and type.

use std::collections::HashMap;

use quick_xml::events::{BytesStart, Event};
use sfjrm_codegen::xml::attribute;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

/// The types a start value can be set as (FMI 3.0's Float64 and Int32 are FMI 2.0's Real and Integer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    /// A type the master does not set (String, Enumeration, the other FMI 3.0 types, Clock).
    Other,
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub value_reference: u32,
    pub var_type: VarType,
}

#[derive(Clone, Debug)]
pub struct Description {
    pub standard: Standard,
    /// fmi2 `guid` or fmi3 `instantiationToken`.
    pub token: String,
    /// The `modelIdentifier` of `<CoSimulation>`.
    pub model_identifier: String,
    pub variables: HashMap<String, Variable>,
}

fn required(e: &BytesStart, key: &str, line: usize) -> Result<String, String> {
    attribute(e, key)?.ok_or_else(|| {
        let element = e.name().as_ref().to_string();
        format!("line {line}: <{element}> has no {key}")
    })
}

fn fmi3_type(element: &str) -> Option<VarType> {
    Some(match element {
        "Float64" => VarType::Real,
        "Int32" => VarType::Integer,
        "Boolean" => VarType::Boolean,
        "Float32" | "Int8" | "UInt8" | "Int16" | "UInt16" | "UInt32" | "Int64" | "UInt64"
        | "String" | "Binary" | "Enumeration" | "Clock" => VarType::Other,
        _ => return None,
    })
}

fn fmi2_type(element: &str) -> Option<VarType> {
    Some(match element {
        "Real" => VarType::Real,
        "Integer" => VarType::Integer,
        "Boolean" => VarType::Boolean,
        "String" | "Enumeration" => VarType::Other,
        _ => return None,
    })
}

impl Description {
    /// Parse the text of a modelDescription.xml; an error names the line.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut reader = quick_xml::Reader::from_str(text);
        let line_of = |offset: u64| {
            text[..(offset as usize).min(text.len())]
                .matches('\n')
                .count()
                + 1
        };
        let mut standard = None;
        let mut token = String::new();
        let mut model_identifier = None;
        let mut variables = HashMap::new();
        // FMI 2.0: the ScalarVariable being read (name, value reference) until its type element.
        let mut scalar: Option<(String, u32)> = None;
        let mut in_model_variables = false;
        loop {
            let position = reader.buffer_position();
            let event = reader
                .read_event()
                .map_err(|e| format!("line {}: {e}", line_of(position)))?;
            let line = line_of(position);
            let e = match event {
                Event::Start(e) | Event::Empty(e) => e,
                Event::End(e) => {
                    if e.name().as_ref() == "ModelVariables" {
                        in_model_variables = false;
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let name = e.name();
            let element = name.as_ref();
            match element {
                "fmiModelDescription" => {
                    let version = required(&e, "fmiVersion", line)?;
                    standard = Some(if version.starts_with("3.") {
                        token = required(&e, "instantiationToken", line)?;
                        Standard::Fmi3
                    } else if version == "2.0" {
                        token = required(&e, "guid", line)?;
                        Standard::Fmi2
                    } else {
                        return Err(format!(
                            "line {line}: fmiVersion {version:?} is neither 2.0 nor 3.x"
                        ));
                    });
                }
                "CoSimulation" => model_identifier = Some(required(&e, "modelIdentifier", line)?),
                "ModelVariables" => in_model_variables = true,
                _ if !in_model_variables => {}
                "ScalarVariable" => {
                    let vr = required(&e, "valueReference", line)?;
                    let vr = vr.parse().map_err(|_| {
                        format!("line {line}: valueReference {vr:?} is not a number")
                    })?;
                    scalar = Some((required(&e, "name", line)?, vr));
                }
                _ => {
                    let fmi3 = standard == Some(Standard::Fmi3);
                    let kind = if fmi3 {
                        fmi3_type(element)
                    } else {
                        fmi2_type(element)
                    };
                    let Some(var_type) = kind else { continue };
                    let (var_name, value_reference) = if fmi3 {
                        let vr = required(&e, "valueReference", line)?;
                        let vr = vr.parse().map_err(|_| {
                            format!("line {line}: valueReference {vr:?} is not a number")
                        })?;
                        (required(&e, "name", line)?, vr)
                    } else {
                        match scalar.take() {
                            Some(s) => s,
                            None => continue,
                        }
                    };
                    variables.insert(
                        var_name,
                        Variable {
                            value_reference,
                            var_type,
                        },
                    );
                }
            }
        }
        let standard = standard.ok_or("no <fmiModelDescription> element")?;
        let model_identifier = model_identifier
            .ok_or("no <CoSimulation> element: this master runs Co-Simulation archives only")?;
        Ok(Description {
            standard,
            token,
            model_identifier,
            variables,
        })
    }

    /// The variable called `name`, or an error listing what the description has.
    pub fn variable(&self, name: &str) -> Result<&Variable, String> {
        self.variables.get(name).ok_or_else(|| {
            let mut known: Vec<&str> = self.variables.keys().map(String::as_str).collect();
            known.sort_unstable();
            format!(
                "{} has no variable {name:?} (it has {})",
                self.model_identifier,
                known.join(", ")
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_both_standards() {
        let fmi2 = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{g}">
  <CoSimulation modelIdentifier="m"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="3" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="n" valueReference="4" causality="parameter"><Integer start="1"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let d = Description::parse(fmi2).unwrap();
        assert_eq!(
            (d.standard, d.token.as_str(), d.model_identifier.as_str()),
            (Standard::Fmi2, "{g}", "m")
        );
        assert_eq!(d.variable("x").unwrap().value_reference, 3);
        assert_eq!(d.variable("n").unwrap().var_type, VarType::Integer);
        let fmi3 = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
  <CoSimulation modelIdentifier="m3"/>
  <UnitDefinitions><Unit name="rad"/></UnitDefinitions>
  <ModelVariables><Float64 name="x" valueReference="7" unit="rad"/><Boolean name="b" valueReference="8"/></ModelVariables>
</fmiModelDescription>"#;
        let d = Description::parse(fmi3).unwrap();
        assert_eq!((d.standard, d.token.as_str()), (Standard::Fmi3, "t"));
        assert_eq!(d.variable("x").unwrap().value_reference, 7);
        assert_eq!(d.variable("b").unwrap().var_type, VarType::Boolean);
        assert!(
            d.variable("y")
                .unwrap_err()
                .contains("has no variable \"y\" (it has b, x)")
        );
    }

    #[test]
    fn errors_name_the_line() {
        let text = "<fmiModelDescription fmiVersion=\"2.0\" guid=\"g\">\n<CoSimulation/>\n</fmiModelDescription>";
        assert_eq!(
            Description::parse(text).unwrap_err(),
            "line 2: <CoSimulation> has no modelIdentifier"
        );
        let me_only = "<fmiModelDescription fmiVersion=\"2.0\" guid=\"g\"><ModelExchange modelIdentifier=\"m\"/></fmiModelDescription>";
        assert!(
            Description::parse(me_only)
                .unwrap_err()
                .contains("Co-Simulation archives only")
        );
        assert!(
            Description::parse("<fmiModelDescription fmiVersion=\"1.0\" guid=\"g\"/>")
                .unwrap_err()
                .contains("1.0")
        );
        assert!(
            Description::parse("<a><b></a>")
                .unwrap_err()
                .starts_with("line 1:")
        );
    }
}
