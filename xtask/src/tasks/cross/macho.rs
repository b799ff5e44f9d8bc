//! What the static check of a macOS dylib needs of its Mach-O file, read here (no macOS tool
//! runs on Linux, and Debian's llvm is a large install for three fields): the CPU type, the
//! file type, the dylibs it loads and the symbols it exports. 64-bit little-endian thin files
//! only, which is what the Rust apple targets link.

use crate::Result;

const MH_MAGIC_64: u32 = 0xfeed_facf;
pub const CPU_TYPE_X86_64: u32 = 0x0100_0007;
pub const CPU_TYPE_ARM64: u32 = 0x0100_000c;
pub const MH_DYLIB: u32 = 6;
const LC_SYMTAB: u32 = 0x2;
/// The load commands that name a dylib the file needs at load time: LC_LOAD_DYLIB,
/// LC_LOAD_WEAK_DYLIB, LC_REEXPORT_DYLIB, LC_LAZY_LOAD_DYLIB, LC_LOAD_UPWARD_DYLIB.
const LOAD_DYLIB_COMMANDS: [u32; 5] = [0xc, 0x8000_0018, 0x8000_001f, 0x20, 0x8000_0023];
const HEADER_SIZE: usize = 32;
const NLIST_64_SIZE: usize = 16;
/// nlist's n_type bits: debugger entries, private extern, the type field, external.
const N_STAB: u8 = 0xe0;
const N_PEXT: u8 = 0x10;
const N_TYPE: u8 = 0x0e;
const N_SECT: u8 = 0x0e;
const N_EXT: u8 = 0x01;

/// The parts of a Mach-O file the check looks at.
#[derive(Debug, PartialEq)]
pub struct MachO {
    pub cpu_type: u32,
    pub file_type: u32,
    /// The install names of the dylibs it loads, in load-command order.
    pub dylibs: Vec<String>,
    /// Its exported (external, defined, not private) symbols, without the leading underscore
    /// of C names.
    pub exports: Vec<String>,
}

impl MachO {
    pub fn parse(bytes: &[u8]) -> Result<MachO> {
        if u32_at(bytes, 0)? != MH_MAGIC_64 {
            return Err("not a 64-bit little-endian Mach-O file".into());
        }
        let (cpu_type, file_type, commands) = (u32_at(bytes, 4)?, u32_at(bytes, 12)?, u32_at(bytes, 16)?);
        let mut parsed = MachO { cpu_type, file_type, dylibs: Vec::new(), exports: Vec::new() };
        let mut at = HEADER_SIZE;
        for _ in 0..commands {
            let (command, size) = (u32_at(bytes, at)?, u32_at(bytes, at + 4)? as usize);
            if size < 8 {
                return Err(format!("load command {command:#x} at {at} has size {size}").into());
            }
            if LOAD_DYLIB_COMMANDS.contains(&command) {
                let name_at = at + u32_at(bytes, at + 8)? as usize;
                parsed.dylibs.push(c_string(bytes.get(name_at..at + size).ok_or("a dylib name past its command")?));
            } else if command == LC_SYMTAB {
                parsed.exports = exports(bytes, at)?;
            }
            at += size;
        }
        Ok(parsed)
    }
}

/// The exported symbols of the LC_SYMTAB command at `at`.
fn exports(bytes: &[u8], at: usize) -> Result<Vec<String>> {
    let (symbols_at, count) = (u32_at(bytes, at + 8)? as usize, u32_at(bytes, at + 12)? as usize);
    let (strings_at, strings_size) = (u32_at(bytes, at + 16)? as usize, u32_at(bytes, at + 20)? as usize);
    let strings = bytes.get(strings_at..strings_at + strings_size).ok_or("the string table is past the file")?;
    let mut exports = Vec::new();
    for i in 0..count {
        let entry = symbols_at + i * NLIST_64_SIZE;
        let kind = *bytes.get(entry + 4).ok_or("the symbol table is past the file")?;
        let exported = kind & N_STAB == 0 && kind & N_PEXT == 0 && kind & N_EXT != 0 && kind & N_TYPE == N_SECT;
        if exported {
            let name = c_string(strings.get(u32_at(bytes, entry)? as usize..).ok_or("a symbol name past its table")?);
            exports.push(name.strip_prefix('_').unwrap_or(&name).to_owned());
        }
    }
    Ok(exports)
}

