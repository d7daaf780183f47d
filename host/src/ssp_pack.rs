//! Packing an SSP system file and the FMUs it names as one `.ssp` archive (SSP 1.0,
//! section 7: a ZIP with `SystemStructure.ssd` at its root), which OMSimulator, libcosim and
//! other SSP tools open as it is.
//!
//! Rule: every `ssd:Component` `source` is resolved as the reader resolves it (relative to the
//! `.ssd`), its FMU stored once as `resources/<file name>`, and the `source` attribute of the
//! stored `.ssd` rewritten to that path; nothing else of the file changes (comments,
//! annotations and parameter bindings included). Two different FMUs with one file name are an
//! error, since they would overwrite each other. A system whose annotations name an
//! OMSimulator signal filter `signalFilter="resources/F"` (the FMI 3.0 systems do) gets that
//! member written: every variable of every component but the Binary ones, which OMSimulator
//! cannot record (docs/HOSTS.md).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::Error;

/// Pack `ssd` and its FMUs into `out` (overwritten); returns the archive's member names.
pub fn pack(ssd: &Path, out: &Path) -> Result<Vec<String>, Error> {
    let sys = crate::ssp::read(ssd)?;
    if sys.unpacked.is_some() {
        return Err(Error::system(
            ssd,
            format!(
                "{} is already an .ssp archive; pack its .ssd instead",
                ssd.display()
            ),
        ));
    }
    let text = std::fs::read_to_string(ssd)
        .map_err(|e| Error::io(ssd, format!("cannot read {} ({e})", ssd.display())))?;
    let mut stored: BTreeMap<String, PathBuf> = BTreeMap::new();
    let mut rewritten = text.clone();
    for c in &sys.components {
        let file = c
            .source
            .file_name()
            .and_then(|f| f.to_str())
            .ok_or_else(|| {
                Error::system(
                    ssd,
                    format!(
                        "component {:?}: source {} has no file name",
                        c.name,
                        c.source.display()
                    ),
                )
            })?
            .to_string();
        if !c.source.is_file() {
            return Err(Error::system(
                ssd,
                format!(
                    "component {:?}: {} does not exist; build the FMUs first (scripts/build-fmus)",
                    c.name,
                    c.source.display()
                ),
            ));
        }
        match stored.get(&file) {
            Some(p) if p != &c.source => {
                return Err(Error::system(
                    ssd,
                    format!(
                        "components use two FMUs named {file} ({} and {}); rename one",
                        p.display(),
                        c.source.display()
                    ),
                ))
            }
            _ => {
                stored.insert(file.clone(), c.source.clone());
            }
        }
        let original = source_attribute(&text, ssd, &c.name)?;
        rewritten = rewritten.replace(
            &format!("source=\"{original}\""),
            &format!("source=\"resources/{file}\""),
        );
    }
    let f = std::fs::File::create(out)
        .map_err(|e| Error::io(out, format!("cannot create {} ({e})", out.display())))?;
    let mut zip = zip::ZipWriter::new(f);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let err =
        |e: zip::result::ZipError| Error::io(out, format!("cannot write {}: {e}", out.display()));
    let io = |e: std::io::Error| Error::io(out, format!("cannot write {}: {e}", out.display()));
    zip.start_file("SystemStructure.ssd", opts).map_err(err)?;
    zip.write_all(rewritten.as_bytes()).map_err(io)?;
    let mut names = vec!["SystemStructure.ssd".to_string()];
    for (file, path) in &stored {
        let bytes = std::fs::read(path)
            .map_err(|e| Error::io(path, format!("cannot read {} ({e})", path.display())))?;
        let name = format!("resources/{file}");
        zip.start_file(name.as_str(), opts).map_err(err)?;
        zip.write_all(&bytes).map_err(io)?;
        names.push(name);
    }
    if let Some(filter) = signal_filter_file(&text) {
        if names.contains(&filter) {
            return Err(Error::system(
                ssd,
                format!("the signal filter {filter} has the name of an FMU the archive stores"),
            ));
        }
        let xml = signal_filter(&text, &sys.components)?;
        zip.start_file(filter.as_str(), opts).map_err(err)?;
        zip.write_all(xml.as_bytes()).map_err(io)?;
        names.push(filter);
    }
    zip.finish().map_err(err)?;
    Ok(names)
}

/// The archive member an OMSimulator signal filter is named as (`signalFilter="resources/F"`
/// of `oms:SimulationInformation` in the system's annotations), if the file names one.
fn signal_filter_file(text: &str) -> Option<String> {
    let at = text.find("signalFilter=\"")? + "signalFilter=\"".len();
    let name = &text[at..at + text[at..].find('"')?];
    (name.starts_with("resources/") && name.len() > "resources/".len()).then(|| name.to_string())
}

/// The `name` attribute of the first `<tag ` element of `text`.
fn name_of<'a>(text: &'a str, tag: &str) -> Option<&'a str> {
    let start = text.find(&format!("<{tag} "))?;
    let element = &text[start..start + text[start..].find('>')?];
    let at = element.find(" name=\"")? + " name=\"".len();
    Some(&element[at..at + element[at..].find('"')?])
}

