//! Reading an SSP 1.0 System Structure Description (`.ssd`) or an SSP archive (`.ssp`, a zip
//! holding `SystemStructure.ssd` and the FMUs it names).
//!
//! The subset read (enough for other SSP tools to read the shipped systems, and for the
//! master to run any flat system of FMUs):
//! - `ssd:System` with `ssd:Elements` of `ssd:Component` (`name`, `source` = FMU path relative
//!   to the .ssd, or to the archive root in an .ssp; `type` absent or
//!   `application/x-fmu-sharedlibrary`); nested systems are refused with a clear error;
//! - `ssd:Connectors` of each component (`name`, `kind`, optional `ssc:Real|Integer|Boolean|
//!   String|Binary` type), checked against the FMU's modelDescription;
//! - `ssd:Connections` between component connectors (`startElement`, `startConnector`,
//!   `endElement`, `endConnector`); connections to the system's own connectors are refused;
//! - `ssd:ParameterBindings` / `ssd:ParameterBinding` with inline `ssd:ParameterValues` /
//!   `ssv:ParameterSet` or a `source` file (`.ssv`), values as `ssv:Real|Integer|Boolean|String`
//!   `value` attributes (`ssv:Binary` as hexadecimal digits); a binding `prefix` is prepended to each parameter name.
//! - `ssd:DefaultExperiment` `startTime` / `stopTime`.

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::fmu::{archive, Value, VarType};
use crate::xml::{self, Element};

/// A component (one FMU instance) of the system.
#[derive(Clone, Debug)]
pub struct Component {
    pub name: String,
    /// FMU path, resolved against the .ssd's directory (or the unpacked .ssp).
    pub source: PathBuf,
    pub connectors: Vec<Connector>,
    /// Parameter values from the bindings, in file order (variable name, value).
    pub parameters: Vec<(String, Value)>,
}

/// A declared connector of a component.
#[derive(Clone, Debug)]
pub struct Connector {
    pub name: String,
    pub kind: String,
    pub ty: Option<VarType>,
}

/// `start.connector -> end.connector`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Connection {
    pub start_element: String,
    pub start_connector: String,
    pub end_element: String,
    pub end_connector: String,
}

/// A system read from an .ssd (or .ssp).
#[derive(Debug)]
pub struct SystemDescription {
    pub name: String,
    pub file: PathBuf,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// Keeps an unpacked .ssp alive while its FMUs are loaded.
    pub unpacked: Option<tempfile::TempDir>,
}

fn type_of(e: &Element) -> Option<VarType> {
    e.children.iter().find_map(|c| match c.name.as_str() {
        "Real" => Some(VarType::Real),
        "Integer" | "Enumeration" => Some(VarType::Integer),
        "Boolean" => Some(VarType::Boolean),
        "String" => Some(VarType::String),
        "Binary" => Some(VarType::Binary),
        _ => None,
    })
}

fn parse_value(p: &Element, file: &str) -> Result<Value, Error> {
    let name = p.attr("name").unwrap_or("?");
    for c in &p.children {
        let ty = match c.name.as_str() {
            "Real" => VarType::Real,
            "Integer" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Binary" => VarType::Binary,
            "Enumeration" => {
                return Err(Error::system(file, format!("{file}: parameter {name:?} is an ssv:Enumeration; give its integer value as ssv:Integer instead")))
            }
            _ => continue,
        };
        let v = c.attr("value").ok_or_else(|| {
            Error::system(
                file,
                format!("{file}: parameter {name:?} has no value attribute"),
            )
        })?;
        return Value::parse(ty, v)
            .map_err(|e| Error::system(file, format!("{file}: parameter {name:?}: {e}")));
    }
    Err(Error::system(
        file,
        format!("{file}: parameter {name:?} has no ssv:Real/Integer/Boolean/String value"),
    ))
}

