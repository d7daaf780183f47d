//! A small element tree read with quick-xml, namespace prefixes dropped (`ssd:Component` is
//! `Component`), for reading SSP files whose prefixes vary between tools.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// One XML element: local name, attributes (local names), child elements.
#[derive(Clone, Debug, Default)]
pub struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Element>,
}

impl Element {
    /// Value of an attribute by local name.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
    /// Child elements with this local name.
    pub fn all<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
    /// The first child with this local name.
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }
}

/// Why a document is not well-formed XML (the caller adds the file).
#[derive(Debug, PartialEq)]
pub struct XmlError(pub String);

impl std::fmt::Display for XmlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

fn local(q: &[u8]) -> String {
    let s = String::from_utf8_lossy(q);
    match s.rfind(':') {
        Some(i) => s[i + 1..].to_string(),
        None => s.into_owned(),
    }
}

fn element(start: &BytesStart) -> Result<Element, XmlError> {
    let mut attrs = Vec::new();
    for a in start.attributes() {
        let a = a.map_err(|e| XmlError(format!("bad attribute: {e}")))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        if key.starts_with("xmlns") {
            continue;
        }
        let value = a
            .unescape_value()
            .map_err(|e| XmlError(format!("bad attribute value: {e}")))?
            .into_owned();
        attrs.push((local(key.as_bytes()), value));
    }
    Ok(Element {
        name: local(start.name().as_ref()),
        attrs,
        children: Vec::new(),
    })
}

/// Parse a document into its root element (text content is ignored).
pub fn parse(text: &str) -> Result<Element, XmlError> {
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Element> = Vec::new();
    loop {
        let pos = reader.buffer_position();
        match reader.read_event() {
            Ok(Event::Start(s)) => stack.push(element(&s)?),
            Ok(Event::Empty(s)) => {
                let e = element(&s)?;
                match stack.last_mut() {
                    Some(p) => p.children.push(e),
                    None => return Ok(e),
                }
            }
            Ok(Event::End(_)) => {
                let e = stack
                    .pop()
                    .ok_or_else(|| XmlError("unbalanced end tag".into()))?;
                match stack.last_mut() {
                    Some(p) => p.children.push(e),
                    None => return Ok(e),
                }
            }
            Ok(Event::Eof) => {
                return Err(XmlError(
                    "the document ends before its root element is closed".into(),
                ))
            }
            Ok(_) => {}
            Err(e) => return Err(XmlError(format!("XML error at byte {pos}: {e}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes_and_namespace_declarations_are_dropped_and_values_unescaped() {
        let e = parse(
            r#"<?xml version="1.0"?><ssd:A xmlns:ssd="urn:x" ssd:name="a &amp; b" k="1">
               <ssd:B/><C><ssd:B n="2"/></C><B/></ssd:A>"#,
        )
        .unwrap();
        assert_eq!(e.name, "A");
        assert_eq!(
            e.attrs,
            [
                ("name".to_string(), "a & b".to_string()),
                ("k".into(), "1".into())
            ]
        );
        assert_eq!(e.all("B").count(), 2);
        assert_eq!(e.child("C").unwrap().children[0].attr("n"), Some("2"));
        assert_eq!(e.attr("missing"), None);
        assert!(e.child("D").is_none());
    }

    #[test]
    fn an_unclosed_document_is_refused() {
        assert_eq!(
            parse("<a><b/>").unwrap_err().0,
            "the document ends before its root element is closed"
        );
        assert_eq!(
            parse("").unwrap_err().0,
            "the document ends before its root element is closed"
        );
    }

    #[test]
    fn an_xml_error_gives_its_byte_position() {
        let e = parse("<a><b></c></a>").unwrap_err().0;
        assert!(e.starts_with("XML error at byte "), "{e}");
    }

    #[test]
    fn a_bad_attribute_is_refused() {
        let e = parse(r#"<a k="1" k="2"/>"#).unwrap_err().0;
        assert!(e.starts_with("bad attribute: "), "{e}");
        let e = parse(r#"<a k="&nope;"/>"#).unwrap_err().0;
        assert!(e.starts_with("bad attribute value: "), "{e}");
    }
}
