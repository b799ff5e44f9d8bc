//! The platforms built here besides linux64: win64 (run under wine), aarch64 Linux (run under
//! qemu-user) and macOS on Intel and Apple silicon (checked statically: nothing here runs a
//! Mach-O file). All are cross-built from the same sources by Debian's Rust in one cargo run
//! (`build`), each library checked before it is packed; `cargo xtask setup-cross` installs the
//! tools (`setup`). Every platform is optional unless `--require` names it (`Requirements`): a
//! machine without the tools still builds and tests the linux64 FMU.

mod aarch64;
mod build;
mod darwin;
mod emulated;
mod macho;
mod setup;
mod toolchain;
mod win64;

pub use build::{build_if_possible, Built};
pub use darwin::static_test as darwin_static_test;
pub use emulated::emulated_test;
pub use setup::setup;

use std::path::Path;

use crate::archive::{FmuCrate, Platform};
use crate::host::raw3::FMI3_FUNCTIONS;
use crate::host::{FMI2_FUNCTIONS, FMI2_ME_FUNCTIONS};
use crate::Result;

/// A set of binaries built and checked together: one toolchain, what `--require` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    Win64,
    Aarch64Linux,
    /// Both Mac architectures: one linker (zig) serves both.
    Darwin,
}

impl Group {
    pub const ALL: [Group; 3] = [Group::Win64, Group::Aarch64Linux, Group::Darwin];

    /// What `--require` and the messages call it.
    pub fn name(self) -> &'static str {
        match self {
            Group::Win64 => "win64",
            Group::Aarch64Linux => "aarch64-linux",
            Group::Darwin => "darwin",
        }
    }

    /// Its platforms with their Rust targets.
    fn targets(self) -> &'static [(Platform, &'static str)] {
        match self {
            Group::Win64 => &[(Platform::Win64, "x86_64-pc-windows-gnu")],
            Group::Aarch64Linux => &[(Platform::LinuxAarch64, "aarch64-unknown-linux-gnu")],
            Group::Darwin => {
                &[(Platform::DarwinX86_64, "x86_64-apple-darwin"), (Platform::DarwinAarch64, "aarch64-apple-darwin")]
            }
        }
    }

    /// Why its binaries cannot be built here, or `Ok` when they can.
    fn toolchain(self) -> std::result::Result<(), String> {
        toolchain::debian_rust()?;
        match self {
            Group::Win64 => win64::toolchain(),
            Group::Aarch64Linux => aarch64::toolchain(),
            Group::Darwin => darwin::toolchain(),
        }
    }

    /// Checks the built `library` of `fmu` for `platform` without running it (exports, file
    /// format, what it needs at load time); returns what it found, for the messages.
    fn inspect(self, platform: Platform, library: &Path, fmu: &FmuCrate) -> Result<String> {
        match self {
            Group::Win64 => win64::inspect(library, fmu),
            Group::Aarch64Linux => aarch64::inspect(library, fmu),
            Group::Darwin => darwin::inspect(platform, library, fmu),
        }
    }
}

/// The functions the library of `fmu` exports: FMI 2.0's 34 (with Model Exchange's 10 when
/// `model_exchange`), and FMI 3.0's when it has them.
fn exported_functions(fmu: &FmuCrate, model_exchange: bool) -> Vec<&'static str> {
    let me: &[&str] = if model_exchange { &FMI2_ME_FUNCTIONS } else { &[] };
    let fmi3: &[&str] = if fmu.fmi3 { &FMI3_FUNCTIONS } else { &[] };
    let mut names: Vec<&str> = FMI2_FUNCTIONS.iter().chain(me).chain(fmi3).copied().collect();
    names.sort_unstable();
    names
}

/// Refuses `library` unless it exports exactly the FMI functions of `fmu` (`exports`, in any
/// order), with or without FMI 2.0's Model Exchange ones.
fn check_exports(library: &Path, mut exports: Vec<&str>, fmu: &FmuCrate) -> Result<()> {
    exports.sort_unstable();
    if exports != exported_functions(fmu, false) && exports != exported_functions(fmu, true) {
        return Err(format!("{} exports {exports:?}, not exactly its FMI functions", library.display()).into());
    }
    Ok(())
}

