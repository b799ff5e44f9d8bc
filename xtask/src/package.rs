//! `cargo xtask fmu`: builds the release library and packs it with the model description and the
//! documentation into `target/fmu/VehicleCargo.fmu`, byte for byte the same for the same sources.

use std::fs::{self, File};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use vehicle_cargo::package::{DOCUMENTATION_HTML, MODEL_DESCRIPTION_XML, MODEL_IDENTIFIER};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, System, ZipArchive, ZipWriter};

use crate::{command, paths, win64, Result};

pub const MODEL_DESCRIPTION_ENTRY: &str = "modelDescription.xml";
const DOCUMENTATION_ENTRY: &str = "documentation/index.html";

/// Where the Linux binary sits inside the archive (FMI 2.0, section 2.3).
pub fn binary_entry() -> String {
    format!("binaries/linux64/{MODEL_IDENTIFIER}.so")
}

/// `cargo xtask fmu [--require win64]`.
pub fn run(args: &[String]) -> Result<()> {
    build_with(win64::Requirement::from_args(args)?).map(drop)
}

/// Builds and packs the FMU with the win64 binary when its cross toolchain is installed.
pub fn build() -> Result<PathBuf> {
    build_with(win64::Requirement::IfAvailable)
}

/// Builds the release library (and the win64 DLL, see `win64::build_if_possible`), writes the
/// archive (atomically: temp file, then rename) and prints its path and size.
pub fn build_with(requirement: win64::Requirement) -> Result<PathBuf> {
    command::run(command::cargo().args(["build", "--release", "-p", "vehicle-cargo", "--lib"]))?;
    let library_path = paths::target_dir().join("release").join("libvehicle_cargo.so");
    let binary = fs::read(&library_path).map_err(|error| format!("cannot read {}: {error}", library_path.display()))?;
    let dll = win64::build_if_possible(requirement)?;
    let fmu = paths::fmu_path();
    fs::create_dir_all(fmu.parent().expect("the FMU path has a directory"))?;
    // Named per process: two tasks packing at once must not rename each other's file away.
    let partial = fmu.with_extension(format!("fmu.{}.partial", std::process::id()));
    write_archive(File::create(&partial)?, &binary, dll.as_deref())?.sync_all()?;
    fs::rename(&partial, &fmu)?;
    let platforms = if dll.is_some() { "linux64, win64" } else { "linux64" };
    println!("{} ({} bytes; binaries: {platforms})", fmu.display(), fs::metadata(&fmu)?.len());
    Ok(fmu)
}

/// The archive's entries in a fixed order with a fixed time stamp, system and permissions, so
/// that nothing but the contents decides its bytes. `win64` is the DLL, when it was built.
pub fn write_archive<W: Write + Seek>(sink: W, binary: &[u8], win64: Option<&[u8]>) -> Result<W> {
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::DEFAULT)
        .system(System::Unix);
    let mut archive = ZipWriter::new(sink);
    let entries = [
        Some((MODEL_DESCRIPTION_ENTRY.to_owned(), MODEL_DESCRIPTION_XML.as_bytes(), 0o644)),
        Some((binary_entry(), binary, 0o755)),
        win64.map(|dll| (win64::binary_entry(), dll, 0o755)),
        Some((DOCUMENTATION_ENTRY.to_owned(), DOCUMENTATION_HTML.as_bytes(), 0o644)),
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

    use super::*;

    fn archive_bytes(binary: &[u8]) -> Result<Vec<u8>> {
        Ok(write_archive(Cursor::new(Vec::new()), binary, None)?.into_inner())
    }

    fn entry_names(bytes: Vec<u8>) -> Vec<String> {
        let mut archive = ZipArchive::new(Cursor::new(bytes)).unwrap();
        (0..archive.len()).map(|i| archive.by_index(i).unwrap().name().unwrap().into_owned()).collect()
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
        let with_dll = || write_archive(Cursor::new(Vec::new()), b"elf", Some(b"MZ dll")).unwrap().into_inner();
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
    fn guid_is_read_from_the_root_element() {
        let xml = r#"<?xml version="1.0"?><fmiModelDescription fmiVersion="2.0" guid="{abc-1}" x="y">"#;
        assert_eq!(guid(xml), Some("{abc-1}"));
        assert_eq!(guid("<fmiModelDescription/>"), None);
        assert_eq!(guid(MODEL_DESCRIPTION_XML), Some(vehicle_cargo::package::GUID));
    }
}