/// An OMSimulator signal filter (`oms:SignalFilter`) that records every variable of every
/// component but the Binary ones: OMSimulator 3.0's FMI 3.0 import does not know the Binary
/// type, registers such a variable as a Real signal and logs an error for every value it then
/// fails to fetch. OMSimulator names a signal `<model>.<root system>.<component>.<variable>`
/// (the names of ssd:SystemStructureDescription and ssd:System).
fn signal_filter(text: &str, components: &[crate::ssp::Component]) -> Result<String, Error> {
    let model = name_of(text, "ssd:SystemStructureDescription").unwrap_or_default();
    let root = name_of(text, "ssd:System").unwrap_or_default();
    let mut xml = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- written by marths_host::ssp_pack: every variable but the Binary ones (OMSimulator records no Binary) -->\n<oms:SignalFilter xmlns:oms=\"https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd\" version=\"1.0\">\n",
    );
    for c in components {
        let d = crate::fmu::describe(&c.source)?;
        for v in d
            .variables
            .iter()
            .filter(|v| v.ty != crate::fmu::VarType::Binary)
        {
            xml.push_str(&format!(
                "  <oms:Variable name=\"{model}.{root}.{}.{}\"/>\n",
                c.name, v.name
            ));
        }
    }
    xml.push_str("</oms:SignalFilter>\n");
    Ok(xml)
}

/// The `source` attribute text of the component `name` as written in the file.
fn source_attribute<'a>(text: &'a str, ssd: &Path, name: &str) -> Result<&'a str, Error> {
    let tag = text
        .match_indices("<ssd:Component")
        .map(|(i, _)| &text[i..i + text[i..].find('>').unwrap_or(text.len() - i)])
        .find(|t| t.contains(&format!("name=\"{name}\"")))
        .ok_or_else(|| {
            Error::system(
                ssd,
                format!("component {name:?}: its ssd:Component tag was not found"),
            )
        })?;
    let start = tag
        .find("source=\"")
        .ok_or_else(|| Error::system(ssd, format!("component {name:?} has no source attribute")))?
        + "source=\"".len();
    let len = tag[start..].find('"').ok_or_else(|| {
        Error::system(
            ssd,
            format!("component {name:?}: unterminated source attribute"),
        )
    })?;
    Ok(&tag[start..start + len])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_signal_filter_is_the_one_the_annotation_names_and_signals_are_named_as_omsimulator_does()
    {
        let text = r#"<ssd:SystemStructureDescription version="1.0" name="m"><ssd:System name="root">
            <oms:SimulationInformation resultFile="r.mat" signalFilter="resources/filter.xml"/>"#;
        assert_eq!(
            signal_filter_file(text).as_deref(),
            Some("resources/filter.xml")
        );
        assert_eq!(name_of(text, "ssd:SystemStructureDescription"), Some("m"));
        assert_eq!(name_of(text, "ssd:System"), Some("root"));
        assert_eq!(
            signal_filter_file(r#"<x signalFilter="elsewhere.xml"/>"#),
            None
        );
        assert_eq!(signal_filter_file("<x/>"), None);
        assert_eq!(
            signal_filter(text, &[])
                .unwrap()
                .matches("<oms:Variable")
                .count(),
            0
        );
    }

    #[test]
    fn a_packed_system_reads_back_with_the_same_components_and_parameters() {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir(d.path().join("fmus")).unwrap();
        std::fs::write(d.path().join("fmus/a.fmu"), b"not really an fmu").unwrap();
        let ssd = d.path().join("s.ssd");
        std::fs::write(
            &ssd,
            r#"<?xml version="1.0"?>
<ssd:SystemStructureDescription version="1.0" name="s"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="s"><ssd:Elements>
    <ssd:Component name="x" type="application/x-fmu-sharedlibrary" source="fmus/a.fmu">
      <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
        <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
          <ssv:Parameter name="k"><ssv:Real value="2.5"/></ssv:Parameter>
        </ssv:Parameters></ssv:ParameterSet>
      </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    </ssd:Component>
    <ssd:Component name="y" type="application/x-fmu-sharedlibrary" source="fmus/a.fmu"/>
  </ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>"#,
        )
        .unwrap();
        let out = d.path().join("s.ssp");
        let names = pack(&ssd, &out).unwrap();
        assert_eq!(names, ["SystemStructure.ssd", "resources/a.fmu"]);
        let back = crate::ssp::read(&out).unwrap();
        assert_eq!(back.components.len(), 2);
        for c in &back.components {
            assert!(
                c.source.ends_with("resources/a.fmu"),
                "{}",
                c.source.display()
            );
            assert_eq!(std::fs::read(&c.source).unwrap(), b"not really an fmu");
        }
        assert_eq!(back.components[0].parameters.len(), 1);
        // a missing FMU is named
        std::fs::remove_file(d.path().join("fmus/a.fmu")).unwrap();
        let e = pack(&ssd, &out).unwrap_err().to_string();
        assert!(e.contains("a.fmu") && e.contains("build-fmus"), "{e}");
    }
}
