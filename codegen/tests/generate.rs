//! The generator against golden files of a small model, against the standard's rules it implements
//! (GUID and token are UUID v5 of the texts, value references resolved), and its refusals with the
//! line they point at. `SFJRM_BLESS=1 cargo test -p sfjrm_codegen` rewrites the golden files; a
//! change of them is then reviewed as a diff.

use std::path::{Path, PathBuf};

use quick_xml::events::Event;
use sfjrm_codegen::{Error, fmi3, generate, parse, xml::attribute};

const VERSION: &str = "9.8.7";

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

fn lag() -> String {
    std::fs::read_to_string(golden("Lag.xml")).unwrap()
}

fn check_golden(name: &str, actual: &str) {
    let path = golden(name);
    if std::env::var_os("SFJRM_BLESS").is_some() {
        std::fs::write(&path, actual).unwrap();
    }
    let expected = std::fs::read_to_string(&path).unwrap();
    assert!(
        expected == actual,
        "{} differs from the generated text (SFJRM_BLESS=1 rewrites it):\n{actual}",
        path.display()
    );
}

fn namespace() -> uuid::Uuid {
    uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_DNS, b"sfjrm.fmu.models")
}

#[test]
fn the_generated_rust_is_the_golden_file() {
    let generated = generate(&lag(), VERSION).unwrap();
    assert_eq!(generated.model_identifier, "Lag");
    check_golden("Lag.rs.golden", &generated.rust);
}

#[test]
fn the_generated_fmi3_description_is_the_golden_file() {
    let text = lag().replace("@VERSION@", VERSION);
    let desc = parse(&text).unwrap();
    check_golden("Lag.fmi3.xml", &fmi3(&text, &desc, VERSION).unwrap().xml);
}

#[test]
fn the_guid_is_the_uuid_v5_of_the_description_with_its_version() {
    let text = lag().replace("@VERSION@", VERSION);
    let guid = format!("{{{}}}", uuid::Uuid::new_v5(&namespace(), text.as_bytes()));
    let rust = generate(&lag(), VERSION).unwrap().rust;
    assert!(rust.contains(&format!("pub const GUID: &str = {guid:?};")));
    let embedded = text.replace("guid=\"@GUID@\"", &format!("guid=\"{guid}\""));
    assert!(rust.contains(&format!(
        "pub const MODEL_DESCRIPTION: &str = {embedded:?};"
    )));
}

