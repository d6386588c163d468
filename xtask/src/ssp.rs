//! The SSP archives: `dist/SfjrmClosedLoop.ssp`, the paper's closed loop (plant and controller),
//! and `dist/SfjrmClosedLoopEncoder.ssp`, the same loop measured through the encoder (plant
//! `theta1` -> sensor `theta`, sensor `theta_measured` -> controller `y`). Each is an SSP 1.0
//! archive, `SystemStructure.ssd` at the root and its FMUs under `resources/`.
//!
//! The SSD is generated from the model descriptions, so no variable is named twice: every parameter
//! of every component is bound, inline, at its start value (the FMUs' start values are the paper's
//! default scenario: output feedback, eps = 0.01, clamp +-10 N.m, x(0) = (0.1, 0, 0, 0), observer
//! from 0; the encoder's are an exact reading every 1 ms); connector types and units, and the unit
//! definitions, come from the same XML. The only names written here are the components and the
//! connections of output feedback.
//!
//! The XML uses the prefixes `ssd`, `ssc`, `ssv` for the SSP namespaces: libcosim's parser
//! (boost property_tree) matches element names with these prefixes literally.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};
use sfjrm::fmi::ModelInfo;

use crate::Result;

/// (start element, start connector, end element, end connector).
type Connection = (&'static str, &'static str, &'static str, &'static str);

/// One connected system and the archive it is packed in.
pub struct System {
    pub file_name: &'static str,
    /// The SSD's `name`.
    name: &'static str,
    description: &'static str,
    /// (component name, model identifier).
    components: &'static [(&'static str, &'static str)],
    connections: &'static [Connection],
}

/// Output feedback, y = theta1.
pub const CLOSED_LOOP: System = System {
    file_name: "SfjrmClosedLoop.ssp",
    name: "SfjrmClosedLoop",
    description: "Output-feedback sliding-mode control with a high-gain observer of a single-link \
                  flexible-joint robot (Ullah et al., Sensors 2021, 21, 3252), the paper's default case: every \
                  parameter bound at the FMUs' start values",
    components: &[
        ("plant", "FlexibleJointPlant"),
        ("controller", "SmcHgoController"),
    ],
    connections: &[
        ("plant", "theta1", "controller", "y"),
        ("controller", "u", "plant", "tau"),
    ],
};

/// Output feedback through the encoder: y = theta_measured.
pub const CLOSED_LOOP_ENCODER: System = System {
    file_name: "SfjrmClosedLoopEncoder.ssp",
    name: "SfjrmClosedLoopEncoder",
    description: "The paper's default output-feedback loop (Ullah et al., Sensors 2021, 21, 3252) with \
                  the link angle measured by an encoder (sampled, quantized, noisy): every parameter bound \
                  at the FMUs' start values",
    components: &[
        ("plant", "FlexibleJointPlant"),
        ("sensor", "EncoderSensor"),
        ("controller", "SmcHgoController"),
    ],
    connections: &[
        ("plant", "theta1", "sensor", "theta"),
        ("sensor", "theta_measured", "controller", "y"),
        ("controller", "u", "plant", "tau"),
    ],
};

/// Every archive `cargo xtask dist` writes.
pub const SYSTEMS: [&System; 2] = [&CLOSED_LOOP, &CLOSED_LOOP_ENCODER];

const STOP_TIME: &str = "10";
/// The communication step the README recommends for eps = 0.01 (h <= 1e-4 s); read by libcosim
/// from its annotation.
const STEP_SIZE: &str = "0.0001";

/// A `ScalarVariable` as the SSD needs it.
struct Var {
    name: String,
    ty: String,
    causality: String,
    unit: Option<String>,
    start: Option<String>,
}

struct Description {
    /// name -> attributes of `BaseUnit` (kg, m, s, ...), from `UnitDefinitions`.
    units: BTreeMap<String, Vec<(String, String)>>,
    vars: Vec<Var>,
}

fn attributes(e: &BytesStart) -> Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| err.to_string())?;
        let key = a.key.as_ref().to_string();
        let value = a
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|err| err.to_string())?
            .into_owned();
        out.push((key, value));
    }
    Ok(out)
}

