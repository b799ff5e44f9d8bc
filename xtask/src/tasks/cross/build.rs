//! The cross build: the release libraries of the FMU crates for every foreign target whose
//! toolchain is installed, in one run of Debian's cargo with std built from its source
//! (`-Zbuild-std`, allowed by `RUSTC_BOOTSTRAP=1`), from the same sources and features as the
//! Linux binaries, into a target directory of their own (target/cross) so that it never
//! invalidates the host build. Each library is checked (`Group::inspect`) before it is packed.

use std::fs;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use super::toolchain::{DEBIAN_CARGO, DEBIAN_RUSTC};
use super::{aarch64, darwin, unavailable, win64, Group, Requirements};
use crate::archive::{FmuCrate, Platform, Standard};
use crate::{command, paths, Result};

/// The cross-built libraries of each FMU crate, in the order of the crates given.
#[derive(Debug, Default)]
pub struct Built {
    libraries: Vec<Vec<(Platform, Vec<u8>)>>,
}

impl Built {
    /// The libraries of the `index`th crate, each with its platform, in build order.
    pub fn of(&self, index: usize) -> Vec<(Platform, &[u8])> {
        self.libraries.get(index).map_or_else(Vec::new, |libraries| {
            libraries.iter().map(|(platform, bytes)| (*platform, bytes.as_slice())).collect()
        })
    }
}

/// Builds and checks the libraries of `fmus` for every group whose toolchain is installed;
/// a group whose toolchain is missing is left out with a message, or is an error when
/// `requirements` require it.
pub fn build_if_possible(requirements: &Requirements, fmus: &[FmuCrate]) -> Result<Built> {
    let mut groups = Vec::new();
    for group in Group::ALL {
        match group.toolchain() {
            Ok(()) => groups.push(group),
            Err(reason) => {
                let without = "not built, the FMUs carry no binary for it";
                unavailable(group, requirements.of(group), without, &format!("not buildable: {reason}"))?
            }
        }
    }
    let mut built = Built { libraries: vec![Vec::new(); fmus.len()] };
    if groups.is_empty() {
        return Ok(built);
    }
    let packages: Vec<&str> = fmus.iter().map(|fmu| fmu.package).collect();
    let target_dir = build(&groups, &packages)?;
    for group in groups {
        for &(platform, triple) in group.targets() {
            for (libraries, fmu) in built.libraries.iter_mut().zip(fmus) {
                let library = target_dir.join(triple).join("release").join(library_file(platform, fmu.package));
                let report = group.inspect(platform, &library, fmu)?;
                eprintln!("{}: {} {report}", platform.folder(Standard::Fmi3), library.display());
                let bytes =
                    fs::read(&library).map_err(|error| format!("cannot read {}: {error}", library.display()))?;
                libraries.push((platform, bytes));
            }
        }
    }
    Ok(built)
}

/// The file cargo writes for the cdylib of `package` on `platform`.
fn library_file(platform: Platform, package: &str) -> String {
    let name = package.replace('-', "_");
    match platform {
        Platform::Win64 => format!("{name}.dll"),
        Platform::Linux64 | Platform::LinuxAarch64 => format!("lib{name}.so"),
        Platform::DarwinX86_64 | Platform::DarwinAarch64 => format!("lib{name}.dylib"),
    }
}

/// One cargo run for every target of `groups`; returns the target directory.
fn build(groups: &[Group], packages: &[&str]) -> Result<PathBuf> {
    let target_dir = paths::target_dir().join("cross");
    let started = Instant::now();
    let mut cargo = Command::new(DEBIAN_CARGO);
    cargo.arg("build");
    for package in packages {
        cargo.args(["-p", package]);
    }
    cargo.args(["--release", "--lib", "-Zbuild-std=std,panic_abort"]);
    let mut triples = Vec::new();
    for &group in groups {
        for &(_, triple) in group.targets() {
            let (linker, rustflags) = match group {
                Group::Win64 => (PathBuf::from(win64::LINKER), win64::RUSTFLAGS),
                Group::Aarch64Linux => (PathBuf::from(aarch64::LINKER), ""),
                Group::Darwin => (darwin::linker(triple, &target_dir)?, darwin::RUSTFLAGS),
            };
            let variable = format!("CARGO_TARGET_{}", triple.to_uppercase().replace('-', "_"));
            cargo.args(["--target", triple]).env(format!("{variable}_LINKER"), linker);
            // With --target these reach the libraries and their dependencies only, not build
            // scripts.
            cargo.env(format!("{variable}_RUSTFLAGS"), rustflags);
            triples.push(triple);
        }
    }
    cargo
        .arg("--target-dir")
        .arg(&target_dir)
        .current_dir(paths::workspace_root())
        .env("RUSTC", DEBIAN_RUSTC)
        .env("RUSTC_BOOTSTRAP", "1")
        .envs(darwin::environment(&target_dir));
    // Whatever the outer (rustup) cargo or the user set for the host build stays out: any of
    // these would override the per-target flags.
    for variable in [
        "RUSTFLAGS",
        "CARGO_ENCODED_RUSTFLAGS",
        "CARGO_BUILD_RUSTFLAGS",
        "RUSTC_WRAPPER",
        "RUSTC_WORKSPACE_WRAPPER",
        "CARGO_BUILD_TARGET",
        "CARGO_TARGET_DIR",
        "CARGO",
    ] {
        cargo.env_remove(variable);
    }
    command::run(&mut cargo)?;
    eprintln!("cross build of {} finished in {:.1} s", triples.join(", "), started.elapsed().as_secs_f64());
    Ok(target_dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn library_files_follow_each_platform() {
        assert_eq!(library_file(Platform::Win64, "road-profile"), "road_profile.dll");
        assert_eq!(library_file(Platform::LinuxAarch64, "vehicle-cargo"), "libvehicle_cargo.so");
        assert_eq!(library_file(Platform::DarwinAarch64, "valve-controller"), "libvalve_controller.dylib");
    }
}
