//! What each FMU of the workspace is made from: its crate, its modelDescription source, and the
//! modelDescription.xml and documentation page rendered from them.
//!
//! They are rendered here with `fmi_codegen::fmi2::render`, exactly as the crate's build.rs renders
//! them, so the packer needs no compiled-in copy of any FMU crate but VehicleCargo (which xtask
//! links for its host and tests; linking RoadProfile too would clash on the exported fmi2*
//! symbols; so would linking ValveController).

use std::fs;
use std::path::{Path, PathBuf};

use super::{Platform, Standard};
use crate::{paths, Result};

/// One FMU crate of the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FmuCrate {
    /// `modelIdentifier`: the name of the binaries and of the archive.
    pub model_identifier: &'static str,
    /// The cargo package.
    pub package: &'static str,
    /// The crate's directory, relative to the workspace root ("" for the root crate).
    pub dir: &'static str,
    /// Its modelDescription source, relative to `dir`.
    pub model_description: &'static str,
    /// Files its documentation page shows, relative to the workspace root; packed beside
    /// documentation/index.html under their file names.
    pub documentation_files: &'static [&'static str],
    /// Whether its library exports FMI 3.0 too (and `cargo xtask fmu` packs an FMI 3.0 archive).
    pub fmi3: bool,
}

pub const VEHICLE_CARGO: FmuCrate = FmuCrate {
    model_identifier: "VehicleCargo",
    package: "vehicle-cargo",
    dir: "",
    model_description: "modelDescription/VehicleCargo.xml",
    documentation_files: &["docs/figures/model_side.svg", "docs/figures/model_rear.svg"],
    fmi3: true,
};

pub const ROAD_PROFILE: FmuCrate = FmuCrate {
    model_identifier: "RoadProfile",
    package: "road-profile",
    dir: "road-profile",
    model_description: "modelDescription/RoadProfile.xml",
    documentation_files: &[],
    fmi3: true,
};

pub const VALVE_CONTROLLER: FmuCrate = FmuCrate {
    model_identifier: "ValveController",
    package: "valve-controller",
    dir: "valve-controller",
    model_description: "modelDescription/ValveController.xml",
    documentation_files: &[],
    fmi3: true,
};

/// Every FMU `cargo xtask fmu` packs, in the order it packs them.
pub const FMUS: [FmuCrate; 3] = [VEHICLE_CARGO, ROAD_PROFILE, VALVE_CONTROLLER];

/// What an archive carries besides its binaries.
#[derive(Debug, Clone, PartialEq)]
pub struct Texts {
    pub guid: String,
    pub model_description: String,
    pub documentation: String,
    /// The files of `FmuCrate::documentation_files`: file name and contents.
    pub documentation_files: Vec<(String, Vec<u8>)>,
}

impl FmuCrate {
    fn root(&self) -> PathBuf {
        paths::workspace_root().join(self.dir)
    }

    /// The cdylib cargo builds for the host.
    pub fn library_name(&self) -> String {
        format!("lib{}.so", self.package.replace('-', "_"))
    }

    /// Where the Linux binary sits inside the archive (FMI 2.0, section 2.3).
    pub fn binary_entry(&self) -> String {
        Platform::Linux64.binary_entry(self.model_identifier)
    }

    pub fn fmu_path(&self) -> PathBuf {
        self.fmu_path_of(Standard::Fmi2)
    }

    /// `target/fmu/<id>.fmu` for FMI 2.0, `target/fmu/fmi3/<id>.fmu` for FMI 3.0.
    pub fn fmu_path_of(&self, standard: Standard) -> PathBuf {
        match standard {
            Standard::Fmi2 => paths::fmu_path_of(self.model_identifier),
            Standard::Fmi3 => paths::fmi3_fmu_path_of(self.model_identifier),
        }
    }

    /// The `version` of the crate's `[package]`, which build.rs puts into its XML.
    pub fn version(&self) -> Result<String> {
        let manifest = self.root().join("Cargo.toml");
        let text =
            fs::read_to_string(&manifest).map_err(|error| format!("cannot read {}: {error}", manifest.display()))?;
        package_version(&text).ok_or_else(|| format!("{}: no version in [package]", manifest.display()).into())
    }