fn get(attrs: &[(String, String)], key: &str) -> Option<String> {
    attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
}

fn parse(text: &str) -> Result<Description> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut desc = Description {
        units: BTreeMap::new(),
        vars: Vec::new(),
    };
    let mut unit: Option<String> = None;
    loop {
        let event = reader.read_event().map_err(|e| e.to_string())?;
        let e = match &event {
            Event::Start(e) | Event::Empty(e) => e,
            Event::Eof => break,
            _ => continue,
        };
        let attrs = attributes(e)?;
        match e.name().as_ref() {
            "Unit" => unit = get(&attrs, "name"),
            "BaseUnit" => {
                let name = unit.take().ok_or("BaseUnit outside a Unit")?;
                desc.units.insert(name, attrs);
            }
            "ScalarVariable" => desc.vars.push(Var {
                name: get(&attrs, "name").ok_or("ScalarVariable without name")?,
                ty: String::new(),
                causality: get(&attrs, "causality").unwrap_or_else(|| "local".into()),
                unit: None,
                start: None,
            }),
            tag @ ("Real" | "Integer" | "Boolean" | "String") => {
                let v = desc
                    .vars
                    .last_mut()
                    .ok_or("type element outside a variable")?;
                v.ty = tag.to_string();
                v.unit = get(&attrs, "unit");
                v.start = get(&attrs, "start");
            }
            _ => {}
        }
    }
    Ok(desc)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `unit="..."` or nothing.
/// The connectors and the parameter binding of one component.
fn component(
    out: &mut String,
    name: &str,
    identifier: &str,
    desc: &Description,
    connections: &[Connection],
    used_units: &mut BTreeMap<String, Vec<(String, String)>>,
) -> Result {
    let connected = |v: &Var| {
        connections
            .iter()
            .any(|&(se, sc, ee, ec)| (se == name && sc == v.name) || (ee == name && ec == v.name))
    };
    let parameters: Vec<&Var> = desc
        .vars
        .iter()
        .filter(|v| v.causality == "parameter")
        .collect();
    let connectors: Vec<&Var> = desc.vars.iter().filter(|v| connected(v)).collect();
    for &(se, sc, ee, ec) in connections {
        for (element, connector) in [(se, sc), (ee, ec)] {
            if element == name && !connectors.iter().any(|v| v.name == connector) {
                return Err(format!("{identifier} has no variable {connector}"));
            }
        }
    }
    let _ = writeln!(
        out,
        "      <ssd:Component name=\"{name}\" type=\"application/x-fmu-sharedlibrary\" \
         source=\"resources/{identifier}.fmu\">\n        <ssd:Connectors>"
    );
    // ` unit="..."` of a Real with a unit (SSP units are on Reals only), which the SSD's Units then
    // define; nothing for other types.
    let mut unit_attr = |v: &Var| -> Result<String> {
        match (&v.unit, v.ty == "Real") {
            (Some(u), true) => {
                let base = desc
                    .units
                    .get(u)
                    .ok_or_else(|| format!("{identifier}.{}: unit {u} is not defined", v.name))?;
                used_units.insert(u.clone(), base.clone());
                Ok(format!(" unit=\"{}\"", escape(u)))
            }
            _ => Ok(String::new()),
        }
    };
    for v in connectors {
        let unit = unit_attr(v)?;
        let _ = writeln!(
            out,
            "          <ssd:Connector name=\"{}\" kind=\"{}\"><ssc:{}{unit}/></ssd:Connector>",
            escape(&v.name),
            v.causality,
            v.ty
        );
    }
    let _ = writeln!(
        out,
        "        </ssd:Connectors>\n        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            \
         <ssd:ParameterValues>\n              <ssv:ParameterSet version=\"1.0\" name=\"paper_default\">\n                \
         <ssv:Parameters>"
    );
    for v in parameters {
        let start = v
            .start
            .as_deref()
            .ok_or_else(|| format!("{identifier}.{}: parameter without a start value", v.name))?;
        let unit = unit_attr(v)?;
        let _ = writeln!(
            out,
            "                  <ssv:Parameter name=\"{}\"><ssv:{} value=\"{}\"{unit}/></ssv:Parameter>",
            escape(&v.name),
            v.ty,
            escape(start)
        );
    }
    let _ = writeln!(
        out,
        "                </ssv:Parameters>\n              </ssv:ParameterSet>\n            </ssd:ParameterValues>\n          \
         </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n      </ssd:Component>"
    );
    Ok(())
}

