//! aarch64 Linux: the libraries linked with Debian's gcc-aarch64-linux-gnu, checked with its
//! readelf (an AArch64 ELF that exports the FMI functions only and needs nothing beyond glibc
//! and libgcc), and run under qemu-user by the test (`Qemu`).

use std::path::{Path, PathBuf};
use std::process::Command;

use super::emulated::{Emulator, C_FLAGS};
use super::toolchain::{output_of, tool};
use super::{check_exports, check_needs};
use crate::archive::{FmuCrate, Platform};
use crate::{command, Result};

/// The cross C compiler and linker (with binutils' readelf), the C library it links against,
/// and the user-mode emulator, at the distribution's versions.
pub const PACKAGES: [&str; 3] = ["gcc-aarch64-linux-gnu", "libc6-dev-arm64-cross", "qemu-user"];
pub const LINKER: &str = "aarch64-linux-gnu-gcc";
const READELF: &str = "aarch64-linux-gnu-readelf";
const QEMU: &str = "qemu-aarch64";
/// Where libc6-arm64-cross puts the aarch64 dynamic loader and C library: qemu's `-L`.
const SYSROOT: &str = "/usr/aarch64-linux-gnu";

/// Why the libraries cannot be built, or `Ok` when they can (Debian's Rust is checked apart).
pub fn toolchain() -> std::result::Result<(), String> {
    tool(LINKER, "gcc-aarch64-linux-gnu").and_then(|()| tool(READELF, "binutils-aarch64-linux-gnu"))
}

/// Why qemu cannot run the test, or `Ok` when it can.
pub fn qemu() -> std::result::Result<(), String> {
    tool(QEMU, "qemu-user")
}

/// A library of glibc or libgcc, which every aarch64 Linux has.
fn is_system_library(name: &str) -> bool {
    ["libc.so.6", "libm.so.6", "libgcc_s.so.1", "libpthread.so.0", "libdl.so.2", "ld-linux-aarch64.so.1"]
        .contains(&name)
}

/// Checks with readelf that `library` is a 64-bit AArch64 shared library that exports exactly
/// the FMI functions of `fmu` and needs system libraries only; returns what it needs.
pub fn inspect(library: &Path, fmu: &FmuCrate) -> Result<String> {
    let dump = ElfDump::parse(&output_of(READELF, &["-h", "-d", "--dyn-syms", "-W"], library)?);
    if dump.machine.as_deref() != Some("AArch64") || dump.class.as_deref() != Some("ELF64") {
        return Err(
            format!("{} is not a 64-bit AArch64 ELF ({:?} {:?})", library.display(), dump.class, dump.machine).into()
        );
    }
    check_exports(library, dump.exports.iter().map(String::as_str).collect(), fmu)?;
    check_needs(library, &dump.needed, is_system_library, "aarch64 Linux")?;
    Ok(format!("is a 64-bit AArch64 ELF, exports the FMI functions; needs {}", dump.needed.join(", ")))
}

/// The parts of `readelf -h -d --dyn-syms -W` that matter here.
#[derive(Debug, Default, PartialEq)]
struct ElfDump {
    class: Option<String>,
    machine: Option<String>,
    needed: Vec<String>,
    /// The defined global and weak symbols of the dynamic symbol table, without their versions.
    exports: Vec<String>,
}

impl ElfDump {
    fn parse(dump: &str) -> ElfDump {
        let mut parsed = ElfDump::default();
        for line in dump.lines().map(str::trim) {
            let field = |name: &str| line.strip_prefix(name).map(|value| value.trim().to_owned());
            if let Some(class) = field("Class:") {
                parsed.class = Some(class);
            } else if let Some(machine) = field("Machine:") {
                parsed.machine = Some(machine);
            } else if line.contains("(NEEDED)") {
                let name = line.split_once('[').and_then(|(_, rest)| rest.split_once(']'));
                parsed.needed.extend(name.map(|(name, _)| name.to_owned()));
            } else if let [_, _, _, _, bind, _, index, name, ..] = line.split_whitespace().collect::<Vec<_>>()[..] {
                // "Num: Value Size Type Bind Vis Ndx Name": defined (not UND) global or weak
                // symbols of any type.
                if (bind == "GLOBAL" || bind == "WEAK") && index != "UND" {
                    parsed.exports.push(name.split('@').next().unwrap_or(name).to_owned());
                }
            }
        }
        parsed
    }
}

/// The test program under qemu-user, on the aarch64 library.
pub struct Qemu;

impl Emulator for Qemu {
    fn platform(&self) -> Platform {
        Platform::LinuxAarch64
    }

    fn name(&self) -> &'static str {
        QEMU
    }

    fn available(&self) -> std::result::Result<(), String> {
        qemu()
    }

    fn build_program(&self, source: &Path, dir: &Path) -> Result<PathBuf> {
        let program = dir.join("fmi_cross_test");
        command::run(Command::new(LINKER).args(C_FLAGS).arg(source).arg("-o").arg(&program).arg("-ldl"))?;
        Ok(program)
    }

    fn command(&self, program: &Path, binary: &Path, arguments: &[&str]) -> Command {
        let mut qemu = Command::new(QEMU);
        qemu.arg("-L").arg(SYSROOT).arg(program).arg(arguments[0]).arg(binary).args(&arguments[1..]);
        qemu
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readelf_class_machine_needs_and_exports() {
        let dump = "\
ELF Header:
  Class:                             ELF64
  Machine:                           AArch64
Dynamic section at offset 0x1c8d28 contains 28 entries:
 0x0000000000000001 (NEEDED)             Shared library: [libgcc_s.so.1]
 0x0000000000000001 (NEEDED)             Shared library: [libc.so.6]
 0x000000000000000e (SONAME)             Library soname: [libvehicle_cargo.so]
Symbol table '.dynsym' contains 4 entries:
   Num:    Value          Size Type    Bind   Vis      Ndx Name
     1: 0000000000000000     0 FUNC    GLOBAL DEFAULT  UND malloc@GLIBC_2.17 (2)
     2: 00000000000a1b20   100 FUNC    GLOBAL DEFAULT   12 fmi2DoStep
     3: 00000000000a1c20   100 FUNC    WEAK   DEFAULT   12 weak_one
     4: 00000000000a1d20    16 OBJECT  GLOBAL DEFAULT   20 some_data
";
        assert_eq!(
            ElfDump::parse(dump),
            ElfDump {
                class: Some("ELF64".into()),
                machine: Some("AArch64".into()),
                needed: vec!["libgcc_s.so.1".into(), "libc.so.6".into()],
                exports: vec!["fmi2DoStep".into(), "weak_one".into(), "some_data".into()],
            }
        );
        assert!(is_system_library("libc.so.6") && !is_system_library("libstdc++.so.6"));
    }
}
