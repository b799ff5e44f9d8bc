//! Reading a packed FMU the way an importer does: its entries, the GUID of its model
//! description, and a binary written out to be loaded. `simulate`, `bench` and the wine test
//! run what was packed, not what cargo left in target/release.

use std::fs::{self, File};
use std::io::Read;
use std::path::{Path, PathBuf};

use zip::ZipArchive;

use super::{Platform, Standard, MODEL_DESCRIPTION_ENTRY};
use crate::Result;

/// The contents of one entry of the FMU at `fmu`.
pub fn read_entry(fmu: &Path, name: &str) -> Result<Vec<u8>> {
    let mut archive = ZipArchive::new(File::open(fmu)?)?;
    let mut entry = archive.by_name(name).map_err(|error| format!("{}: no entry {name}: {error}", fmu.display()))?;
    let mut contents = Vec::new();
    entry.read_to_end(&mut contents)?;
    Ok(contents)
}

/// The GUID of a model description: FMI 2.0's `guid`, FMI 3.0's `instantiationToken` (both are
/// on the root element only).
pub fn guid(model_description: &str) -> Option<&str> {
    ["guid", "instantiationToken"].into_iter().find_map(|key| attribute(model_description, key))
}

/// The value of the first ` key="…"` in `text`.
fn attribute<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    let key = format!(" {key}=\"");
    let start = text.find(&key)? + key.len();
    Some(&text[start..start + text[start..].find('"')?])
}

/// `(name, valueReference)` of every variable of a model description, in file order: FMI 2.0's
/// ScalarVariables, or FMI 3.0's typed elements (`<Float64 …>`, `<Enumeration …>`) of
/// ModelVariables, told from their children (Dimension, Alias, Start) by having both attributes.
pub fn value_references(model_description: &str) -> Result<Vec<(String, u32)>> {
    let entry = |tag: &str| -> Result<(String, u32)> {
        let name = attribute(tag, "name").ok_or("a ScalarVariable without a name")?;
        let vr = attribute(tag, "valueReference")
            .and_then(|vr| vr.parse().ok())
            .ok_or_else(|| format!("{name} has no valueReference"))?;
        Ok((name.to_owned(), vr))
    };
    let head = |chunk: &str| chunk[..chunk.find('>').unwrap_or(chunk.len())].to_owned();
    if attribute(model_description, "fmiVersion").is_some_and(|v| v.starts_with('3')) {
        let start = model_description.find("<ModelVariables>").ok_or("no ModelVariables")?;
        let end = model_description[start..].find("</ModelVariables>").ok_or("ModelVariables not closed")? + start;
        return model_description[start..end]
            .split('<')
            .skip(1)
            .map(head)
            .filter(|tag| attribute(tag, "name").is_some() && attribute(tag, "valueReference").is_some())
            .map(|tag| entry(&tag))
            .collect();
    }
    model_description.split("<ScalarVariable").skip(1).map(|chunk| entry(&head(chunk))).collect()
}

/// A binary taken out of a packed FMU, and the GUID to instantiate it with.
#[derive(Debug, Clone, PartialEq)]
pub struct Extracted {
    pub binary: PathBuf,
    pub guid: String,
}

/// Writes the `platform` binary of the FMU `model_identifier` packed at `fmu` (an FMI 2.0 or 3.0
/// archive: its model description says which) to `dir/<file name in the archive>` (creating
/// `dir`) and reads the GUID (or instantiation token) of its model description.
pub fn extract_binary(fmu: &Path, model_identifier: &str, platform: Platform, dir: &Path) -> Result<Extracted> {
    fs::create_dir_all(dir)?;
    let model_description = String::from_utf8(read_entry(fmu, MODEL_DESCRIPTION_ENTRY)?)?;
    let standard = match attribute(&model_description, "fmiVersion") {
        Some(version) if version.starts_with('3') => Standard::Fmi3,
        _ => Standard::Fmi2,
    };
    let binary = dir.join(platform.file_name(model_identifier));
    fs::write(&binary, read_entry(fmu, &platform.binary_entry_in(standard, model_identifier))?)?;
    let guid = guid(&model_description).ok_or("the FMU's modelDescription.xml has no guid")?.to_owned();
    Ok(Extracted { binary, guid })
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use vehicle_cargo::package::MODEL_DESCRIPTION_XML;

    use super::super::sources::vehicle_cargo_texts;
    use super::super::{write_archive, Standard, VEHICLE_CARGO};
    use super::*;

    #[test]
    fn guid_is_read_from_the_root_element() {
        let xml = r#"<?xml version="1.0"?><fmiModelDescription fmiVersion="2.0" guid="{abc-1}" x="y">"#;
        assert_eq!(guid(xml), Some("{abc-1}"));
        assert_eq!(guid("<fmiModelDescription/>"), None);
        assert_eq!(guid(MODEL_DESCRIPTION_XML), Some(vehicle_cargo::package::GUID));
    }

    #[test]
    fn value_references_are_the_compiled_in_table() {
        let table = value_references(MODEL_DESCRIPTION_XML).unwrap();
        let compiled: Vec<(String, u32)> =
            vehicle_cargo::package::VARIABLES.iter().map(|v| (v.name.to_owned(), v.vr)).collect();
        assert_eq!(table, compiled);
        let fmi3 = fmi_codegen::fmi3::translate(MODEL_DESCRIPTION_XML);
        let table3 = value_references(&fmi3).unwrap();
        // FMI 2.0's names and references first, then FMI 3.0's own: time, the event indicators.
        assert_eq!(table3[..table.len()], table[..], "the same names and references");
        assert_eq!(table3[table.len()], ("time".to_owned(), table.len() as u32), "FMI 3.0 adds time");
        assert!(table3[table.len() + 1..].iter().all(|(n, _)| n.starts_with("contact_")), "{table3:?}");
        assert_eq!(guid(&fmi3), Some(vehicle_cargo::package::GUID));
        assert!(value_references(r#"<ScalarVariable valueReference="0">"#).is_err());
        assert!(value_references(r#"<ScalarVariable name="x" valueReference="-1">"#).is_err());
    }

    #[test]
    fn a_binary_is_extracted_with_the_guid_of_its_archive() {
        let dir = std::env::temp_dir().join(format!("xtask-extract-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let fmu = dir.join("VehicleCargo.fmu");
        let archive = write_archive(
            Cursor::new(Vec::new()),
            &VEHICLE_CARGO,
            Standard::Fmi2,
            &vehicle_cargo_texts(),
            b"elf",
            &[(Platform::Win64, b"MZ")],
        );
        fs::write(&fmu, archive.unwrap().into_inner()).unwrap();
        let out = dir.join("out");
        let extracted = extract_binary(&fmu, "VehicleCargo", Platform::Win64, &out).unwrap();
        assert_eq!(
            extracted,
            Extracted { binary: out.join("VehicleCargo.dll"), guid: vehicle_cargo::package::GUID.into() }
        );
        assert_eq!(fs::read(&extracted.binary).unwrap(), b"MZ");
        assert!(extract_binary(&fmu, "RoadProfile", Platform::Linux64, &out).is_err());
        fs::remove_dir_all(&dir).unwrap();
    }
}
