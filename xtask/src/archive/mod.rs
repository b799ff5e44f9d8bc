//! The archives the tasks write and read: the FMUs (what goes into one, byte for byte, what a
//! task takes out of a packed one, and the reference results a run of it adds:
//! `reference_results`) and the SSPs of the systems (`ssp`). Entry names, the GUID
//! rule and the fixed archive layout are written here once, below every task, so that packing
//! (`cargo xtask fmu`), running (`simulate`, `bench`) and the wine test agree on them.

mod read;
pub mod reference_results;
mod sources;
pub mod ssp;
mod write;

pub use read::{extract_binary, guid, read_entry, value_references, Extracted};
pub use sources::{FmuCrate, Texts, FMUS, ROAD_PROFILE, VALVE_CONTROLLER, VEHICLE_CARGO};
pub use write::{pack, write_archive, MODEL_DESCRIPTION_ENTRY};

/// The FMI version of an archive: the same binary serves both, under each one's folder names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    /// Its `fmiVersion`.
    pub fn version(self) -> &'static str {
        match self {
            Standard::Fmi2 => "2.0",
            Standard::Fmi3 => "3.0",
        }
    }
}

/// A platform an FMU carries a binary for (FMI 2.0.4, section 2.3; FMI 3.0, section 2.5.1.4).
/// FMI 2.0.4 names x86 platforms only and tells the others to use FMI 3.0's platform tuples;
/// docs/importers.md says which folder each standard uses and what importers look for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Platform {
    Linux64,
    Win64,
    LinuxAarch64,
    /// macOS on Intel.
    DarwinX86_64,
    /// macOS on Apple silicon.
    DarwinAarch64,
}

impl Platform {
    /// The folder below `binaries/` in an FMI 2.0 archive.
    pub fn name(self) -> &'static str {
        self.folder(Standard::Fmi2)
    }

    /// The folder below `binaries/` in an archive of `standard` (FMI 3.0's platform tuples).
    pub fn folder(self, standard: Standard) -> &'static str {
        match (self, standard) {
            (Platform::Linux64, Standard::Fmi2) => "linux64",
            (Platform::Win64, Standard::Fmi2) => "win64",
            (Platform::DarwinX86_64, Standard::Fmi2) => "darwin64",
            (Platform::Linux64, Standard::Fmi3) => "x86_64-linux",
            (Platform::Win64, Standard::Fmi3) => "x86_64-windows",
            (Platform::DarwinX86_64, Standard::Fmi3) => "x86_64-darwin",
            (Platform::LinuxAarch64, _) => "aarch64-linux",
            (Platform::DarwinAarch64, _) => "aarch64-darwin",
        }
    }

    /// The binary's file name: `<modelIdentifier>.so`, `.dll` or `.dylib`.
    pub fn file_name(self, model_identifier: &str) -> String {
        let extension = match self {
            Platform::Linux64 | Platform::LinuxAarch64 => "so",
            Platform::Win64 => "dll",
            Platform::DarwinX86_64 | Platform::DarwinAarch64 => "dylib",
        };
        format!("{model_identifier}.{extension}")
    }

    /// Where the binary of the FMU `model_identifier` sits inside its FMI 2.0 archive.
    pub fn binary_entry(self, model_identifier: &str) -> String {
        self.binary_entry_in(Standard::Fmi2, model_identifier)
    }

    /// Where the binary of the FMU `model_identifier` sits inside its archive of `standard`.
    pub fn binary_entry_in(self, standard: Standard, model_identifier: &str) -> String {
        format!("binaries/{}/{}", self.folder(standard), self.file_name(model_identifier))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_entries_follow_the_standard() {
        assert_eq!(Platform::Linux64.binary_entry("VehicleCargo"), "binaries/linux64/VehicleCargo.so");
        assert_eq!(Platform::Win64.binary_entry("RoadProfile"), "binaries/win64/RoadProfile.dll");
        assert_eq!(
            Platform::Linux64.binary_entry_in(Standard::Fmi3, "VehicleCargo"),
            "binaries/x86_64-linux/VehicleCargo.so"
        );
        assert_eq!(
            Platform::Win64.binary_entry_in(Standard::Fmi3, "VehicleCargo"),
            "binaries/x86_64-windows/VehicleCargo.dll"
        );
        let both =
            |platform: Platform| [Standard::Fmi2, Standard::Fmi3].map(|s| platform.binary_entry_in(s, "RoadProfile"));
        assert_eq!(both(Platform::LinuxAarch64), ["binaries/aarch64-linux/RoadProfile.so"; 2]);
        assert_eq!(
            both(Platform::DarwinX86_64),
            ["binaries/darwin64/RoadProfile.dylib", "binaries/x86_64-darwin/RoadProfile.dylib"]
        );
        assert_eq!(both(Platform::DarwinAarch64), ["binaries/aarch64-darwin/RoadProfile.dylib"; 2]);
    }
}
