//! Running a foreign binary against the linux64 one, the test stage of each platform that runs
//! here (win64 under wine, aarch64-linux under qemu-user): one C program
//! (`xtask/cross/fmi_cross_test.c`) built for the host and for the platform drives both binaries,
//! taken from the packed FMU, through the same call sequence on the same inputs, and their
//! outputs must agree to 1e-12 relative: the foreign binary is the same model, not just a
//! library that loads. Each run says whether they agreed bit for bit.

use std::fs::{self, File};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::{unavailable, Group, Requirement};
use crate::archive::{self, Extracted, FmuCrate, Platform, Standard, ROAD_PROFILE, VALVE_CONTROLLER, VEHICLE_CARGO};
use crate::model::{INPUTS, OUTPUTS};
use crate::{command, paths, Result};

/// The limit of the comparison with linux64.
pub const MAX_RELATIVE_DIFFERENCE: f64 = 1e-12;
/// Relative to what a value is compared: itself, but never less than this fraction of its
/// column's largest magnitude. Values far below the signal (the first steps leave equilibrium
/// at 1e-15 m/s², rounding noise) would otherwise make an ulp of difference look huge.
const NOISE_FLOOR: f64 = 1e-3;
/// No run of the test program takes near this long; a hung emulator is killed after it.
const RUN_TIMEOUT: Duration = Duration::from_secs(300);
/// The test program's compiler flags, for every build of it.
pub const C_FLAGS: [&str; 6] = ["-std=c11", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror"];

/// What the test drives of one FMU: its Real inputs (sines of 0.01 around `offset`) and the
/// outputs it compares. VehicleCargo on its road, RoadProfile at 20 m/s, ValveController on its
/// sensors; each through FMI 2.0 and FMI 3.0 Co-Simulation.
struct Case {
    fmu: FmuCrate,
    inputs: &'static [&'static str],
    outputs: &'static [&'static str],
    offset: &'static str,
}

const CASES: [Case; 3] = [
    Case { fmu: VEHICLE_CARGO, inputs: &INPUTS, outputs: &OUTPUTS, offset: "0" },
    Case { fmu: ROAD_PROFILE, inputs: &["speed"], outputs: &["q1", "q2", "q3", "q4", "distance"], offset: "20" },
    Case { fmu: VALVE_CONTROLLER, inputs: &SENSORS, outputs: &["valve_rl", "valve_rr"], offset: "0" },
];
/// ValveController's inputs.
const SENSORS: [&str; 6] = ["h_rl", "h_rr", "h_rl_vel", "h_rr_vel", "body_rl_z_vel", "body_rr_z_vel"];

/// A platform whose binaries run here under an emulator.
pub trait Emulator {
    /// Which binary of the archives it runs.
    fn platform(&self) -> Platform;
    /// What it runs the program in, for the messages.
    fn name(&self) -> &'static str;
    /// Why it cannot run here, or `Ok` when it can.
    fn available(&self) -> std::result::Result<(), String>;
    /// Builds the test program `source` for the platform into `dir`; returns the program.
    fn build_program(&self, source: &Path, dir: &Path) -> Result<PathBuf>;
    /// The command that runs `program` on `binary` (both in the directory it runs in) with
    /// `arguments` (the standard first, then what follows the binary).
    fn command(&self, program: &Path, binary: &Path, arguments: &[&str]) -> Command;
}

