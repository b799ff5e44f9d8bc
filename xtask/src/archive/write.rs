//! Writing an FMU: a binary is packed only with the model description whose GUID it carries,
//! and the same contents always give the same bytes (fixed entry order, time stamp, system and
//! permissions), so that a rebuilt FMU differs only where its sources did.

use std::fs::{self, File};
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, System, ZipWriter};

use super::{FmuCrate, Platform, Standard, Texts};
use crate::Result;

pub const MODEL_DESCRIPTION_ENTRY: &str = "modelDescription.xml";
const DOCUMENTATION_ENTRY: &str = "documentation/index.html";

/// Writes the archive of `fmu` for `standard` at `path` (atomically: temp file, then rename)
/// and prints where it is. Refuses a binary that does not carry the GUID of the XML (it was
/// built from other sources than the ones rendered). `binary` is the linux64 library, `cross`
/// the cross-built ones that were built (`write_archive`).
pub fn pack(
    fmu: &FmuCrate,
    standard: Standard,
    texts: &Texts,
    binary: &[u8],
    cross: &[(Platform, &[u8])],
    path: &Path,
) -> Result<PathBuf> {
    for (platform, bytes) in [(Platform::Linux64, binary)].iter().chain(cross) {
        if !contains(bytes, texts.guid.as_bytes()) {
            return Err(format!(
                "the {} binary of {} does not carry the GUID {} of its rendered modelDescription",
                platform.folder(standard),
                fmu.model_identifier,
                texts.guid
            )
            .into());
        }
    }
    fs::create_dir_all(path.parent().expect("the FMU path has a directory"))?;
    // Named per process: two tasks packing at once must not rename each other's file away.
    let partial = path.with_extension(format!("fmu.{}.partial", std::process::id()));
    write_archive(File::create(&partial)?, fmu, standard, texts, binary, cross)?.sync_all()?;
    fs::rename(&partial, path)?;
    let platforms = [Platform::Linux64].into_iter().chain(cross.iter().map(|(platform, _)| *platform));
    let platforms = platforms.map(|platform| platform.folder(standard)).collect::<Vec<_>>().join(", ");
    println!("{} ({} bytes; binaries: {platforms})", path.display(), fs::metadata(path)?.len());
    Ok(path.to_owned())
}

fn contains(haystack: &[u8], needle: &[u8]) -> bool {
    !needle.is_empty() && haystack.windows(needle.len()).any(|window| window == needle)
}

/// Every entry's options but its permissions: deflated, with a fixed time stamp and system.
pub(super) fn entry_options() -> SimpleFileOptions {
    SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::DEFAULT)
        .system(System::Unix)
}

/// The archive's entries in a fixed order with a fixed time stamp, system and permissions, so
/// that nothing but the contents decides its bytes. `binary` is the linux64 library; each of
/// `cross` goes under its platform's folder after it, in the order given.
pub fn write_archive<W: Write + Seek>(
    sink: W,
    fmu: &FmuCrate,
    standard: Standard,
    texts: &Texts,
    binary: &[u8],
    cross: &[(Platform, &[u8])],
) -> Result<W> {
    let options = entry_options();
    let mut archive = ZipWriter::new(sink);
    let binaries = [(Platform::Linux64, binary)].into_iter().chain(cross.iter().copied());
    let binaries =
        binaries.map(|(platform, bytes)| (platform.binary_entry_in(standard, fmu.model_identifier), bytes, 0o755));
    let files =
        texts.documentation_files.iter().map(|(name, bytes)| (format!("documentation/{name}"), &bytes[..], 0o644));
    let entries = [(MODEL_DESCRIPTION_ENTRY.to_owned(), texts.model_description.as_bytes(), 0o644)]
        .into_iter()
        .chain(binaries)
        .chain([(DOCUMENTATION_ENTRY.to_owned(), texts.documentation.as_bytes(), 0o644)])
        .chain(files);
    for (name, contents, mode) in entries {
        archive.start_file(name, options.unix_permissions(mode))?;
        archive.write_all(contents)?;
    }
    Ok(archive.finish()?)
}

#[cfg(test)]
mod tests {
    use std::io::{Cursor, Read};

    use vehicle_cargo::package::{DOCUMENTATION_HTML, MODEL_DESCRIPTION_XML};
    use zip::ZipArchive;

    use super::super::sources::vehicle_cargo_texts;
    use super::super::{ROAD_PROFILE, VEHICLE_CARGO};
    use super::*;

    fn archive_bytes(binary: &[u8]) -> Result<Vec<u8>> {
        Ok(write_archive(Cursor::new(Vec::new()), &VEHICLE_CARGO, Standard::Fmi2, &vehicle_cargo_texts(), binary, &[])?
            .into_inner())
    }

    fn entry_names(bytes: Vec<u8>) -> Vec<String> {
        let mut archive = ZipArchive::new(Cursor::new(bytes)).unwrap();
        (0..archive.len()).map(|i| archive.by_index(i).unwrap().name().unwrap().into_owned()).collect()
    }

    fn binary_entry() -> String {
        VEHICLE_CARGO.binary_entry()
    }

