//! Shared by the integration tests: the FMUs' debug cdylibs, each built once per test binary.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// VehicleCargo's cdylib, `libvehicle_cargo.so`.
pub fn cdylib() -> &'static Path {
    static LIBRARY: OnceLock<PathBuf> = OnceLock::new();
    LIBRARY.get_or_init(|| build("vehicle-cargo", "libvehicle_cargo.so"))
}

#[allow(dead_code)] // not every test binary drives RoadProfile
pub mod road_profile;

/// RoadProfile's cdylib, `libroad_profile.so`: another model on the same FMI layer.
#[allow(dead_code)] // not every test binary drives RoadProfile
pub fn road_profile_cdylib() -> &'static Path {
    static LIBRARY: OnceLock<PathBuf> = OnceLock::new();
    LIBRARY.get_or_init(|| build("road-profile", "libroad_profile.so"))
}

/// ValveController's cdylib, `libvalve_controller.so`: the third model on the same FMI layer.
#[allow(dead_code)] // not every test binary drives ValveController
pub fn valve_controller_cdylib() -> &'static Path {
    static LIBRARY: OnceLock<PathBuf> = OnceLock::new();
    LIBRARY.get_or_init(|| build("valve-controller", "libvalve_controller.so"))
}

/// Builds `package`'s cdylib into the profile directory this test binary runs from
/// (`<target>[/<triple>]/<profile>/deps/<test>`), so it matches the sources of the linked rlib
/// and is built with the same flags.
fn build(package: &str, file: &str) -> PathBuf {
    {
        let executable = std::env::current_exe().expect("the test knows its executable");
        let profile_dir = executable.parent().and_then(Path::parent).expect("<target>/<profile>/deps");
        let profile = match profile_dir.file_name().and_then(|name| name.to_str()) {
            Some("debug") => "dev",
            Some(name) => name,
            None => panic!("unexpected test location {}", executable.display()),
        };
        // With `--target <triple>` (as sanitizer runs need, so that RUSTFLAGS skip the proc
        // macros) the profile directory is <target>/<triple>/<profile>: build the same way.
        let parent = profile_dir.parent().expect("<target>/<profile>");
        let host_triple = format!("{}-unknown-linux-gnu", std::env::consts::ARCH);
        let (target_dir, triple) = match parent.parent() {
            Some(root) if parent.file_name() == Some(host_triple.as_ref()) => (root, Some(host_triple.as_str())),
            _ => (parent, None),
        };
        let status = Command::new(env!("CARGO"))
            .args(["build", "--quiet", "-p", package, "--lib", "--profile", profile])
            .arg("--target-dir")
            .arg(target_dir)
            .args(triple.iter().flat_map(|triple| ["--target", triple]))
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .status()
            .expect("cargo starts");
        assert!(status.success(), "building the {package} cdylib failed: {status}");
        profile_dir.join(file)
    }
}

/// Whether fmi2DoStep's `status` says the step was taken (`xtask::host::log::stepped`).
#[allow(dead_code)] // not every test binary steps VehicleCargo on a rough road
pub fn stepped(fmu: &xtask::host::Instance, status: xtask::host::Status) -> bool {
    xtask::host::log::stepped(status, &fmu.log())
}
