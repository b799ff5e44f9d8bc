//! `cargo xtask fmu`: builds the release libraries of the workspace's FMUs (and their win64,
//! aarch64-linux and macOS binaries when the cross toolchains are installed) and packs each into `target/fmu/<modelIdentifier>.fmu`
//! (VehicleCargo, RoadProfile and ValveController; the FMI 3.0 archive of each of the same
//! binaries into `target/fmu/fmi3/<modelIdentifier>.fmu`), each with the reference results of a run
//! of it (FMI-LS-REF), then the SSPs of the systems: road_truck
//! (VehicleCargo and RoadProfile) and semi_active (the three). Most other tasks start with `build`.

use std::fs;
use std::path::{Path, PathBuf};

use crate::archive::{self, FmuCrate, Platform, Standard, FMUS};
use crate::tasks::cross;
use crate::{command, paths, Result};

/// `cargo xtask fmu [--require NAME]...`.
pub fn run(args: &[String]) -> Result<()> {
    build_with(&cross::Requirements::from_args(args)?).map(drop)
}

/// Builds and packs the FMUs with the cross-built binaries whose toolchains are installed;
/// returns VehicleCargo's.
pub fn build() -> Result<PathBuf> {
    build_with(&cross::Requirements::default())
}

/// Builds the release libraries (and the cross-built ones, see `cross::build_if_possible`), writes
/// every archive of `FMUS` (atomically: temp file, then rename) and prints its path and size,
/// adds the reference results of a run of each (`archive::reference_results`), then packs each SSP of `ssp::SYSTEMS` from the FMUs it names. Returns the path of
/// VehicleCargo's FMU.
pub fn build_with(requirements: &cross::Requirements) -> Result<PathBuf> {
    build_libraries(&FMUS)?;
    let built = cross::build_if_possible(requirements, &FMUS)?;
    let mut packed = Vec::new();
    for (i, fmu) in FMUS.iter().enumerate() {
        let cross = built.of(i);
        if fmu.fmi3 {
            pack_built(fmu, Standard::Fmi3, &cross, &fmu.fmu_path_of(Standard::Fmi3))?;
        }
        packed.push(pack_built(fmu, Standard::Fmi2, &cross, &fmu.fmu_path())?);
    }
    for standard in [Standard::Fmi2, Standard::Fmi3] {
        archive::reference_results::add(standard)?;
    }
    for system in archive::ssp::SYSTEMS {
        let fmus: Vec<PathBuf> = FMUS
            .iter()
            .zip(&packed)
            .filter(|(fmu, _)| system.fmus.contains(fmu))
            .map(|(_, path)| path.clone())
            .collect();
        system.pack(&fmus)?;
    }
    Ok(packed.swap_remove(0))
}

/// `cargo build --release --lib` of the crates of `fmus`, for the host, in one cargo run.
pub fn build_libraries(fmus: &[FmuCrate]) -> Result<()> {
    let mut cargo = command::cargo();
    cargo.arg("build").arg("--release");
    for fmu in fmus {
        cargo.args(["-p", fmu.package]);
    }
    command::run(cargo.arg("--lib"))
}

/// Packs `fmu` from its release library (`build_libraries`) and its rendered texts, with the
/// `cross` binaries beside it, as an archive of `standard` at `path`; returns it.
pub fn pack_built(fmu: &FmuCrate, standard: Standard, cross: &[(Platform, &[u8])], path: &Path) -> Result<PathBuf> {
    let library_path = paths::target_dir().join("release").join(fmu.library_name());
    let binary = fs::read(&library_path).map_err(|error| format!("cannot read {}: {error}", library_path.display()))?;
    archive::pack(fmu, standard, &fmu.texts_in(standard)?, &binary, cross, path)
}