/// The text of `SystemStructure.ssd` of `system` for these models.
pub fn system_structure(system: &System, models: &[&ModelInfo]) -> Result<String> {
    system_structure_with(system, models, system.connections)
}

fn system_structure_with(
    system: &System,
    models: &[&ModelInfo],
    connections: &[Connection],
) -> Result<String> {
    let mut components = String::new();
    let mut units = BTreeMap::new();
    for &(name, identifier) in system.components {
        let m = models
            .iter()
            .find(|m| m.model_identifier == identifier)
            .ok_or_else(|| format!("no FMU {identifier}"))?;
        let desc = parse(m.model_description).map_err(|e| format!("{identifier}: {e}"))?;
        component(
            &mut components,
            name,
            identifier,
            &desc,
            connections,
            &mut units,
        )?;
    }
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <ssd:SystemStructureDescription\n  \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\"\n  \
         xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\"\n  \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\"\n  \
         xmlns:osp=\"http://opensimulationplatform.com/SSP/OSPAnnotations\"\n  \
         version=\"1.0\" name=\"{}\" generationTool=\"sfjrm xtask\"\n  \
         description=\"{}\">\n  \
         <ssd:System name=\"ClosedLoop\">\n    <ssd:Elements>\n",
        system.name,
        escape(system.description)
    );
    out.push_str(&components);
    out.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for (se, sc, ee, ec) in connections {
        let _ = writeln!(
            out,
            "      <ssd:Connection startElement=\"{se}\" startConnector=\"{sc}\" endElement=\"{ee}\" endConnector=\"{ec}\"/>"
        );
    }
    out.push_str("    </ssd:Connections>\n  </ssd:System>\n  <ssd:Units>\n");
    for (name, base) in &units {
        let attrs: String = base
            .iter()
            .map(|(k, v)| format!(" {k}=\"{}\"", escape(v)))
            .collect();
        let _ = writeln!(
            out,
            "    <ssc:Unit name=\"{}\"><ssc:BaseUnit{attrs}/></ssc:Unit>",
            escape(name)
        );
    }
    let _ = write!(
        out,
        "  </ssd:Units>\n  <ssd:DefaultExperiment startTime=\"0\" stopTime=\"{STOP_TIME}\">\n    \
         <ssd:Annotations>\n      <ssc:Annotation type=\"com.opensimulationplatform\">\n        \
         <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize=\"{STEP_SIZE}\"/></osp:Algorithm>\n      \
         </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>\n\
         </ssd:SystemStructureDescription>\n"
    );
    Ok(out)
}