fn u32_at(bytes: &[u8], at: usize) -> Result<u32> {
    let word = bytes.get(at..at + 4).ok_or_else(|| format!("the file ends before byte {}", at + 4))?;
    Ok(u32::from_le_bytes(word.try_into().expect("four bytes")))
}

fn c_string(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes.split(|&b| b == 0).next().unwrap_or_default()).into_owned()
}

/// A dylib of macOS itself (in the dyld shared cache of every Mac), not one shipped with an app.
pub fn is_system_dylib(install_name: &str) -> bool {
    install_name.starts_with("/usr/lib/") || install_name.starts_with("/System/Library/")
}

/// A dylib of `cpu_type` that loads `dylibs` and has the symbols `(name, n_type)`, for tests.
#[cfg(test)]
pub fn dylib(cpu_type: u32, dylibs: &[&str], symbols: &[(&str, u8)]) -> Vec<u8> {
    let words = |values: &[u32]| values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>();
    let mut commands = Vec::new();
    for name in dylibs {
        let size = (24 + name.len() + 1).next_multiple_of(8);
        let mut command = words(&[0xc, size as u32, 24, 2, 0x1_0000, 0x1_0000]);
        command.extend(name.as_bytes());
        command.resize(size, 0);
        commands.extend(command);
    }
    let symtab_at = HEADER_SIZE + commands.len() + 24;
    let mut strings = vec![0u8];
    let mut table = Vec::new();
    for (name, kind) in symbols {
        table.extend(words(&[strings.len() as u32]));
        table.extend([*kind, 1, 0, 0]);
        table.extend([0u8; 8]);
        strings.extend(name.as_bytes());
        strings.push(0);
    }
    let strings_at = symtab_at + table.len();
    commands.extend(words(&[LC_SYMTAB, 24, symtab_at as u32, symbols.len() as u32]));
    commands.extend(words(&[strings_at as u32, strings.len() as u32]));
    let count = dylibs.len() as u32 + 1;
    let mut file = words(&[MH_MAGIC_64, cpu_type, 0, MH_DYLIB, count, commands.len() as u32, 0, 0]);
    file.extend(commands);
    file.extend(table);
    file.extend(strings);
    file
}

/// `n_type` of an exported symbol, for tests.
#[cfg(test)]
pub const EXPORTED: u8 = N_SECT | N_EXT;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_dylibs_and_exports_are_read() {
        let symbols = [
            ("_fmi2DoStep", N_SECT | N_EXT),
            ("_fmi3DoStep", N_SECT | N_EXT),
            ("__ZN3std2rt10lang_start", N_SECT | N_EXT | N_PEXT),
            ("_local", N_SECT),
            ("_malloc", N_EXT),
            ("debug", 0x24),
        ];
        let bytes = dylib(CPU_TYPE_ARM64, &["/usr/lib/libSystem.B.dylib", "@rpath/libfoo.dylib"], &symbols);
        assert_eq!(
            MachO::parse(&bytes).unwrap(),
            MachO {
                cpu_type: CPU_TYPE_ARM64,
                file_type: MH_DYLIB,
                dylibs: vec!["/usr/lib/libSystem.B.dylib".into(), "@rpath/libfoo.dylib".into()],
                exports: vec!["fmi2DoStep".into(), "fmi3DoStep".into()],
            }
        );
    }

    #[test]
    fn other_files_are_refused() {
        assert!(MachO::parse(b"\x7fELF\x02\x01\x01\0").is_err());
        let bytes = dylib(CPU_TYPE_X86_64, &["/usr/lib/libSystem.B.dylib"], &[("_fmi2DoStep", N_SECT | N_EXT)]);
        assert!(MachO::parse(&bytes[..40]).is_err(), "cut inside its load commands");
    }

    #[test]
    fn system_dylibs_are_the_os_ones() {
        assert!(is_system_dylib("/usr/lib/libSystem.B.dylib"));
        assert!(is_system_dylib("/System/Library/Frameworks/CoreFoundation.framework/Versions/A/CoreFoundation"));
        assert!(!is_system_dylib("@rpath/libgcc_s.1.dylib"));
        assert!(!is_system_dylib("/usr/local/lib/libomp.dylib"));
    }
}
