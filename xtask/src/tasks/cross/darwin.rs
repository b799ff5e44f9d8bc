//! macOS: the dylibs for Intel and Apple silicon, linked by zig (from PyPI's `ziglang`, which
//! ships zig with the stubs of macOS's system libraries, so no Apple SDK is needed), and checked
//! statically with our Mach-O reader (`macho`): the CPU type, exactly the FMI exports, and
//! nothing loaded but macOS's own libraries. Nothing here can run them.
//!
//! zig is called through a two-line wrapper per target, as cargo's linker: cargo-zigbuild would
//! do the same, but as a second cargo front end it could not share the one cargo run of all
//! cross targets (`build`), and its wheel brings a second binary for what a shell line does.

use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::macho::{self, MachO, CPU_TYPE_ARM64, CPU_TYPE_X86_64, MH_DYLIB};
use super::{check_exports, check_needs, unavailable, Group, Requirement};
use crate::archive::{self, FmuCrate, Platform, Standard, FMUS, VEHICLE_CARGO};
use crate::{command, paths, Result};

/// The PyPI package and the version the build was tested with.
const ZIGLANG: &str = "ziglang==0.17.1";
/// rustc strips the apple targets' release libraries with `rust-objcopy`, which Debian's Rust
/// does not ship; the libraries carry no debug information to strip (release profile). zig's
/// Mach-O linker ignores the export list rustc gives it (`-exported_symbols_list`), so every
/// Rust symbol (std's too, built with these flags) is made hidden at compile time instead; the
/// `#[no_mangle]` FMI functions stay exported.
pub const RUSTFLAGS: &str = "-Cstrip=none -Zdefault-visibility=hidden";
/// What the dylibs export besides the FMI functions, because zig's linker ignores the export
/// list: the Mach-O header and `__dso_handle`, which the linker defines, and compiler-builtins'
/// two availability checks (`#[no_mangle]` there, as in C's compiler-rt).
const RUNTIME_EXPORTS: [&str; 4] =
    ["_mh_dylib_header", "__dso_handle", "__isPlatformVersionAtLeast", "__isOSVersionAtLeast"];

/// The venv zig is installed into (`install_zig`).
fn zig_venv() -> PathBuf {
    paths::target_dir().join("zig")
}

fn zig_python() -> PathBuf {
    zig_venv().join("bin").join("python")
}

/// Why the dylibs cannot be built, or `Ok` when they can (Debian's Rust is checked apart).
pub fn toolchain() -> std::result::Result<(), String> {
    let works = Command::new(zig_python()).args(["-m", "ziglang", "version"]).output();
    match works {
        Ok(output) if output.status.success() => Ok(()),
        _ => Err(format!("zig is not installed in {} (PyPI package {ZIGLANG})", zig_venv().display())),
    }
}

/// Installs zig from PyPI into its venv, unless it is there.
pub fn install_zig() -> Result<()> {
    if toolchain().is_ok() {
        eprintln!("setup-cross: zig already installed in {}", zig_venv().display());
        return Ok(());
    }
    command::run(Command::new("python3").args(["-m", "venv"]).arg(zig_venv()))?;
    command::run(Command::new(zig_venv().join("bin").join("pip")).args([
        "install",
        "--disable-pip-version-check",
        "--quiet",
        ZIGLANG,
    ]))
}

/// Writes the linker wrapper of the Rust target `triple` into `target_dir`; returns its path.
pub fn linker(triple: &str, target_dir: &Path) -> Result<PathBuf> {
    let zig_target = match triple {
        "x86_64-apple-darwin" => "x86_64-macos",
        "aarch64-apple-darwin" => "aarch64-macos",
        _ => return Err(format!("no zig target for {triple}").into()),
    };
    let wrapper = target_dir.join(format!("zig-cc-{triple}"));
    fs::create_dir_all(target_dir)?;
    let python = zig_python();
    fs::write(&wrapper, format!("#!/bin/sh\nexec '{}' -m ziglang cc -target {zig_target} \"$@\"\n", python.display()))?;
    fs::set_permissions(&wrapper, fs::Permissions::from_mode(0o755))?;
    Ok(wrapper)
}