/// The archive's entries: the SSD and the packed FMUs of its components (model identifier,
/// bytes), sorted by name.
pub fn entries(
    system: &System,
    models: &[&ModelInfo],
    fmus: &[(String, Vec<u8>)],
) -> Result<Vec<(String, Vec<u8>)>> {
    let mut entries = vec![(
        "SystemStructure.ssd".to_string(),
        system_structure(system, models)?.into_bytes(),
    )];
    let used = |identifier: &str| system.components.iter().any(|c| c.1 == identifier);
    for (identifier, bytes) in fmus.iter().filter(|f| used(&f.0)) {
        entries.push((format!("resources/{identifier}.fmu"), bytes.clone()));
    }
    entries[1..].sort_by(|a, b| a.0.cmp(&b.0));
    Ok(entries)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sfjrm::fmi::description::{Causality, VarType};

    fn connection(ssd: &str, c: &Connection) -> bool {
        let (se, sc, ee, ec) = c;
        ssd.contains(&format!(
            "<ssd:Connection startElement=\"{se}\" startConnector=\"{sc}\" \
             endElement=\"{ee}\" endConnector=\"{ec}\"/>"
        ))
    }

    #[test]
    fn binds_every_parameter_of_the_runtime_tables_and_connects_output_feedback() {
        for system in SYSTEMS {
            let ssd = system_structure(system, sfjrm::fmus()).unwrap();
            for &(name, identifier) in system.components {
                let m = sfjrm::fmus()
                    .iter()
                    .find(|m| m.model_identifier == identifier)
                    .unwrap();
                let start = ssd
                    .find(&format!("<ssd:Component name=\"{name}\""))
                    .unwrap();
                let part = &ssd[start..start + ssd[start..].find("</ssd:Component>").unwrap()];
                // The variable tables build.rs generated, an independent reading of the same XML.
                for v in m
                    .variables
                    .iter()
                    .filter(|v| v.causality == Causality::Parameter)
                {
                    let ty = match v.ty {
                        VarType::Real => "Real",
                        VarType::Integer => "Integer",
                        VarType::Boolean => "Boolean",
                        VarType::String => "String",
                    };
                    let binding = format!("<ssv:Parameter name=\"{}\"><ssv:{ty} value=", v.name);
                    assert_eq!(part.matches(&binding).count(), 1, "{name}.{}", v.name);
                }
                let bound = part.matches("<ssv:Parameter ").count();
                let parameters = m
                    .variables
                    .iter()
                    .filter(|v| v.causality == Causality::Parameter)
                    .count();
                assert_eq!(bound, parameters, "{name}");
            }
            assert_eq!(
                ssd.matches("<ssd:Component ").count(),
                system.components.len()
            );
            assert!(ssd.contains(&format!("name=\"{}\"", system.name)));
            assert!(ssd.contains("<ssd:DefaultExperiment startTime=\"0\" stopTime=\"10\">"));
        }
        let ssd = system_structure(&CLOSED_LOOP, sfjrm::fmus()).unwrap();
        assert!(connection(&ssd, &("plant", "theta1", "controller", "y")));
        assert!(connection(&ssd, &("controller", "u", "plant", "tau")));
        assert_eq!(ssd.matches("<ssd:Connection ").count(), 2);
        let ssd = system_structure(&CLOSED_LOOP_ENCODER, sfjrm::fmus()).unwrap();
        assert!(connection(&ssd, &("plant", "theta1", "sensor", "theta")));
        assert!(connection(
            &ssd,
            &("sensor", "theta_measured", "controller", "y")
        ));
        assert!(connection(&ssd, &("controller", "u", "plant", "tau")));
        assert_eq!(ssd.matches("<ssd:Connection ").count(), 3);
    }

    #[test]
    fn an_archive_holds_the_fmus_of_its_components_only() {
        let fmus: Vec<(String, Vec<u8>)> = sfjrm::fmus()
            .iter()
            .map(|m| (m.model_identifier.to_string(), vec![1]))
            .collect();
        let names = |system| {
            let entries = entries(system, sfjrm::fmus(), &fmus).unwrap();
            entries.into_iter().map(|e| e.0).collect::<Vec<_>>()
        };
        assert_eq!(
            names(&CLOSED_LOOP),
            [
                "SystemStructure.ssd",
                "resources/FlexibleJointPlant.fmu",
                "resources/SmcHgoController.fmu"
            ]
        );
        assert_eq!(
            names(&CLOSED_LOOP_ENCODER),
            [
                "SystemStructure.ssd",
                "resources/EncoderSensor.fmu",
                "resources/FlexibleJointPlant.fmu",
                "resources/SmcHgoController.fmu"
            ]
        );
    }

    #[test]
    fn a_connection_to_an_unknown_variable_is_an_error_naming_it() {
        let err = system_structure_with(
            &CLOSED_LOOP,
            sfjrm::fmus(),
            &[("plant", "theta9", "controller", "y")],
        )
        .unwrap_err();
        assert!(
            err.contains("FlexibleJointPlant has no variable theta9"),
            "{err}"
        );
    }

    #[test]
    fn a_missing_fmu_is_an_error_naming_it() {
        let err = system_structure(&CLOSED_LOOP, &sfjrm::fmus()[..1]).unwrap_err();
        assert!(err.contains("no FMU SmcHgoController"), "{err}");
        let err = system_structure(&CLOSED_LOOP_ENCODER, &sfjrm::fmus()[..2]).unwrap_err();
        assert!(err.contains("no FMU EncoderSensor"), "{err}");
    }
}