    #[test]
    fn a_binary_without_the_guid_is_refused() {
        let texts = vehicle_cargo_texts();
        let path = VEHICLE_CARGO.fmu_path();
        let error =
            pack(&VEHICLE_CARGO, Standard::Fmi2, &texts, b"no guid in here", &[], &path).unwrap_err().to_string();
        assert!(error.contains("does not carry the GUID"), "{error}");
        assert!(contains(b"xx{abc}yy", b"{abc}") && !contains(b"xx", b""));
    }

    #[test]
    fn same_inputs_give_identical_archives() {
        let binary = b"\x7fELF not really a library".repeat(1000);
        assert_eq!(archive_bytes(&binary).unwrap(), archive_bytes(&binary).unwrap());
        assert_ne!(archive_bytes(&binary).unwrap(), archive_bytes(b"other").unwrap());
    }

    const FIGURES: [&str; 2] = ["documentation/model_side.svg", "documentation/model_rear.svg"];

    #[test]
    fn archive_holds_the_entries_in_order() {
        let binary = b"library bytes".to_vec();
        let mut archive = ZipArchive::new(Cursor::new(archive_bytes(&binary).unwrap())).unwrap();
        assert_eq!(
            entry_names(archive_bytes(&binary).unwrap()),
            [MODEL_DESCRIPTION_ENTRY, &binary_entry(), DOCUMENTATION_ENTRY, FIGURES[0], FIGURES[1]]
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
        // The page shows the figures it packs.
        for figure in FIGURES {
            let (svg, mode) = read(figure);
            assert!(svg.starts_with(b"<svg ") && mode == 0o644, "{figure}");
            let name = figure.trim_start_matches("documentation/");
            assert!(DOCUMENTATION_HTML.contains(&format!(r#"src="{name}""#)), "index.html does not show {name}");
        }
    }

    #[test]
    fn the_win64_dll_goes_after_the_linux_binary_and_the_bytes_stay_fixed() {
        let texts = vehicle_cargo_texts();
        let with_dll = || {
            write_archive(
                Cursor::new(Vec::new()),
                &VEHICLE_CARGO,
                Standard::Fmi2,
                &texts,
                b"elf",
                &[(Platform::Win64, b"MZ dll")],
            )
            .unwrap()
            .into_inner()
        };
        let dll_entry = Platform::Win64.binary_entry(VEHICLE_CARGO.model_identifier);
        assert_eq!(with_dll(), with_dll());
        assert_ne!(with_dll(), archive_bytes(b"elf").unwrap());
        assert_eq!(
            entry_names(with_dll()),
            [MODEL_DESCRIPTION_ENTRY, &binary_entry(), &dll_entry, DOCUMENTATION_ENTRY, FIGURES[0], FIGURES[1]]
        );
        let mut archive = ZipArchive::new(Cursor::new(with_dll())).unwrap();
        let mut entry = archive.by_name(&dll_entry).unwrap();
        assert_eq!(entry.unix_mode().unwrap() & 0o777, 0o755);
        let mut contents = Vec::new();
        entry.read_to_end(&mut contents).unwrap();
        assert_eq!(contents, b"MZ dll");
    }

    #[test]
    fn the_fmi3_archive_holds_the_fmi3_description_and_platform_tuples() {
        let texts = VEHICLE_CARGO.texts_in(Standard::Fmi3).unwrap();
        assert!(texts.model_description.contains(r#"fmiVersion="3.0""#));
        let cross: [(Platform, &[u8]); 4] = [
            (Platform::Win64, b"MZ"),
            (Platform::LinuxAarch64, b"elf"),
            (Platform::DarwinX86_64, b"macho"),
            (Platform::DarwinAarch64, b"macho"),
        ];
        let bytes = write_archive(Cursor::new(Vec::new()), &VEHICLE_CARGO, Standard::Fmi3, &texts, b"elf", &cross);
        assert_eq!(
            entry_names(bytes.unwrap().into_inner()),
            [
                MODEL_DESCRIPTION_ENTRY,
                "binaries/x86_64-linux/VehicleCargo.so",
                "binaries/x86_64-windows/VehicleCargo.dll",
                "binaries/aarch64-linux/VehicleCargo.so",
                "binaries/x86_64-darwin/VehicleCargo.dylib",
                "binaries/aarch64-darwin/VehicleCargo.dylib",
                DOCUMENTATION_ENTRY,
                "documentation/model_side.svg",
                "documentation/model_rear.svg",
            ]
        );
    }

    #[test]
    fn road_profile_archives_name_their_binaries_after_it() {
        let texts = ROAD_PROFILE.texts().unwrap();
        let cross: [(Platform, &[u8]); 4] = [
            (Platform::Win64, b"MZ"),
            (Platform::LinuxAarch64, b"elf"),
            (Platform::DarwinX86_64, b"macho"),
            (Platform::DarwinAarch64, b"macho"),
        ];
        let bytes =
            write_archive(Cursor::new(Vec::new()), &ROAD_PROFILE, Standard::Fmi2, &texts, b"elf", &cross).unwrap();
        assert_eq!(
            entry_names(bytes.into_inner()),
            [
                MODEL_DESCRIPTION_ENTRY,
                "binaries/linux64/RoadProfile.so",
                "binaries/win64/RoadProfile.dll",
                "binaries/aarch64-linux/RoadProfile.so",
                "binaries/darwin64/RoadProfile.dylib",
                "binaries/aarch64-darwin/RoadProfile.dylib",
                DOCUMENTATION_ENTRY
            ]
        );
    }
}
