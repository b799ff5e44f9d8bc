//! `cargo xtask fmu`: builds the release libraries of the workspace's FMUs and packs each with its
//! model description and documentation into `target/fmu/<modelIdentifier>.fmu` (VehicleCargo and
//! RoadProfile), byte for byte the same for the same sources; then packs the SSP of the two
//! (`ssp.rs`).
//!
//! The model description and documentation of each FMU are rendered here from the crate's
//! modelDescription sources with `fmi2::codegen::render`, exactly as its build.rs renders them,
//! so the packer needs no compiled-in copy of any FMU crate but VehicleCargo (which xtask links
//! for its host and tests; linking RoadProfile too would clash on the exported fmi2* symbols).
//! A packed binary must carry the GUID of the XML packed with it.

use std::fs::{self, File};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, System, ZipArchive, ZipWriter};

use crate::{command, paths, ssp, win64, Result};

pub const MODEL_DESCRIPTION_ENTRY: &str = "modelDescription.xml";
const DOCUMENTATION_ENTRY: &str = "documentation/index.html";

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
}

pub const VEHICLE_CARGO: FmuCrate = FmuCrate {
    model_identifier: "VehicleCargo",
    package: "vehicle-cargo",
    dir: "",
    model_description: "modelDescription/VehicleCargo.xml",
};

pub const ROAD_PROFILE: FmuCrate = FmuCrate {
    model_identifier: "RoadProfile",
    package: "road-profile",
    dir: "road-profile",
    model_description: "modelDescription/RoadProfile.xml",
};

/// Every FMU `cargo xtask fmu` packs, in the order it packs them.
pub const FMUS: [FmuCrate; 2] = [VEHICLE_CARGO, ROAD_PROFILE];

/// What an archive carries besides its binaries.
#[derive(Debug, Clone, PartialEq)]
pub struct Texts {
    pub guid: String,
    pub model_description: String,
    pub documentation: String,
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
        format!("binaries/linux64/{}.so", self.model_identifier)
    }

    pub fn fmu_path(&self) -> PathBuf {
        paths::fmu_path_of(self.model_identifier)
    }

    /// The `version` of the crate's `[package]`, which build.rs puts into its XML.
    pub fn version(&self) -> Result<String> {
        let manifest = self.root().join("Cargo.toml");
        let text =
            fs::read_to_string(&manifest).map_err(|error| format!("cannot read {}: {error}", manifest.display()))?;
        package_version(&text).ok_or_else(|| format!("{}: no version in [package]", manifest.display()).into())
    }

    /// The modelDescription.xml and documentation page, rendered as the crate's build.rs does.
    pub fn texts(&self) -> Result<Texts> {
        let root = self.root();
        let model_description = root.join(self.model_description);
        let documentation = root.join("modelDescription").join("documentation.html");
        let utf8 = |path: &Path| path.to_str().map(str::to_owned).ok_or(format!("{} is not UTF-8", path.display()));
        let (model_description, documentation) = (utf8(&model_description)?, utf8(&documentation)?);
        let sources = fmi2::codegen::Sources { model_description: &model_description, documentation: &documentation };
        let generated = fmi2::codegen::render(&sources, &self.version()?);
        Ok(Texts {
            guid: generated.guid,
            model_description: generated.model_description,
            documentation: generated.documentation,
        })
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

/// Where VehicleCargo's Linux binary sits inside its archive.
pub fn binary_entry() -> String {
    VEHICLE_CARGO.binary_entry()
}

/// `cargo xtask fmu [--require win64]`.
pub fn run(args: &[String]) -> Result<()> {
    build_with(win64::Requirement::from_args(args)?).map(drop)
}

/// Builds and packs the FMUs with their win64 binaries when the cross toolchain is installed;
/// returns VehicleCargo's.
pub fn build() -> Result<PathBuf> {
    build_with(win64::Requirement::IfAvailable)
}

/// Builds the release libraries (and the win64 DLLs, see `win64::build_if_possible`), writes
/// every archive of `FMUS` (atomically: temp file, then rename) and prints its path and size,
/// then packs the SSP. Returns the path of VehicleCargo's FMU.
pub fn build_with(requirement: win64::Requirement) -> Result<PathBuf> {
    let mut cargo = command::cargo();
    cargo.arg("build").arg("--release");
    for fmu in FMUS {
        cargo.args(["-p", fmu.package]);
    }
    command::run(cargo.arg("--lib"))?;
    let packages = FMUS.map(|fmu| fmu.package);
    let dlls = win64::build_if_possible(requirement, &packages)?;
    let mut packed = Vec::new();
    for (i, fmu) in FMUS.iter().enumerate() {
        let library_path = paths::target_dir().join("release").join(fmu.library_name());
        let binary =
            fs::read(&library_path).map_err(|error| format!("cannot read {}: {error}", library_path.display()))?;
        let dll = dlls.as_ref().map(|dlls| dlls[i].as_slice());
        packed.push(pack(fmu, &fmu.texts()?, &binary, dll)?);
    }
    ssp::pack(&packed)?;
    Ok(packed.swap_remove(0))
}

/// Writes the archive of `fmu` and prints where it is. Refuses a binary that does not carry
/// the GUID of the XML (it was built from other sources than the ones rendered).
pub fn pack(fmu: &FmuCrate, texts: &Texts, binary: &[u8], dll: Option<&[u8]>) -> Result<PathBuf> {
    for (platform, bytes) in [("linux64", Some(binary)), ("win64", dll)] {
        if let Some(bytes) = bytes {
            if !contains(bytes, texts.guid.as_bytes()) {
                return Err(format!(
                    "the {platform} binary of {} does not carry the GUID {} of its rendered modelDescription",
                    fmu.model_identifier, texts.guid
                )
                .into());
            }
        }
    }
    let path = fmu.fmu_path();
    fs::create_dir_all(path.parent().expect("the FMU path has a directory"))?;
    // Named per process: two tasks packing at once must not rename each other's file away.
    let partial = path.with_extension(format!("fmu.{}.partial", std::process::id()));
    write_archive(File::create(&partial)?, fmu, texts, binary, dll)?.sync_all()?;
    fs::rename(&partial, &path)?;
    let platforms = if dll.is_some() { "linux64, win64" } else { "linux64" };
    println!("{} ({} bytes; binaries: {platforms})", path.display(), fs::metadata(&path)?.len());
    Ok(path)
}

fn contains(haystack: &[u8], needle: &[u8]) -> bool {
    !needle.is_empty() && haystack.windows(needle.len()).any(|window| window == needle)
}

/// The archive's entries in a fixed order with a fixed time stamp, system and permissions, so
/// that nothing but the contents decides its bytes. `win64` is the DLL, when it was built.
pub fn write_archive<W: Write + Seek>(
    sink: W,
    fmu: &FmuCrate,
    texts: &Texts,
    binary: &[u8],
    win64: Option<&[u8]>,
) -> Result<W> {
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::DEFAULT)
        .system(System::Unix);
    let mut archive = ZipWriter::new(sink);
    let entries = [
        Some((MODEL_DESCRIPTION_ENTRY.to_owned(), texts.model_description.as_bytes(), 0o644)),
        Some((fmu.binary_entry(), binary, 0o755)),
        win64.map(|dll| (win64::binary_entry_of(fmu.model_identifier), dll, 0o755)),
        Some((DOCUMENTATION_ENTRY.to_owned(), texts.documentation.as_bytes(), 0o644)),
    ];
    for (name, contents, mode) in entries.into_iter().flatten() {
        archive.start_file(name, options.unix_permissions(mode))?;
        archive.write_all(contents)?;
    }
    Ok(archive.finish()?)
}