/// The stage of `cargo xtask test` for `group` (win64 or aarch64-linux): every FMU's binary
/// of the group, through both standards, under its emulator against linux64, from the archives
/// `cargo xtask fmu` packed (`fmu` is VehicleCargo's FMI 2.0 one).
pub fn emulated_test(group: Group, fmu: &Path, requirement: Requirement) -> Result<()> {
    let emulator: &dyn Emulator = match group {
        Group::Win64 => &super::win64::Wine,
        Group::Aarch64Linux => &super::aarch64::Qemu,
        Group::Darwin => return Err("macOS binaries cannot run here: they are checked statically".into()),
    };
    if let Err(reason) = group.toolchain().and_then(|()| emulator.available()) {
        return unavailable(group, requirement, "test SKIPPED", &format!("its test cannot run: {reason}"));
    }
    // A directory per run (others may test the same tree at once), kept when the test fails.
    let dir = paths::target_dir().join("cross").join(format!("{}-test-{}", group.name(), std::process::id()));
    if dir.exists() {
        fs::remove_dir_all(&dir)?;
    }
    let foreign_dir = dir.join(group.name());
    fs::create_dir_all(&foreign_dir)?;
    let source = paths::workspace_root().join("xtask").join("cross").join("fmi_cross_test.c");
    let native = dir.join("fmi_cross_test");
    let compiler = std::env::var_os("CC").unwrap_or_else(|| "cc".into());
    command::run(Command::new(compiler).args(C_FLAGS).arg(&source).arg("-o").arg(&native).arg("-ldl"))?;
    let program = emulator.build_program(&source, &foreign_dir)?;
    for case in &CASES {
        for standard in [Standard::Fmi2, Standard::Fmi3] {
            let archive = match (case.fmu == VEHICLE_CARGO, standard) {
                (true, Standard::Fmi2) => fmu.to_path_buf(),
                _ => case.fmu.fmu_path_of(standard),
            };
            let label = format!("{} FMI {}", case.fmu.model_identifier, standard.version());
            let programs = [native.as_path(), program.as_path()];
            if let Err(error) = compare(emulator, &archive, case, standard, programs, &dir) {
                return Err(format!("{label}: {error}\n(the test's files are in {})", dir.display()).into());
            }
        }
    }
    Ok(fs::remove_dir_all(&dir)?)
}

/// Runs the test program (`programs`: native, foreign) on both binaries of `fmu` and compares.
fn compare(
    emulator: &dyn Emulator,
    fmu: &Path,
    case: &Case,
    standard: Standard,
    [native, program]: [&Path; 2],
    dir: &Path,
) -> Result<()> {
    let identifier = case.fmu.model_identifier;
    let started = Instant::now();
    let foreign_dir = program.parent().expect("the program is in a directory");
    // The binaries, the GUID and the value references come from the packed FMU, as an
    // importer takes them.
    let foreign = archive::extract_binary(fmu, identifier, emulator.platform(), foreign_dir)?.binary;
    let Extracted { binary: so, guid } = archive::extract_binary(fmu, identifier, Platform::Linux64, dir)?;
    let description = String::from_utf8(archive::read_entry(fmu, "modelDescription.xml")?)?;
    let table = archive::value_references(&description)?;
    let vrs = |names: &[&str]| -> Result<String> {
        let found: Result<Vec<String>> = names
            .iter()
            .map(|name| {
                let vr = table.iter().find(|(n, _)| n == name).map(|(_, vr)| vr.to_string());
                vr.ok_or_else(|| format!("{identifier} has no variable {name}").into())
            })
            .collect();
        Ok(found?.join(","))
    };
    let (input_vrs, output_vrs) = (vrs(case.inputs)?, vrs(case.outputs)?);
    // The program's first argument: which standard's calls drive the binary, 2 or 3.
    let major = &standard.version()[..1];
    let after_binary = [guid.as_str(), &input_vrs, &output_vrs, case.offset];
    let label = format!("{identifier}-fmi{major}");

    let mut linux = Command::new(native);
    linux.arg(major).arg(&so).args(after_binary).current_dir(dir);
    let linux = run_to_files(&mut linux, dir, &format!("{label}-linux64"))?;
    let arguments: Vec<&str> = [major].into_iter().chain(after_binary).collect();
    let mut emulated = emulator.command(program, &foreign, &arguments);
    let emulated = run_to_files(emulated.current_dir(foreign_dir), dir, &format!("{label}-{}", emulator.name()))?;

    let outputs = case.outputs.len();
    let name = emulator.platform().folder(standard);
    let linux = Run::parse(&linux, outputs).map_err(|error| format!("linux64 run: {error}"))?;
    let emulated = Run::parse(&emulated, outputs).map_err(|error| format!("{name} run: {error}"))?;
    if linux.checks != emulated.checks {
        return Err(format!(
            "the runs passed different checks:\nlinux64 {:?}\n{name} {:?}",
            linux.checks, emulated.checks
        )
        .into());
    }
    let difference = compare_rows(&linux.rows, &emulated.rows)?;
    println!(
        "{name} test, {identifier} through FMI {}: {} checks passed natively and under {} (illegal DoStep -> Error, \
         get/set/serialize FMU state); {} steps x {outputs} outputs, {}; max relative difference {:e} \
         (largest elementwise {:e}, limit {MAX_RELATIVE_DIFFERENCE:e}); {:.1} s",
        standard.version(),
        linux.checks.len(),
        emulator.name(),
        linux.rows.len(),
        if difference.identical { "bit for bit identical" } else { "NOT bit for bit identical" },
        difference.floored,
        difference.elementwise,
        started.elapsed().as_secs_f64()
    );
    if difference.floored > MAX_RELATIVE_DIFFERENCE {
        return Err(format!(
            "linux64 and {name} outputs differ by {:e} relative (limit {MAX_RELATIVE_DIFFERENCE:e})",
            difference.floored
        )
        .into());
    }
    Ok(())
}

