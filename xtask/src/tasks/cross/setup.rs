//! `cargo xtask setup-cross`: installs every cross toolchain, unless it is installed already:
//! Debian's Rust (pinned), mingw-w64 and wine, the aarch64 gcc and qemu-user with apt-get (as
//! root), and zig, the macOS linker, from PyPI into a venv of its own (`darwin::ZIG_VENV`).

use std::process::Command;
use std::time::Instant;

use super::toolchain::{RUST_PACKAGES, RUST_VERSION};
use super::{aarch64, darwin, win64, Group};
use crate::{command, Result};

pub fn setup() -> Result<()> {
    let others = win64::PACKAGES.iter().chain(&aarch64::PACKAGES);
    let wanted: Vec<(&str, Option<&str>)> =
        RUST_PACKAGES.iter().map(|name| (*name, Some(RUST_VERSION))).chain(others.map(|name| (*name, None))).collect();
    let missing: Vec<String> = wanted
        .iter()
        .filter(|(name, version)| !installed(name, *version))
        .map(|(name, version)| version.map_or_else(|| name.to_string(), |version| format!("{name}={version}")))
        .collect();
    if missing.is_empty() {
        let names: Vec<&str> = wanted.iter().map(|(name, _)| *name).collect();
        eprintln!("setup-cross: already installed: {} (Rust at {RUST_VERSION})", names.join(", "));
    } else {
        // SAFETY: geteuid has no preconditions.
        if unsafe { libc::geteuid() } != 0 {
            return Err(format!("setup-cross installs {} with apt-get: run it as root", missing.join(" ")).into());
        }
        let started = Instant::now();
        command::run(Command::new("apt-get").arg("update"))?;
        command::run(
            Command::new("apt-get")
                .args(["install", "-y", "--no-install-recommends"])
                .args(&missing)
                .env("DEBIAN_FRONTEND", "noninteractive"),
        )?;
        eprintln!("setup-cross: installed {} in {:.0} s", missing.join(" "), started.elapsed().as_secs_f64());
    }
    darwin::install_zig()?;
    for group in Group::ALL {
        group.toolchain().map_err(|reason| format!("setup-cross: {} still not buildable: {reason}", group.name()))?;
    }
    win64::wine()
        .and_then(|()| aarch64::qemu())
        .map_err(|reason| format!("setup-cross: still cannot test: {reason}").into())
}

/// Whether the Debian package `name` is installed (at `version`, when given).
fn installed(name: &str, version: Option<&str>) -> bool {
    let Ok(output) = Command::new("dpkg-query").args(["-W", "-f=${db:Status-Abbrev}|${Version}", name]).output() else {
        return false;
    };
    let text = String::from_utf8_lossy(&output.stdout);
    match text.split_once('|') {
        Some((status, installed)) => {
            status.starts_with("ii") && version.is_none_or(|version| version == installed.trim())
        }
        None => false,
    }
}