/// The environment the cross build needs for zig: its caches in the target directory.
pub fn environment(target_dir: &Path) -> [(&'static str, PathBuf); 2] {
    let cache = target_dir.join("zig-cache");
    [("ZIG_GLOBAL_CACHE_DIR", cache.clone()), ("ZIG_LOCAL_CACHE_DIR", cache)]
}

/// Checks that `library` is a Mach-O dylib for `platform`'s CPU that exports exactly the FMI
/// functions of `fmu` and loads macOS's own libraries only; returns what it loads.
pub fn inspect(platform: Platform, library: &Path, fmu: &FmuCrate) -> Result<String> {
    let bytes = fs::read(library).map_err(|error| format!("cannot read {}: {error}", library.display()))?;
    let file = MachO::parse(&bytes).map_err(|error| format!("{}: {error}", library.display()))?;
    let (cpu, name) = match platform {
        Platform::DarwinX86_64 => (CPU_TYPE_X86_64, "x86_64"),
        Platform::DarwinAarch64 => (CPU_TYPE_ARM64, "arm64"),
        _ => return Err(format!("{platform:?} is not a macOS platform").into()),
    };
    if file.cpu_type != cpu || file.file_type != MH_DYLIB {
        return Err(format!(
            "{} is not a Mach-O dylib for {name} (CPU type {:#x}, file type {})",
            library.display(),
            file.cpu_type,
            file.file_type
        )
        .into());
    }
    let exports = file.exports.iter().map(String::as_str).filter(|name| !RUNTIME_EXPORTS.contains(name));
    check_exports(library, exports.collect(), fmu)?;
    check_needs(library, &file.dylibs, macho::is_system_dylib, "macOS")?;
    Ok(format!("is a Mach-O dylib for {name}, exports the FMI functions; loads {}", file.dylibs.join(", ")))
}

/// The stage of `cargo xtask test`: the dylibs as packed, in every archive `cargo xtask fmu`
/// wrote (`fmu` is VehicleCargo's FMI 2.0 one), checked as at the build (`inspect`).
pub fn static_test(fmu: &Path, requirement: Requirement) -> Result<()> {
    let entry = Platform::DarwinX86_64.binary_entry(VEHICLE_CARGO.model_identifier);
    if archive::read_entry(fmu, &entry).is_err() {
        let reason = format!("{} has no {entry}", fmu.display());
        return unavailable(Group::Darwin, requirement, "test SKIPPED", &reason);
    }
    let dir = paths::target_dir().join("cross").join(format!("darwin-test-{}", std::process::id()));
    for crate_ in FMUS {
        for standard in [Standard::Fmi2, Standard::Fmi3] {
            let archive = if crate_ == VEHICLE_CARGO && standard == Standard::Fmi2 {
                fmu.to_path_buf()
            } else {
                crate_.fmu_path_of(standard)
            };
            for platform in [Platform::DarwinX86_64, Platform::DarwinAarch64] {
                let at = dir.join(platform.folder(standard));
                fs::create_dir_all(&at)?;
                let dylib = archive::extract_binary(&archive, crate_.model_identifier, platform, &at)?.binary;
                let report = inspect(platform, &dylib, &crate_)?;
                println!(
                    "{} FMI {} {}: {report}",
                    crate_.model_identifier,
                    standard.version(),
                    platform.folder(standard)
                );
            }
        }
    }
    Ok(fs::remove_dir_all(&dir)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::archive::VALVE_CONTROLLER;

    #[test]
    fn the_linker_wrapper_calls_zig_for_the_mac_target() {
        let dir = std::env::temp_dir().join(format!("xtask-zig-wrapper-{}", std::process::id()));
        let wrapper = linker("aarch64-apple-darwin", &dir).unwrap();
        let script = fs::read_to_string(&wrapper).unwrap();
        assert!(
            script.starts_with("#!/bin/sh\nexec '") && script.contains(" -m ziglang cc -target aarch64-macos \"$@\"")
        );
        assert_eq!(fs::metadata(&wrapper).unwrap().permissions().mode() & 0o777, 0o755);
        assert!(linker("aarch64-unknown-linux-gnu", &dir).is_err(), "zig links the Mac targets only");
        fs::remove_dir_all(&dir).unwrap();
    }

    /// `inspect` of a made-up dylib of `cpu` loading `dylibs` that exports ValveController's
    /// FMI functions, the runtime's four and `extra`.
    fn inspect_made_up(cpu: u32, dylibs: &[&str], extra: &[&str]) -> Result<String> {
        let fmi = super::super::exported_functions(&VALVE_CONTROLLER, false);
        let names: Vec<String> =
            fmi.iter().chain(&RUNTIME_EXPORTS).chain(extra).map(|name| format!("_{name}")).collect();
        let symbols: Vec<(&str, u8)> = names.iter().map(|name| (name.as_str(), macho::EXPORTED)).collect();
        let dir = std::env::temp_dir().join(format!("xtask-macho-{}-{}", std::process::id(), extra.len()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("ValveController.dylib");
        fs::write(&path, macho::dylib(cpu, dylibs, &symbols)).unwrap();
        let result = inspect(Platform::DarwinAarch64, &path, &VALVE_CONTROLLER);
        fs::remove_dir_all(&dir).unwrap();
        result
    }

    #[test]
    fn a_dylib_passes_with_the_fmi_exports_the_right_cpu_and_system_libraries_only() {
        let system = ["/usr/lib/libSystem.B.dylib"];
        let report = inspect_made_up(CPU_TYPE_ARM64, &system, &[]).unwrap();
        assert!(report.contains("arm64") && report.contains("libSystem"), "{report}");
        let error = inspect_made_up(CPU_TYPE_X86_64, &system, &[]).unwrap_err().to_string();
        assert!(error.contains("not a Mach-O dylib for arm64"), "{error}");
        let error = inspect_made_up(CPU_TYPE_ARM64, &system, &["_RNvCs1_3std2rt10lang_start"]).unwrap_err();
        assert!(error.to_string().contains("not exactly its FMI functions"), "{error}");
        let error = inspect_made_up(CPU_TYPE_ARM64, &["@rpath/libunwind.dylib"], &[]).unwrap_err();
        assert!(error.to_string().contains("which macOS does not have"), "{error}");
    }
}