    /// The FMI 2.0 modelDescription.xml and documentation page, as the crate's build.rs renders
    /// them.
    pub fn texts(&self) -> Result<Texts> {
        self.texts_in(Standard::Fmi2)
    }

    /// The modelDescription.xml of `standard` (FMI 3.0's translated from FMI 2.0's, as build.rs
    /// does) and the documentation page of that standard.
    pub fn texts_in(&self, standard: Standard) -> Result<Texts> {
        let root = self.root();
        let model_description = root.join(self.model_description);
        let documentation = root.join("modelDescription").join("documentation.html");
        let utf8 = |path: &Path| path.to_str().map(str::to_owned).ok_or(format!("{} is not UTF-8", path.display()));
        let (model_description, documentation) = (utf8(&model_description)?, utf8(&documentation)?);
        let sources =
            fmi_codegen::fmi2::Sources { model_description: &model_description, documentation: &documentation };
        let version = self.version()?;
        let (guid, model_description, documentation) = match standard {
            Standard::Fmi2 => {
                let g = fmi_codegen::fmi2::render(&sources, &version);
                (g.guid, g.model_description, g.documentation)
            }
            Standard::Fmi3 => {
                let r = fmi_codegen::fmi3::render_fmi3(&sources, &version);
                (r.guid, r.model_description, r.documentation)
            }
        };
        Ok(Texts { guid, model_description, documentation, documentation_files: self.documentation_files()? })
    }

    /// The files the documentation page shows, read from the workspace.
    fn documentation_files(&self) -> Result<Vec<(String, Vec<u8>)>> {
        let mut files = Vec::new();
        for relative in self.documentation_files {
            let path = paths::workspace_root().join(relative);
            let bytes = fs::read(&path).map_err(|error| format!("cannot read {}: {error}", path.display()))?;
            let name = path.file_name().and_then(|name| name.to_str()).ok_or("a documentation file without a name")?;
            files.push((name.to_owned(), bytes));
        }
        Ok(files)
    }
}

/// `version = "..."` of the `[package]` table of a Cargo.toml.
fn package_version(manifest: &str) -> Option<String> {
    let mut in_package = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            in_package = line == "[package]";
        } else if in_package {
            if let Some(value) = line.strip_prefix("version").map(str::trim_start).and_then(|l| l.strip_prefix('=')) {
                return Some(value.trim().trim_matches('"').to_owned());
            }
        }
    }
    None
}

/// VehicleCargo's texts as its build.rs rendered them into the linked crate.
#[cfg(test)]
pub(super) fn vehicle_cargo_texts() -> Texts {
    use vehicle_cargo::package::{DOCUMENTATION_HTML, GUID, MODEL_DESCRIPTION_XML};
    Texts {
        guid: GUID.to_owned(),
        model_description: MODEL_DESCRIPTION_XML.to_owned(),
        documentation: DOCUMENTATION_HTML.to_owned(),
        documentation_files: VEHICLE_CARGO.documentation_files().unwrap(),
    }
}

#[cfg(test)]
mod tests {
    use super::super::guid;
    use super::*;

    #[test]
    fn the_rendered_vehicle_cargo_texts_are_the_compiled_in_ones() {
        // The packer renders what build.rs rendered: the two paths cannot drift apart.
        assert_eq!(VEHICLE_CARGO.texts().unwrap(), vehicle_cargo_texts());
        assert_eq!(VEHICLE_CARGO.version().unwrap(), "0.1.0");
    }

    #[test]
    fn the_rendered_fmi3_description_is_the_compiled_in_one() {
        let texts = VEHICLE_CARGO.texts_in(Standard::Fmi3).unwrap();
        assert_eq!(texts.model_description, vehicle_cargo::package::MODEL_DESCRIPTION_XML_FMI3);
        assert!(texts.model_description.contains(&format!("instantiationToken=\"{}\"", texts.guid)));
    }