fn parameter_set(
    set: &Element,
    prefix: &str,
    file: &str,
    out: &mut Vec<(String, Value)>,
) -> Result<(), Error> {
    if let Some(params) = set.child("Parameters") {
        for p in params.all("Parameter") {
            let name = p.attr("name").ok_or_else(|| {
                Error::system(file, format!("{file}: an ssv:Parameter has no name"))
            })?;
            out.push((format!("{prefix}{name}"), parse_value(p, file)?));
        }
    }
    Ok(())
}

fn read_text(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path)
        .map_err(|e| Error::io(path, format!("cannot read {} ({e})", path.display())))
}

/// Read an `.ssd` file or an `.ssp` archive.
pub fn read(path: &Path) -> Result<SystemDescription, Error> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp"))
    {
        let dir = archive::extract(path, archive::Limits::default())
            .map_err(|e| Error::system(path, e.message()))?;
        let ssd = dir.path().join("SystemStructure.ssd");
        if !ssd.is_file() {
            return Err(Error::system(
                path,
                format!(
                    "{} has no SystemStructure.ssd at its root; it is not an SSP archive",
                    path.display()
                ),
            ));
        }
        let mut sys = read_ssd(&ssd, dir.path())?;
        sys.file = path.to_path_buf();
        sys.unpacked = Some(dir);
        return Ok(sys);
    }
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    read_ssd(path, &base)
}

