//! What every cross build needs: Debian's Rust with the source of its standard library.
//!
//! rustup's toolchains have no foreign target on this machine, but Debian's `rustc-web` ships a
//! Rust compiler together with the exact source of its standard library (`rust-web-src`), so
//! Debian's cargo can build std for any target that rustc knows (see `build`). Debian's packages
//! shadow nothing: rustup's proxies stay first on PATH, so Debian's rustc and cargo are called
//! by their full paths.

use std::path::Path;
use std::process::{Command, Stdio};

/// Debian's Rust packages, pinned: bookworm's own 1.85 is too old for nalgebra, and the std
/// source must be the compiler's own.
pub const RUST_PACKAGES: [&str; 4] = ["rustc-web", "cargo-web", "rust-web-src", "libstd-rust-web-dev"];
pub const RUST_VERSION: &str = "1.96.0+dfsg1-1~deb12u2";

pub const DEBIAN_RUSTC: &str = "/usr/bin/rustc";
pub const DEBIAN_CARGO: &str = "/usr/bin/cargo";
const STD_SOURCE: &str = "/usr/lib/rustlib/src/rust/library/std/Cargo.toml";
/// The oldest Debian rustc that builds the crate (nalgebra 0.35 needs more than bookworm's 1.85).
const MIN_RUSTC_MINOR: u32 = 96;

/// Why Debian's Rust cannot cross-build, or `Ok` when it can.
pub fn debian_rust() -> Result<(), String> {
    let version = Command::new(DEBIAN_RUSTC)
        .arg("--version")
        .output()
        .map_err(|error| format!("Debian's rustc is not installed ({DEBIAN_RUSTC}: {error})"))?;
    let version = String::from_utf8_lossy(&version.stdout).trim().to_owned();
    match rustc_minor(&version) {
        Some(minor) if minor >= MIN_RUSTC_MINOR => {}
        _ => return Err(format!("{DEBIAN_RUSTC} is {version:?}; the cross build needs 1.{MIN_RUSTC_MINOR} or newer")),
    }
    for (path, package) in [(DEBIAN_CARGO, "cargo-web"), (STD_SOURCE, "rust-web-src")] {
        if !Path::new(path).exists() {
            return Err(format!("{path} is missing (Debian package {package})"));
        }
    }
    Ok(())
}

/// Why `program --version` does not run, naming the `package` that has it, or `Ok`.
pub fn tool(program: &str, package: &str) -> Result<(), String> {
    match Command::new(program).arg("--version").stdout(Stdio::null()).stderr(Stdio::null()).status() {
        Ok(status) if status.success() => Ok(()),
        _ => Err(format!("{program} is not installed (package {package})")),
    }
}

/// The stdout of `program args... path`, which must succeed.
pub fn output_of(program: &str, args: &[&str], path: &Path) -> crate::Result<String> {
    let output = Command::new(program)
        .args(args)
        .arg(path)
        .output()
        .map_err(|error| format!("cannot start {program}: {error}"))?;
    if !output.status.success() {
        return Err(format!("{program} {} {} failed ({})", args.join(" "), path.display(), output.status).into());
    }
    Ok(String::from_utf8_lossy(&output.stdout).into_owned())
}

/// The minor version of `rustc 1.MINOR.PATCH ...`.
fn rustc_minor(version: &str) -> Option<u32> {
    version.strip_prefix("rustc 1.")?.split('.').next()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rustc_versions() {
        assert_eq!(rustc_minor("rustc 1.96.0 (ac68faa20 2026-05-25) (built from a source tarball)"), Some(96));
        assert_eq!(rustc_minor("rustc 1.85.0"), Some(85));
        assert_eq!(rustc_minor("cargo 1.96.0"), None);
    }
}
