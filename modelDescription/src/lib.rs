//! FMI 2.0 (and, in [`fmi3`], FMI 3.0) modelDescription.xml as Rust types: write it, read it back, check it.
//!
//! - [`ModelDescription::to_xml`] writes with quick-xml's serde serializer;
//! - [`ModelDescription::from_xml`] reads any FMI 2.0 file (the master's loader uses it);
//! - [`content_guid`] derives the GUID from the content (same FMU, same GUID);
//! - [`validate`](crate::validate::validate) checks the rules fmpy checks (and a few more).
//! - [`platform`] names the binaries/ folders and reads which machine a library is built for.
//!
//! [`fmi3`] holds FMI 3.0's modelDescription.xml (types, reading and writing, the
//! instantiation token); [`fmi_version`] tells which of the two a file is.
//!
//! The FMI 2.0 types both sides of an FMU's C API share live here too: the attributes of a
//! variable ([`Causality`], [`Variability`], [`Initial`]), its base type and value
//! ([`VarType`], [`Value`]) and the C typedefs ([`c_types`]).

pub mod c_types;
mod elements;
pub mod fmi3;
pub mod platform;
mod types;
pub mod validate;
mod value;

pub use types::*;
pub use value::{parse_hex, to_hex, Value, VarType};

/// Errors reading or writing a modelDescription.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("modelDescription.xml is not valid FMI 2.0 XML: {0}")]
    Read(String),
    #[error("modelDescription.xml is not valid FMI 3.0 XML: {0}")]
    Read3(String),
    #[error("modelDescription.xml has no readable fmiVersion on its root element: {0}")]
    Version(String),
    #[error("cannot write modelDescription.xml: {0}")]
    Write(String),
}

impl ModelDescription {
    /// Parse a modelDescription.xml document.
    pub fn from_xml(xml: &str) -> Result<ModelDescription, Error> {
        let md: ModelDescription =
            quick_xml::de::from_str(xml).map_err(|e| Error::Read(e.to_string()))?;
        if !md.fmi_version.starts_with("2.") {
            return Err(Error::Read(format!(
                "fmiVersion is {:?}; only FMI 2.0 is supported",
                md.fmi_version
            )));
        }
        Ok(md)
    }

    /// Serialize to a complete XML document (declaration included, two-space indentation).
    pub fn to_xml(&self) -> Result<String, Error> {
        write_document(self)
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
    }

    /// Variables with the given causality, in file order.
    pub fn variables_with(&self, causality: Causality) -> impl Iterator<Item = &ScalarVariable> {
        self.model_variables
            .variables
            .iter()
            .filter(move |v| v.causality == causality)
    }
}

/// Set `guid` from the content: a name-based UUID (RFC 4122 version 5) of the XML written with
/// an empty GUID, so the same description always gets the same GUID and any change a new one.
pub fn content_guid(md: &mut ModelDescription) -> Result<(), Error> {
    md.guid.clear();
    md.guid = content_uuid(&md.to_xml()?);
    Ok(())
}

/// `{uuid}` of a document's text: the name-based UUID (version 5, OID namespace) of `xml`.
fn content_uuid(xml: &str) -> String {
    let uuid = uuid::Uuid::new_v5(&uuid::Uuid::NAMESPACE_OID, xml.as_bytes());
    format!("{{{uuid}}}")
}

/// A description as a complete XML document: declaration, two-space indentation, final newline.
fn write_document<T: serde::Serialize>(root: &T) -> Result<String, Error> {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    root.serialize(ser)
        .map_err(|e| Error::Write(e.to_string()))?;
    Ok(format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"
    ))
}

/// The `fmiVersion` of a modelDescription.xml document (`"2.0"`, `"3.0"` ...), read without
/// the rest, so a host can pick the reader.
pub fn fmi_version(xml: &str) -> Result<String, Error> {
    #[derive(serde::Deserialize)]
    struct Root {
        #[serde(rename = "@fmiVersion")]
        fmi_version: String,
    }
    quick_xml::de::from_str::<Root>(xml)
        .map(|r| r.fmi_version)
        .map_err(|e| Error::Version(e.to_string()))
}

impl Unknown {
    /// Parsed `dependencies`: None = depends on everything, Some(empty) = on nothing.
    pub fn dependency_indices(&self) -> Option<Vec<u32>> {
        self.dependencies.as_ref().map(|d| {
            d.split_whitespace()
                .filter_map(|s| s.parse().ok())
                .collect()
        })
    }
}