/// Runs `command` with stdout and stderr in files of `dir` named after `label` (files, not
/// pipes: wine's server may hold inherited pipes open after the program ends); kills it after
/// `RUN_TIMEOUT`. Returns its stdout.
fn run_to_files(command: &mut Command, dir: &Path, label: &str) -> Result<String> {
    let stdout_path = dir.join(format!("{label}.out"));
    let stderr_path = dir.join(format!("{label}.err"));
    let mut child = command
        .stdin(Stdio::null())
        .stdout(File::create(&stdout_path)?)
        .stderr(File::create(&stderr_path)?)
        .spawn()
        .map_err(|error| format!("cannot start {command:?}: {error}"))?;
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break status;
        }
        if started.elapsed() > RUN_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("{label}: {command:?} did not finish within {} s", RUN_TIMEOUT.as_secs()).into());
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stdout = fs::read_to_string(&stdout_path)?;
    if !status.success() {
        let stderr = fs::read_to_string(&stderr_path).unwrap_or_default();
        return Err(format!("{label}: {command:?} failed ({status})\n--- stderr\n{stderr}--- stdout\n{stdout}").into());
    }
    Ok(stdout)
}

/// What the test program printed: its passed checks and one row of outputs per step.
#[derive(Debug, PartialEq)]
struct Run {
    checks: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Run {
    /// Lines end in CRLF under wine; every row has `outputs` values.
    fn parse(stdout: &str, outputs: usize) -> Result<Run> {
        let mut run = Run { checks: Vec::new(), rows: Vec::new() };
        let mut done = false;
        for line in stdout.lines().map(str::trim_end) {
            if let Some(check) = line.strip_prefix("check ") {
                run.checks.push(check.to_owned());
            } else if let Some(row) = line.strip_prefix("y ") {
                let numbers: std::result::Result<Vec<f64>, _> = row.split_whitespace().map(str::parse).collect();
                let numbers = numbers.map_err(|error| format!("bad row {line:?}: {error}"))?;
                let expected_step = run.rows.len() as f64 + 1.0;
                if numbers.len() != outputs + 2 || numbers[0] != expected_step {
                    return Err(format!("row {line:?} is not step {expected_step} with {outputs} outputs").into());
                }
                run.rows.push(numbers[2..].to_vec());
            } else if line == "done" {
                done = true;
            }
        }
        if !done || run.rows.is_empty() {
            return Err(format!("the program did not finish its run:\n{stdout}").into());
        }
        Ok(run)
    }
}

#[derive(Debug, PartialEq)]
struct Difference {
    /// Whether every output had the same bits.
    identical: bool,
    /// |a − b| / max(|a|, |b|, NOISE_FLOOR · the column's largest magnitude): what must stay
    /// below `MAX_RELATIVE_DIFFERENCE`.
    floored: f64,
    /// |a − b| / max(|a|, |b|), reported as well.
    elementwise: f64,
}

fn compare_rows(a: &[Vec<f64>], b: &[Vec<f64>]) -> Result<Difference> {
    if a.len() != b.len() || a.iter().zip(b).any(|(x, y)| x.len() != y.len()) {
        return Err(format!("the runs have different shapes ({} and {} rows)", a.len(), b.len()).into());
    }
    let columns = a.first().map_or(0, Vec::len);
    let mut difference = Difference { identical: true, floored: 0.0, elementwise: 0.0 };
    for column in 0..columns {
        let scale = a.iter().chain(b).map(|row| row[column].abs()).fold(0.0, f64::max);
        for (x, y) in a.iter().zip(b).map(|(x, y)| (x[column], y[column])) {
            if !(x.is_finite() && y.is_finite()) {
                return Err(format!("a non-finite output in column {column}: {x} / {y}").into());
            }
            difference.identical &= x.to_bits() == y.to_bits();
            if x == y {
                continue;
            }
            let delta = (x - y).abs();
            let larger = x.abs().max(y.abs());
            difference.elementwise = difference.elementwise.max(delta / larger);
            difference.floored = difference.floored.max(delta / larger.max(NOISE_FLOOR * scale));
        }
    }
    Ok(difference)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::archive::FMUS;

    #[test]
    fn every_fmu_is_tested() {
        assert!(FMUS.iter().all(|fmu| CASES.iter().any(|case| case.fmu == *fmu)));
    }

    #[test]
    fn program_output_is_parsed_with_crlf() {
        let stdout = "check a\r\ny 1 0.0025 1 2 3 4 5 6 7 8 9 10\r\ny 2 0.005 1 2 3 4 5 6 7 8 9 -1e-15\r\ndone\r\n";
        let run = Run::parse(stdout, 10).unwrap();
        assert_eq!(run.checks, ["a"]);
        assert_eq!(run.rows.len(), 2);
        assert_eq!(run.rows[1][9], -1e-15);
        assert!(Run::parse("check a\ny 1 0.0025 1 2 3 4 5 6 7 8 9 10\n", 10).is_err(), "no done");
        assert!(Run::parse("y 2 0.0025 1 2 3 4 5 6 7 8 9 10\ndone\n", 10).is_err(), "wrong step");
        assert!(Run::parse("y 1 0.0025 1 2\ndone\n", 10).is_err(), "too few outputs");
        assert_eq!(Run::parse("y 1 0.0025 1 0\ndone\n", 2).unwrap().rows, [[1.0, 0.0]], "two outputs");
    }

    #[test]
    fn differences_are_relative_with_a_noise_floor() {
        let same = vec![vec![1.0, -2.0], vec![3.0, 0.0]];
        assert_eq!(compare_rows(&same, &same).unwrap(), Difference { identical: true, floored: 0.0, elementwise: 0.0 });
        let a = vec![vec![1.0], vec![1e-18]];
        let b = vec![vec![1.0 + 1e-13], vec![2e-18]];
        let difference = compare_rows(&a, &b).unwrap();
        assert!((difference.floored - 1e-13).abs() < 1e-15 && !difference.identical, "{difference:?}");
        assert_eq!(difference.elementwise, 0.5);
        assert!(!compare_rows(&[vec![0.0]], &[vec![-0.0]]).unwrap().identical, "the sign of zero counts");
        assert!(compare_rows(&a, &b[..1]).is_err());
        assert!(compare_rows(&[vec![f64::NAN]], &[vec![f64::NAN]]).is_err());
    }
}
