//! win64: the DLLs linked with mingw-w64 (a static C runtime, no time stamp), checked with
//! objdump (a DLL that exports anything but the FMI functions, or needs a DLL Windows does not
//! have, is refused before it is packed), and run under wine by the test (`Wine`).

use std::path::{Path, PathBuf};
use std::process::Command;

use super::emulated::{Emulator, C_FLAGS};
use super::toolchain::{output_of, tool};
use super::{check_exports, check_needs};
use crate::archive::{FmuCrate, Platform};
use crate::{command, paths, Result};

/// The linker (and objdump) and wine, at the distribution's versions.
pub const PACKAGES: [&str; 2] = ["gcc-mingw-w64-x86-64", "wine64"];
pub const LINKER: &str = "x86_64-w64-mingw32-gcc";
const OBJDUMP: &str = "x86_64-w64-mingw32-objdump";
/// A static C runtime (no libgcc or winpthread DLL), and no link time stamp in the PE header,
/// so the same sources give the same bytes.
pub const RUSTFLAGS: &str = "-Ctarget-feature=+crt-static -Clink-arg=-Wl,--no-insert-timestamp";
/// Debian's wine64 package keeps its binaries off PATH.
const WINE64: &str = "/usr/lib/wine/wine64";

/// Why the DLLs cannot be built, or `Ok` when they can (Debian's Rust is checked apart).
pub fn toolchain() -> std::result::Result<(), String> {
    tool(LINKER, "gcc-mingw-w64-x86-64").and_then(|()| tool(OBJDUMP, "gcc-mingw-w64-x86-64"))
}

/// Why wine cannot run the test, or `Ok` when it can.
pub fn wine() -> std::result::Result<(), String> {
    if Path::new(WINE64).exists() {
        Ok(())
    } else {
        Err(format!("wine is not installed ({WINE64} is missing: Debian package wine64)"))
    }
}

/// The test program under wine, on the DLL.
pub struct Wine;

impl Emulator for Wine {
    fn platform(&self) -> Platform {
        Platform::Win64
    }

    fn name(&self) -> &'static str {
        "wine"
    }

    fn available(&self) -> std::result::Result<(), String> {
        toolchain().and_then(|()| wine())
    }

    fn build_program(&self, source: &Path, dir: &Path) -> Result<PathBuf> {
        let exe = dir.join("fmi_cross_test.exe");
        command::run(Command::new(LINKER).args(C_FLAGS).arg("-static").arg(source).arg("-o").arg(&exe))?;
        // Wine 8 lacks bcryptprimitives.dll, which the DLL imports (Rust's std calls ProcessPrng):
        // a stand-in next to the test program, where the loader looks first. Never packed.
        command::run(
            Command::new(LINKER)
                .args(C_FLAGS)
                .args(["-shared", "-s"])
                .arg(source.with_file_name("bcryptprimitives.c"))
                .arg("-o")
                .arg(dir.join("bcryptprimitives.dll"))
                .arg("-ladvapi32"),
        )?;
        Ok(exe)
    }

    fn command(&self, program: &Path, binary: &Path, arguments: &[&str]) -> Command {
        let mut windows = Command::new(WINE64);
        // A prefix of its own in the target directory: nothing outside it is touched.
        let prefix = paths::target_dir().join("cross").join("wineprefix");
        // The DLL by its name, from the program's directory (a Windows path would be needed
        // otherwise).
        windows
            .arg(program.file_name().expect("the program has a name"))
            .arg(arguments[0])
            .arg(binary.file_name().expect("the DLL has a name"))
            .args(&arguments[1..])
            .env("WINEPREFIX", &prefix)
            .env("WINEDEBUG", "-all")
            // No Mono or Gecko: there is nothing to download them from, and no window to ask in.
            .env("WINEDLLOVERRIDES", "mscoree,mshtml=")
            .env_remove("DISPLAY");
        // The prefix's wineserver outlives the program by a few seconds and then exits by itself;
        // it holds none of our pipes (the output goes to files).
        windows
    }
}

/// Checks with objdump that `dll` exports exactly the FMI functions of `fmu` (FMI 2.0 with or
/// without Model Exchange, and FMI 3.0 when it has it) and imports Windows system DLLs only;
/// returns what it imports.
pub fn inspect(dll: &Path, fmu: &FmuCrate) -> Result<String> {
    let dump = PeDump::parse(&output_of(OBJDUMP, &["-p"], dll)?);
    check_exports(dll, dump.exports.iter().map(String::as_str).collect(), fmu)?;
    check_needs(dll, &dump.imports, is_system_dll, "Windows")?;
    Ok(format!("exports the FMI functions; imports {}", dump.imports.join(", ")))
}

/// The parts of `objdump -p` of a PE file that matter here.
#[derive(Debug, Default, PartialEq)]
struct PeDump {
    imports: Vec<String>,
    exports: Vec<String>,
}

impl PeDump {
    fn parse(dump: &str) -> PeDump {
        let mut parsed = PeDump::default();
        let mut in_exports = false;
        for line in dump.lines() {
            let line = line.trim();
            if let Some(name) = line.strip_prefix("DLL Name:") {
                parsed.imports.push(name.trim().to_owned());
            } else if line == "[Ordinal/Name Pointer] Table" {
                in_exports = true;
            } else if in_exports {
                // "[   0] fmi2CancelStep", up to the first blank line.
                match line.strip_prefix('[').and_then(|rest| rest.split_once(']')) {
                    Some((_, name)) => parsed.exports.push(name.trim().to_owned()),
                    None => in_exports = false,
                }
            }
        }
        parsed
    }
}

/// A DLL of Windows itself (so every Windows 10+ machine has it), not of a compiler runtime.
fn is_system_dll(name: &str) -> bool {
    const SYSTEM: [&str; 12] = [
        "kernel32.dll",
        "ntdll.dll",
        "msvcrt.dll",
        "userenv.dll",
        "ws2_32.dll",
        "advapi32.dll",
        "bcrypt.dll",
        "bcryptprimitives.dll",
        "user32.dll",
        "shell32.dll",
        "ole32.dll",
        "synchronization.dll",
    ];
    let name = name.to_ascii_lowercase();
    SYSTEM.contains(&name.as_str()) || name.starts_with("api-ms-win-")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objdump_imports_and_exports() {
        let dump = "\
The Import Tables (interpreted .idata section contents)
\tDLL Name: KERNEL32.dll
\tvma:  Hint/Ord Member-Name Bound-To
\t122c00\t   20  AddVectoredExceptionHandler

\tDLL Name: bcryptprimitives.dll
Export Address Table -- Ordinal Base 1

[Ordinal/Name Pointer] Table
\t[   0] fmi2CancelStep
\t[   1] fmi2DoStep

The Function Table (interpreted .pdata section contents)
";
        assert_eq!(
            PeDump::parse(dump),
            PeDump {
                imports: ["KERNEL32.dll", "bcryptprimitives.dll"].map(String::from).to_vec(),
                exports: ["fmi2CancelStep", "fmi2DoStep"].map(String::from).to_vec(),
            }
        );
    }

    #[test]
    fn compiler_runtime_dlls_are_not_system_dlls() {
        for name in ["KERNEL32.dll", "msvcrt.dll", "api-ms-win-core-synch-l1-2-0.dll", "WS2_32.dll"] {
            assert!(is_system_dll(name), "{name}");
        }
        for name in ["libgcc_s_seh-1.dll", "libwinpthread-1.dll", "libstdc++-6.dll", "VehicleCargo.dll"] {
            assert!(!is_system_dll(name), "{name}");
        }
    }
}