#[test]
fn the_token_is_the_uuid_v5_of_the_fmi3_text_and_every_reference_resolves() {
    let text = lag().replace("@VERSION@", VERSION);
    let out = fmi3(&text, &parse(&text).unwrap(), VERSION).unwrap();
    let template = out.xml.replace(&out.token, "@TOKEN@");
    let token = format!(
        "{{{}}}",
        uuid::Uuid::new_v5(&namespace(), template.as_bytes())
    );
    assert_eq!(out.token, token);

    // Read the FMI 3.0 text back: the variables' value references, then every reference to one.
    let mut reader = quick_xml::Reader::from_str(&out.xml);
    let (mut defined, mut referenced) = (Vec::new(), Vec::new());
    loop {
        match reader.read_event().unwrap() {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) => {
                let vr = attribute(&e, "valueReference").unwrap();
                match e.name().as_ref() {
                    "Float64" | "Int32" | "Boolean" => {
                        defined.push(vr.unwrap().parse::<u32>().unwrap());
                        if let Some(d) = attribute(&e, "derivative").unwrap() {
                            referenced.push(d.parse().unwrap());
                        }
                    }
                    "Output"
                    | "ContinuousStateDerivative"
                    | "InitialUnknown"
                    | "EventIndicator" => {
                        referenced.push(vr.unwrap().parse().unwrap());
                        for d in attribute(&e, "dependencies")
                            .unwrap()
                            .unwrap_or_default()
                            .split_whitespace()
                        {
                            referenced.push(d.parse().unwrap());
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
    assert_eq!(defined, [1000, 0, 1, 2, 10, 20, 21, 30, 1001]);
    assert!(
        referenced.iter().all(|vr| defined.contains(vr)),
        "{referenced:?}"
    );
    assert!(
        referenced.contains(&20),
        "der(x) names x by its value reference"
    );
}

#[test]
fn the_projects_descriptions_generate_a_constant_per_variable() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription");
    let mut seen = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "xml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let rust = generate(&text, VERSION).unwrap().rust;
        let vr_module = &rust[rust.find("pub mod vr {").unwrap()..];
        let vr_module = &vr_module[..vr_module.find("\n}").unwrap()];
        assert_eq!(
            vr_module.matches("pub const ").count(),
            text.matches("<ScalarVariable ").count(),
            "{}",
            path.display()
        );
        seen += 1;
    }
    assert!(seen >= 3);
}

/// Lag.xml with `from` replaced by `to` (once), generated.
fn refused(from: &str, to: &str) -> Error {
    let text = lag();
    assert_eq!(text.matches(from).count(), 1, "{from}");
    generate(&text.replacen(from, to, 1), VERSION).unwrap_err()
}

#[test]
fn a_refusal_names_the_line_of_the_element_concerned() {
    let line_of = |needle: &str| lag().lines().position(|l| l.contains(needle)).unwrap() + 1;
    let cases = [
        (
            r#"valueReference="10""#,
            r#"valueReference="0""#,
            Some(line_of("name=\"u\"")),
            "u: valueReference 0 used twice",
        ),
        (
            r#"<Real start="0"/>"#,
            "<String/>",
            Some(line_of("name=\"u\"")),
            "u: String variables are not supported",
        ),
        (
            r#"<Real start="0"/>"#,
            "<Real/>",
            Some(line_of("name=\"u\"")),
            "u: parameters and inputs need a start value",
        ),
        (
            r#"<Boolean start="true"/>"#,
            r#"<Boolean start="maybe"/>"#,
            Some(line_of("name=\"hold\"")),
            "hold: bad Boolean start maybe",
        ),
        (
            r#"nominal="2""#,
            r#"nominal="-2""#,
            Some(line_of("name=\"x\"")),
            "x: nominal must be finite and > 0",
        ),
        (
            r#"min="1e-6""#,
            r#"min="small""#,
            Some(line_of("name=\"tau\"")),
            "tau: bound: invalid float literal",
        ),
        (
            "<Outputs>\n      <Unknown index=\"7\"",
            "<Outputs>\n      <Unknown",
            Some(line_of("<Outputs>") + 1),
            "a ModelStructure Unknown without index",
        ),
        (
            r#"<Category name="logAll"/>"#,
            "",
            Some(line_of("<LogCategories>")),
            "LogCategories must be exactly",
        ),
        (
            r#"    modelIdentifier="Lag"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded"#,
            r#"    modelIdentifier="Other"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded"#,
            Some(line_of("<ModelExchange")),
            "<ModelExchange> must carry the modelIdentifier of <CoSimulation>, Lag",
        ),
        (
            r#"valueReference="30""#,
            r#"valueReference="1000""#,
            Some(line_of("name=\"y\"")),
            "y: value references from 1000 on are the FMI 3.0 description's",
        ),
        (
            r#"guid="@GUID@""#,
            "",
            None,
            "the root element must carry guid=\"@GUID@\" exactly once",
        ),
        (
            "</ModelVariables>",
            "</ModelVariable>",
            Some(line_of("</ModelVariables>")),
            "expected `</ModelVariables>`",
        ),
    ];
    for (from, to, line, message) in cases {
        let e = refused(from, to);
        assert_eq!(e.line, line, "{from} -> {to}: {e}");
        assert!(e.message.contains(message), "{from} -> {to}: {e}");
        if let Some(line) = line {
            assert!(e.to_string().starts_with(&format!("line {line}: ")));
        }
    }
}
