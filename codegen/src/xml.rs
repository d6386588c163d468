//! Small XML helpers over quick-xml: attributes in, escaped attributes out.

use std::fmt::Write as _;

use quick_xml::XmlVersion;
use quick_xml::events::BytesStart;

/// The value of attribute `key` of an element, normalized as XML 1.0 reads it.
pub fn attribute(e: &BytesStart, key: &str) -> Result<Option<String>, String> {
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
pub fn attributes(e: &BytesStart) -> Result<Vec<(String, String)>, String> {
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

/// An attribute value in XML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `attrs` written one per line, each after a newline and `indent`.
pub fn write_attributes(w: &mut String, attrs: &[(String, String)], indent: &str) {
    for (k, v) in attrs {
        let _ = write!(w, "\n{indent}{k}=\"{}\"", escape(v));
    }
}

/// The element `<name ...>...</name>` (or `<name .../>`) of `text`, as it is written.
pub fn raw_element<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    let start = text.find(&format!("<{name}"))?;
    let rest = &text[start..];
    let end = match rest.find(&format!("</{name}>")) {
        Some(i) => i + name.len() + 3,
        None => rest.find("/>")? + 2,
    };
    Some(&rest[..end])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_writes_the_four_special_characters_as_entities() {
        assert_eq!(escape(r#"a<b & "c">"#), "a&lt;b &amp; &quot;c&quot;&gt;");
    }

    #[test]
    fn raw_element_finds_an_element_with_children_and_an_empty_one() {
        let text = "<a><B x=\"1\"><c/></B><D y=\"2\"/></a>";
        assert_eq!(raw_element(text, "B"), Some("<B x=\"1\"><c/></B>"));
        assert_eq!(raw_element(text, "D"), Some("<D y=\"2\"/>"));
        assert_eq!(raw_element(text, "E"), None);
    }
}