/// The contents of one entry of the FMU at `fmu`.
pub fn read_entry(fmu: &Path, name: &str) -> Result<Vec<u8>> {
    let mut archive = ZipArchive::new(File::open(fmu)?)?;
    let mut entry = archive.by_name(name).map_err(|error| format!("{}: no entry {name}: {error}", fmu.display()))?;
    let mut contents = Vec::new();
    entry.read_to_end(&mut contents)?;
    Ok(contents)
}

/// The `guid` attribute of a model description (it is on the root element only).
pub fn guid(model_description: &str) -> Option<&str> {
    let start = model_description.find(" guid=\"")? + " guid=\"".len();
    let length = model_description[start..].find('"')?;
    Some(&model_description[start..start + length])
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use vehicle_cargo::package::{DOCUMENTATION_HTML, MODEL_DESCRIPTION_XML};

    use super::*;

    fn vehicle_cargo_texts() -> Texts {
        Texts {
            guid: vehicle_cargo::package::GUID.to_owned(),
            model_description: MODEL_DESCRIPTION_XML.to_owned(),
            documentation: DOCUMENTATION_HTML.to_owned(),
        }
    }

    fn archive_bytes(binary: &[u8]) -> Result<Vec<u8>> {
        Ok(write_archive(Cursor::new(Vec::new()), &VEHICLE_CARGO, &vehicle_cargo_texts(), binary, None)?.into_inner())
    }

    fn entry_names(bytes: Vec<u8>) -> Vec<String> {
        let mut archive = ZipArchive::new(Cursor::new(bytes)).unwrap();
        (0..archive.len()).map(|i| archive.by_index(i).unwrap().name().unwrap().into_owned()).collect()
    }

    #[test]
    fn the_rendered_vehicle_cargo_texts_are_the_compiled_in_ones() {
        // The packer renders what build.rs rendered: the two paths cannot drift apart.
        assert_eq!(VEHICLE_CARGO.texts().unwrap(), vehicle_cargo_texts());
        assert_eq!(VEHICLE_CARGO.version().unwrap(), "0.1.0");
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
    fn package_versions_are_read_from_the_package_table() {
        let manifest = "[workspace]\nversion = \"9\"\n[package]\nname = \"x\"\nversion = \"1.2.3\"\n[dependencies]\n";
        assert_eq!(package_version(manifest).as_deref(), Some("1.2.3"));
        assert_eq!(package_version("[package]\nname = \"x\"\n"), None);
    }

    #[test]
    fn a_binary_without_the_guid_is_refused() {
        let texts = vehicle_cargo_texts();
        let error = pack(&VEHICLE_CARGO, &texts, b"no guid in here", None).unwrap_err().to_string();
        assert!(error.contains("does not carry the GUID"), "{error}");
        assert!(contains(b"xx{abc}yy", b"{abc}") && !contains(b"xx", b""));
    }

    #[test]
    fn same_inputs_give_identical_archives() {
        let binary = b"\x7fELF not really a library".repeat(1000);
        assert_eq!(archive_bytes(&binary).unwrap(), archive_bytes(&binary).unwrap());
        assert_ne!(archive_bytes(&binary).unwrap(), archive_bytes(b"other").unwrap());
    }

    #[test]
    fn archive_holds_the_three_entries_in_order() {
        let binary = b"library bytes".to_vec();
        let mut archive = ZipArchive::new(Cursor::new(archive_bytes(&binary).unwrap())).unwrap();
        assert_eq!(
            entry_names(archive_bytes(&binary).unwrap()),
            [MODEL_DESCRIPTION_ENTRY, &binary_entry(), DOCUMENTATION_ENTRY]
        );
        let mut read = |name: &str| {
            let mut entry = archive.by_name(name).unwrap();
            assert_eq!(entry.compression(), CompressionMethod::Deflated);
            let mode = entry.unix_mode().unwrap() & 0o777;
            let mut contents = Vec::new();
            entry.read_to_end(&mut contents).unwrap();
            (contents, mode)
        };
        assert_eq!(read(&binary_entry()), (binary, 0o755));
        assert_eq!(read(MODEL_DESCRIPTION_ENTRY), (MODEL_DESCRIPTION_XML.as_bytes().to_vec(), 0o644));
        assert_eq!(read(DOCUMENTATION_ENTRY).0, DOCUMENTATION_HTML.as_bytes());
    }

    #[test]
    fn the_win64_dll_goes_after_the_linux_binary_and_the_bytes_stay_fixed() {
        let texts = vehicle_cargo_texts();
        let with_dll = || {
            write_archive(Cursor::new(Vec::new()), &VEHICLE_CARGO, &texts, b"elf", Some(b"MZ dll"))
                .unwrap()
                .into_inner()
        };
        assert_eq!(with_dll(), with_dll());
        assert_ne!(with_dll(), archive_bytes(b"elf").unwrap());
        assert_eq!(
            entry_names(with_dll()),
            [MODEL_DESCRIPTION_ENTRY, &binary_entry(), &win64::binary_entry(), DOCUMENTATION_ENTRY]
        );
        let mut archive = ZipArchive::new(Cursor::new(with_dll())).unwrap();
        let mut entry = archive.by_name(&win64::binary_entry()).unwrap();
        assert_eq!(entry.unix_mode().unwrap() & 0o777, 0o755);
        let mut contents = Vec::new();
        entry.read_to_end(&mut contents).unwrap();
        assert_eq!(contents, b"MZ dll");
    }

    #[test]
    fn road_profile_archives_name_their_binaries_after_it() {
        let texts = ROAD_PROFILE.texts().unwrap();
        let bytes = write_archive(Cursor::new(Vec::new()), &ROAD_PROFILE, &texts, b"elf", Some(b"MZ")).unwrap();
        assert_eq!(
            entry_names(bytes.into_inner()),
            [
                MODEL_DESCRIPTION_ENTRY,
                "binaries/linux64/RoadProfile.so",
                "binaries/win64/RoadProfile.dll",
                DOCUMENTATION_ENTRY
            ]
        );
    }

    #[test]
    fn guid_is_read_from_the_root_element() {
        let xml = r#"<?xml version="1.0"?><fmiModelDescription fmiVersion="2.0" guid="{abc-1}" x="y">"#;
        assert_eq!(guid(xml), Some("{abc-1}"));
        assert_eq!(guid("<fmiModelDescription/>"), None);
        assert_eq!(guid(MODEL_DESCRIPTION_XML), Some(vehicle_cargo::package::GUID));
    }
}