    #[test]
    fn road_profile_texts_render_with_its_identifier_and_a_derived_guid() {
        let texts = ROAD_PROFILE.texts().unwrap();
        assert!(texts.model_description.contains(r#"modelIdentifier="RoadProfile""#));
        assert_eq!(guid(&texts.model_description), Some(texts.guid.as_str()));
        assert_ne!(texts.guid, vehicle_cargo::package::GUID);
        assert!(texts.model_description.contains("<ModelStructure>"));
        assert!(texts.documentation.contains(&texts.guid));
        assert!(!texts.model_description.contains('@') && !texts.documentation.contains("@VARIABLES@"));
        assert_eq!(ROAD_PROFILE.binary_entry(), "binaries/linux64/RoadProfile.so");
        assert_eq!(ROAD_PROFILE.library_name(), "libroad_profile.so");
    }

    #[test]
    fn valve_controller_texts_render_with_its_identifier_dependencies_and_strategies() {
        let texts = VALVE_CONTROLLER.texts().unwrap();
        let xml = &texts.model_description;
        assert!(xml.contains(r#"modelIdentifier="ValveController""#));
        assert_eq!(guid(xml), Some(texts.guid.as_str()));
        assert_ne!(texts.guid, vehicle_cargo::package::GUID);
        assert_ne!(texts.guid, ROAD_PROFILE.texts().unwrap().guid);
        // Each valve depends directly on its own side's three inputs (1-based indices).
        assert!(xml.contains(r#"<Unknown index="7" dependencies="1 3 5"/>"#), "{xml}");
        assert!(xml.contains(r#"<Unknown index="8" dependencies="2 4 6"/>"#), "{xml}");
        for item in ["passiveOpen", "passiveClosed", "skyhook", "stateSwitched", "frequencySelective"] {
            assert!(xml.contains(&format!(r#"<Item name="{item}""#)), "{item}");
        }
        assert!(texts.documentation.contains(&texts.guid) && texts.documentation.contains("Karnopp"));
        assert!(!xml.contains('@') && !texts.documentation.contains("@VARIABLES@"));
        assert_eq!(VALVE_CONTROLLER.binary_entry(), "binaries/linux64/ValveController.so");
        assert_eq!(VALVE_CONTROLLER.library_name(), "libvalve_controller.so");
        assert_eq!(VALVE_CONTROLLER.version().unwrap(), "0.1.0");
    }

    #[test]
    fn the_companions_fmi3_descriptions_are_co_simulation_only_with_the_same_token_and_time() {
        for fmu in [ROAD_PROFILE, VALVE_CONTROLLER] {
            let (fmi2, fmi3) = (fmu.texts().unwrap(), fmu.texts_in(Standard::Fmi3).unwrap());
            let xml = &fmi3.model_description;
            assert_eq!(fmi3.guid, fmi2.guid);
            assert!(xml.contains(&format!("instantiationToken=\"{}\"", fmi2.guid)), "{xml}");
            let cs = format!(r#"<CoSimulation modelIdentifier="{}""#, fmu.model_identifier);
            assert!(xml.contains(&cs) && !xml.contains("<ModelExchange"), "{xml}");
            assert!(xml.contains(r#"hasEventMode="false""#) && !xml.contains("canInterpolateInputs"), "{xml}");
            let variables = fmi2.model_description.matches("<ScalarVariable").count();
            let time = format!(r#"<Float64 name="time" valueReference="{variables}" causality="independent""#);
            assert!(xml.contains(&time), "{xml}");
        }
    }

    #[test]
    fn package_versions_are_read_from_the_package_table() {
        let manifest = "[workspace]\nversion = \"9\"\n[package]\nname = \"x\"\nversion = \"1.2.3\"\n[dependencies]\n";
        assert_eq!(package_version(manifest).as_deref(), Some("1.2.3"));
        assert_eq!(package_version("[package]\nname = \"x\"\n"), None);
    }
}