/// Refuses `library` if it needs at load time a library (of `needs`) that `is_system` says
/// `system` does not have.
fn check_needs(library: &Path, needs: &[String], is_system: fn(&str) -> bool, system: &str) -> Result<()> {
    match needs.iter().find(|name| !is_system(name)) {
        Some(foreign) => Err(format!(
            "{} needs {foreign}, which {system} does not have (all it needs: {})",
            library.display(),
            needs.join(", ")
        )
        .into()),
        None => Ok(()),
    }
}

/// Whether a task may go on without a group's binaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Requirement {
    /// Build and test them when the tools are installed; say so and go on when they are not.
    IfAvailable,
    /// Fail when they cannot be built or tested (`--require NAME`).
    Required,
}

/// The `--require` options of `cargo xtask fmu` and `cargo xtask test`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Requirements {
    required: Vec<Group>,
}

impl Requirements {
    /// `[--require NAME]...` (or `--require=NAME`), NAME a `Group::name` or `all`.
    pub fn from_args(args: &[String]) -> Result<Requirements> {
        let mut required = Vec::new();
        let mut args = args.iter().map(String::as_str);
        while let Some(arg) = args.next() {
            let name = match arg.strip_prefix("--require=") {
                Some(name) => Some(name),
                None if arg == "--require" => args.next(),
                None => None,
            };
            match name {
                Some("all") => required.extend(Group::ALL),
                Some(name) if Group::ALL.iter().any(|group| group.name() == name) => {
                    required.extend(Group::ALL.into_iter().filter(|group| group.name() == name));
                }
                _ => return Err(usage(arg)),
            }
        }
        Ok(Requirements { required })
    }

    pub fn of(&self, group: Group) -> Requirement {
        if self.required.contains(&group) {
            Requirement::Required
        } else {
            Requirement::IfAvailable
        }
    }
}

fn usage(arg: &str) -> Box<dyn std::error::Error> {
    let names: Vec<&str> = Group::ALL.iter().map(|group| group.name()).collect();
    format!("unknown argument {arg:?}: the only option is `--require NAME`, NAME one of {names:?} or all").into()
}

/// What to tell the user when a toolchain is missing.
const INSTALL_HINT: &str = "`cargo xtask setup-cross` (as root) installs it";

/// What a task does when `group`'s tools are missing (`reason`): fails when it is required,
/// else says what it does without (`without`, e.g. "not built") and goes on.
fn unavailable(group: Group, requirement: Requirement, without: &str, reason: &str) -> Result<()> {
    let name = group.name();
    match requirement {
        Requirement::Required => Err(format!("{name} is required but {reason}; {INSTALL_HINT}").into()),
        Requirement::IfAvailable => {
            eprintln!("{name}: {without}: {reason}; {INSTALL_HINT} (`--require {name}` makes this an error)");
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Requirements> {
        Requirements::from_args(&args.iter().map(|arg| arg.to_string()).collect::<Vec<_>>())
    }

    #[test]
    fn require_names_known_groups() {
        assert_eq!(parse(&[]).unwrap().of(Group::Win64), Requirement::IfAvailable);
        let two = parse(&["--require", "win64", "--require=aarch64-linux"]).unwrap();
        assert_eq!(two.of(Group::Win64), Requirement::Required);
        assert_eq!(two.of(Group::Aarch64Linux), Requirement::Required);
        assert_eq!(two.of(Group::Darwin), Requirement::IfAvailable);
        let all = parse(&["--require", "all"]).unwrap();
        assert!(Group::ALL.iter().all(|&group| all.of(group) == Requirement::Required));
        assert!(parse(&["--require", "darwin64"]).is_err());
        assert!(parse(&["--require"]).is_err());
        assert!(parse(&["win64"]).is_err());
    }
}