fn read_ssd(path: &Path, base: &Path) -> Result<SystemDescription, Error> {
    let file = path.display().to_string();
    let root =
        xml::parse(&read_text(path)?).map_err(|e| Error::system(&file, format!("{file}: {e}")))?;
    if root.name != "SystemStructureDescription" {
        return Err(Error::system(&file, format!("{file}: root element is <{}>, not <ssd:SystemStructureDescription>; not an SSP 1.0 file", root.name)));
    }
    let system = root
        .child("System")
        .ok_or_else(|| Error::system(&file, format!("{file}: no <ssd:System>")))?;
    let mut components = Vec::new();
    if let Some(elements) = system.child("Elements") {
        for e in &elements.children {
            match e.name.as_str() {
                "Component" => {}
                "System" => return Err(Error::system(&file, format!("{file}: nested systems are not supported; flatten the system into one ssd:System"))),
                other => return Err(Error::system(&file, format!("{file}: element <{other}> is not supported; only ssd:Component"))),
            }
            let name = e
                .attr("name")
                .ok_or_else(|| Error::system(&file, format!("{file}: a component has no name")))?
                .to_string();
            if let Some(t) = e.attr("type") {
                if t != "application/x-fmu-sharedlibrary" {
                    return Err(Error::system(&file, format!("{file}: component {name:?} has type {t:?}; only FMUs (application/x-fmu-sharedlibrary) are supported")));
                }
            }
            let src = e.attr("source").ok_or_else(|| {
                Error::system(
                    &file,
                    format!("{file}: component {name:?} has no source (the FMU path)"),
                )
            })?;
            let src = src
                .strip_prefix("file:")
                .map(|s| s.trim_start_matches("//"))
                .unwrap_or(src);
            let source = if Path::new(src).is_absolute() {
                PathBuf::from(src)
            } else {
                base.join(src)
            };
            let mut connectors = Vec::new();
            if let Some(cs) = e.child("Connectors") {
                for c in cs.all("Connector") {
                    connectors.push(Connector {
                        name: c
                            .attr("name")
                            .ok_or_else(|| {
                                Error::system(
                                    &file,
                                    format!("{file}: a connector of {name:?} has no name"),
                                )
                            })?
                            .to_string(),
                        kind: c.attr("kind").unwrap_or("").to_string(),
                        ty: type_of(c),
                    });
                }
            }
            let mut parameters = Vec::new();
            if let Some(bs) = e.child("ParameterBindings") {
                for b in bs.all("ParameterBinding") {
                    let prefix = b.attr("prefix").unwrap_or("");
                    if let Some(src) = b.attr("source") {
                        let p = base.join(src);
                        let pfile = p.display().to_string();
                        let doc = xml::parse(&read_text(&p)?)
                            .map_err(|e| Error::system(&file, format!("{pfile}: {e}")))?;
                        parameter_set(&doc, prefix, &pfile, &mut parameters)?;
                    } else if let Some(vals) = b.child("ParameterValues") {
                        for set in vals.all("ParameterSet") {
                            parameter_set(set, prefix, &file, &mut parameters)?;
                        }
                    }
                }
            }
            components.push(Component {
                name,
                source,
                connectors,
                parameters,
            });
        }
    }
    let mut connections = Vec::new();
    if let Some(cs) = system.child("Connections") {
        for c in cs.all("Connection") {
            let get = |k: &str| c.attr(k).map(str::to_string);
            let (Some(se), Some(ee)) = (get("startElement"), get("endElement")) else {
                return Err(Error::system(&file, format!(
                    "{file}: a connection to the system's own connectors ({} -> {}) is not supported; connect components directly",
                    c.attr("startConnector").unwrap_or("?"),
                    c.attr("endConnector").unwrap_or("?")
                )));
            };
            let sc = get("startConnector").ok_or_else(|| {
                Error::system(
                    &file,
                    format!("{file}: a connection from {se} has no startConnector"),
                )
            })?;
            let ec = get("endConnector").ok_or_else(|| {
                Error::system(
                    &file,
                    format!("{file}: a connection to {ee} has no endConnector"),
                )
            })?;
            connections.push(Connection {
                start_element: se,
                start_connector: sc,
                end_element: ee,
                end_connector: ec,
            });
        }
    }
    let de = root
        .child("DefaultExperiment")
        .or_else(|| system.child("DefaultExperiment"));
    let num = |k: &str| -> Result<Option<f64>, Error> {
        match de.and_then(|d| d.attr(k)) {
            None => Ok(None),
            Some(v) => v.parse().map(Some).map_err(|_| {
                Error::system(
                    &file,
                    format!("{file}: DefaultExperiment {k}={v:?} is not a number"),
                )
            }),
        }
    };
    Ok(SystemDescription {
        name: system
            .attr("name")
            .or(root.attr("name"))
            .unwrap_or("system")
            .to_string(),
        file: path.to_path_buf(),
        components,
        connections,
        start_time: num("startTime")?,
        stop_time: num("stopTime")?,
        unpacked: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="t"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="loop">
    <ssd:Elements>
      <ssd:Component name="a" type="application/x-fmu-sharedlibrary" source="fmus/lag.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="a">
                <ssv:Parameters>
                  <ssv:Parameter name="k"><ssv:Real value="3.5"/></ssv:Parameter>
                  <ssv:Parameter name="label"><ssv:String value="first &amp; best"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="fmus/lag.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2.5"/>
</ssd:SystemStructureDescription>"#;

    #[test]
    fn reads_components_connections_and_parameters() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t.ssd");
        std::fs::write(&p, SSD).unwrap();
        let s = read(&p).unwrap();
        assert_eq!(s.name, "loop");
        assert_eq!(s.components.len(), 2);
        assert_eq!(s.components[0].source, d.path().join("fmus/lag.fmu"));
        assert_eq!(s.components[0].connectors[0].ty, Some(VarType::Real));
        assert_eq!(
            s.components[0].parameters,
            vec![
                ("k".into(), Value::Real(3.5)),
                ("label".into(), Value::String("first & best".into()))
            ]
        );
        assert_eq!(s.connections[0].end_connector, "u");
        assert_eq!(s.stop_time, Some(2.5));
    }

    #[test]
    fn reads_parameters_from_an_ssv_file_with_a_prefix() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(
            d.path().join("p.ssv"),
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet version="1.0" name="p" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssv:Parameters>
    <ssv:Parameter name="tau"><ssv:Real value="0.25"/></ssv:Parameter>
    <ssv:Parameter name="on"><ssv:Boolean value="true"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>"#,
        )
        .unwrap();
        let text = SSD.replace(
            "<ssd:Component name=\"b\" source=\"fmus/lag.fmu\"/>",
            "<ssd:Component name=\"b\" source=\"fmus/lag.fmu\"><ssd:ParameterBindings>\
             <ssd:ParameterBinding source=\"p.ssv\" prefix=\"sub.\"/></ssd:ParameterBindings></ssd:Component>",
        );
        let p = d.path().join("t.ssd");
        std::fs::write(&p, text).unwrap();
        let s = read(&p).unwrap();
        assert_eq!(
            s.components[1].parameters,
            vec![
                ("sub.tau".into(), Value::Real(0.25)),
                ("sub.on".into(), Value::Boolean(true))
            ]
        );
    }

    #[test]
    fn refuses_what_it_cannot_read() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t.ssd");
        std::fs::write(
            &p,
            SSD.replace("<ssv:Real value=\"3.5\"/>", "<ssv:Real value=\"fast\"/>"),
        )
        .unwrap();
        assert!(read(&p).unwrap_err().to_string().contains("\"k\""));
        std::fs::write(&p, SSD.replace("startElement=\"a\" ", "")).unwrap();
        assert!(read(&p)
            .unwrap_err()
            .to_string()
            .contains("system's own connectors"));
        std::fs::write(&p, "<fmiModelDescription/>").unwrap();
        assert!(read(&p)
            .unwrap_err()
            .to_string()
            .contains("not an SSP 1.0 file"));
    }

    /// The SSD above with `from` replaced by `to` (which must occur), written as t.ssd in `d`.
    fn variant(d: &Path, from: &str, to: &str) -> PathBuf {
        assert!(SSD.contains(from), "{from:?} is not in the test SSD");
        let p = d.join("t.ssd");
        std::fs::write(&p, SSD.replacen(from, to, 1)).unwrap();
        p
    }

    /// Every refusal of the reader, one case per message: what is wrong, and the words the
    /// message must have (the cause, and where one exists, the remedy).
    #[test]
    fn each_refusal_names_its_cause() {
        const B: &str = r#"<ssd:Component name="b" source="fmus/lag.fmu"/>"#;
        const K: &str = r#"<ssv:Parameter name="k"><ssv:Real value="3.5"/></ssv:Parameter>"#;
        const CONN: &str = r#"<ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>"#;
        let cases: &[(&str, &str, &str, &str)] = &[
            ("nested system", B, r#"<ssd:System name="inner"/>"#,
             "nested systems are not supported; flatten the system into one ssd:System"),
            ("an element that is not a component", B, r#"<ssd:SignalDictionaryReference name="x"/>"#,
             "element <SignalDictionaryReference> is not supported; only ssd:Component"),
            ("a component without a name", B, r#"<ssd:Component source="fmus/lag.fmu"/>"#,
             "a component has no name"),
            ("a component that is not an FMU", B,
             r#"<ssd:Component name="b" type="application/x-ssp-package" source="sub.ssp"/>"#,
             r#"component "b" has type "application/x-ssp-package"; only FMUs (application/x-fmu-sharedlibrary) are supported"#),
            ("a component without a source", B, r#"<ssd:Component name="b"/>"#,
             r#"component "b" has no source (the FMU path)"#),
            ("a connector without a name", r#"<ssd:Connector name="u" kind="input">"#,
             r#"<ssd:Connector kind="input">"#, r#"a connector of "a" has no name"#),
            ("a parameter without a name", K, r#"<ssv:Parameter><ssv:Real value="1"/></ssv:Parameter>"#,
             "an ssv:Parameter has no name"),
            ("a parameter without a value", K, r#"<ssv:Parameter name="k"><ssv:Real/></ssv:Parameter>"#,
             r#"parameter "k" has no value attribute"#),
            ("a parameter without a typed value", K, r#"<ssv:Parameter name="k"><ssv:Unit/></ssv:Parameter>"#,
             r#"parameter "k" has no ssv:Real/Integer/Boolean/String value"#),
            ("an Enumeration parameter", K,
             r#"<ssv:Parameter name="k"><ssv:Enumeration value="fast"/></ssv:Parameter>"#,
             r#"parameter "k" is an ssv:Enumeration; give its integer value as ssv:Integer instead"#),
            ("a parameter value of the wrong type", r#"<ssv:Real value="3.5"/>"#, r#"<ssv:Real value="fast"/>"#,
             r#"parameter "k": "#),
            ("a connection to the system's own connector", CONN,
             r#"<ssd:Connection startConnector="y" endElement="b" endConnector="u"/>"#,
             "a connection to the system's own connectors (y -> u) is not supported; connect components directly"),
            ("a connection without a start connector", CONN,
             r#"<ssd:Connection startElement="a" endElement="b" endConnector="u"/>"#,
             "a connection from a has no startConnector"),
            ("a connection without an end connector", CONN,
             r#"<ssd:Connection startElement="a" startConnector="y" endElement="b"/>"#,
             "a connection to b has no endConnector"),
            ("a DefaultExperiment that is not a number", r#"stopTime="2.5""#, r#"stopTime="soon""#,
             r#"DefaultExperiment stopTime="soon" is not a number"#),
        ];
        let d = tempfile::tempdir().unwrap();
        for (what, from, to, want) in cases {
            let p = variant(d.path(), from, to);
            let e = read(&p).expect_err(what).to_string();
            assert!(e.contains(want), "{what}: {e}");
            assert!(e.starts_with(&format!("{}: ", p.display())), "{what}: {e}");
        }
    }

    #[test]
    fn a_missing_ssv_file_is_named_with_the_os_reason() {
        let d = tempfile::tempdir().unwrap();
        let p = variant(
            d.path(),
            r#"<ssd:Component name="b" source="fmus/lag.fmu"/>"#,
            r#"<ssd:Component name="b" source="fmus/lag.fmu"><ssd:ParameterBindings><ssd:ParameterBinding source="gone.ssv"/></ssd:ParameterBindings></ssd:Component>"#,
        );
        let e = read(&p).unwrap_err().to_string();
        let gone = d.path().join("gone.ssv");
        assert!(
            e.starts_with(&format!("cannot read {} (", gone.display())),
            "{e}"
        );
    }

    #[test]
    fn a_malformed_ssv_file_is_named() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("p.ssv"), "<ssv:ParameterSet><ssv:Parameters>").unwrap();
        let p = variant(
            d.path(),
            r#"<ssd:Component name="b" source="fmus/lag.fmu"/>"#,
            r#"<ssd:Component name="b" source="fmus/lag.fmu"><ssd:ParameterBindings><ssd:ParameterBinding source="p.ssv"/></ssd:ParameterBindings></ssd:Component>"#,
        );
        let e = read(&p).unwrap_err().to_string();
        let ssv = d.path().join("p.ssv");
        assert!(
            e.starts_with(&format!("{}: ", ssv.display()))
                && e.contains("the document ends before its root element is closed"),
            "{e}"
        );
    }

    #[test]
    fn malformed_xml_no_system_and_a_missing_file_are_named() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t.ssd");
        std::fs::write(&p, &SSD[..SSD.len() / 2]).unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}: ", p.display())), "{e}");
        std::fs::write(
            &p,
            r#"<ssd:SystemStructureDescription version="1.0" name="t"/>"#,
        )
        .unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert_eq!(e, format!("{}: no <ssd:System>", p.display()));
        let gone = d.path().join("gone.ssd");
        let e = read(&gone).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("cannot read {} (", gone.display())),
            "{e}"
        );
    }

    #[test]
    fn an_ssp_without_a_system_structure_is_refused() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("s.ssp");
        let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
        z.start_file("other.ssd", zip::write::SimpleFileOptions::default())
            .unwrap();
        std::io::Write::write_all(&mut z, SSD.as_bytes()).unwrap();
        z.finish().unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(
            e.contains("has no SystemStructure.ssd at its root; it is not an SSP archive"),
            "{e}"
        );
    }
}
