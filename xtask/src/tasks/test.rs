//! `cargo xtask test`: every check the project has, in order, stopping at the first failure:
//! the cargo tests, packing the FMU, its win64 DLL under wine and its aarch64 library under
//! qemu-user against its linux64 binary, the macOS dylibs checked statically (each when its
//! toolchain is installed), then the Python harness in fmu-tests/ against
//! that FMU, and last a 20-second run of each fuzz target (when cargo-fuzz is installed).

use std::fs;
use std::path::Path;
use std::process::Command;

use crate::archive::VEHICLE_CARGO;
use crate::tasks::cross::{self, Group};
use crate::tasks::{self};
use crate::{command, paths, python, Result};

/// pytest's exit code when it collected no test.
const PYTEST_NO_TESTS: i32 = 5;

/// `cargo xtask test [--require NAME]...`.
pub fn run(args: &[String]) -> Result<()> {
    let requirements = cross::Requirements::from_args(args)?;
    stage("cargo test --workspace", || command::run(command::cargo().args(["test", "--workspace"])))?;
    let fmu = stage("pack the FMU", || tasks::fmu::build_with(&requirements))?;
    for (group, name) in
        [(Group::Win64, "win64 DLL under wine"), (Group::Aarch64Linux, "aarch64-linux under qemu-user")]
    {
        stage(name, || cross::emulated_test(group, &fmu, requirements.of(group)))?;
    }
    stage("macOS dylibs checked statically", || cross::darwin_static_test(&fmu, requirements.of(Group::Darwin)))?;
    let interpreter = stage("Python environment", python::environment)?;
    stage("mypy studies", || mypy(&interpreter))?;
    let engine = stage("the run engine (release xtask)", tasks::engine::build)?;
    stage("pytest fmu-tests", || pytest(&interpreter, &fmu, &engine))?;
    stage("fuzz smoke run", fuzz_smoke)?;
    println!("xtask test: all stages passed");
    Ok(())
}

/// `cargo xtask cross-test [--require NAME]...`: the cross-platform stages alone, on the
/// archives the last `cargo xtask fmu` packed.
pub fn cross(args: &[String]) -> Result<()> {
    cross_stages(&VEHICLE_CARGO.fmu_path(), &cross::Requirements::from_args(args)?)
}

/// The win64 DLLs under wine and the aarch64 libraries under qemu-user against linux64, and
/// the macOS dylibs checked statically, from the archives (`fmu` is VehicleCargo's FMI 2.0 one).
fn cross_stages(fmu: &Path, requirements: &cross::Requirements) -> Result<()> {
    for (group, name) in
        [(Group::Win64, "win64 DLL under wine"), (Group::Aarch64Linux, "aarch64-linux under qemu-user")]
    {
        stage(name, || cross::emulated_test(group, fmu, requirements.of(group)))?;
    }
    stage("macOS dylibs checked statically", || cross::darwin_static_test(fmu, requirements.of(Group::Darwin)))
}

fn stage<T>(name: &str, task: impl FnOnce() -> Result<T>) -> Result<T> {
    eprintln!("xtask test: {name}");
    task().map_err(|error| format!("stage `{name}` failed: {error}").into())
}

/// The type check of the product Python (studies/mypy.ini says how strict, and why).
fn mypy(interpreter: &Path) -> Result<()> {
    command::run(
        Command::new(interpreter)
            .args(["-m", "mypy", "--config-file", "studies/mypy.ini", "studies"])
            .current_dir(paths::workspace_root()),
    )
}

fn pytest(interpreter: &Path, fmu: &Path, engine: &Path) -> Result<()> {
    let mut pytest = Command::new(interpreter);
    pytest.args(["-m", "pytest", "fmu-tests", "-q"]).current_dir(paths::workspace_root());
    let status = python::status(python::with_packed_files(&mut pytest, fmu).env(python::ENGINE_ENV, engine))?;
    match status.code() {
        Some(0) => Ok(()),
        Some(PYTEST_NO_TESTS) => Err("pytest collected no tests in fmu-tests/".into()),
        _ => Err(format!("pytest failed ({status})").into()),
    }
}

/// The cargo-fuzz targets of fuzz/ (fuzz/README.md): VehicleCargo's three of FMI 2.0
/// Co-Simulation, RoadProfile's, ValveController's, and VehicleCargo's FMI 2.0 Model Exchange
/// and FMI 3.0 ones.
const FUZZ_TARGETS: [&str; 7] = [
    "api_sequence",
    "deserialize",
    "parameters",
    "road_profile",
    "valve_controller",
    "model_exchange",
    "fmi3_sequence",
];

/// Seconds each fuzz target runs in `cargo xtask test`.
const FUZZ_SMOKE_SECONDS: u32 = 20;

/// A short run of each fuzz target (fuzz/README.md), seeded with fuzz/regressions/, when
/// cargo-fuzz and the nightly toolchain are installed. Without them the stage is skipped with a
/// message, unless XTASK_REQUIRE_FUZZ is set (as `.ci/run` does, after installing both): then
/// it fails. XTASK_SKIP_FUZZ skips it in any case.
fn fuzz_smoke() -> Result<()> {
    let set = |name: &str| std::env::var_os(name).is_some_and(|v| v != "0");
    if set("XTASK_SKIP_FUZZ") {
        eprintln!("xtask: fuzz smoke run skipped (XTASK_SKIP_FUZZ is set)");
        return Ok(());
    }
    let present = Command::new("cargo")
        .args(["+nightly", "fuzz", "--version"])
        .env_remove("RUSTUP_TOOLCHAIN")
        .env_remove("CARGO")
        .output()
        .is_ok_and(|output| output.status.success());
    if !present {
        let missing = "the fuzz smoke run needs the nightly toolchain and cargo-fuzz \
             (`rustup toolchain install nightly`, `cargo install cargo-fuzz`; see fuzz/README.md)";
        if set("XTASK_REQUIRE_FUZZ") {
            return Err(format!("{missing}, and XTASK_REQUIRE_FUZZ is set").into());
        }
        eprintln!("xtask: skipped: {missing}");
        return Ok(());
    }
    let fuzz = paths::workspace_root().join("fuzz");
    for target in FUZZ_TARGETS {
        let corpus = paths::target_dir().join("fuzz-smoke").join(target);
        fs::create_dir_all(&corpus)?;
        let regressions = fuzz.join("regressions").join(target);
        let mut command = Command::new("cargo");
        command
            .args(["+nightly", "fuzz", "run", target])
            .arg(&corpus)
            .args(regressions.is_dir().then_some(&regressions))
            .arg("--")
            .arg(format!("-max_total_time={FUZZ_SMOKE_SECONDS}"))
            .args(["-timeout=30", "-print_final_stats=1"])
            .current_dir(&fuzz)
            .env_remove("RUSTUP_TOOLCHAIN")
            .env_remove("CARGO");
        command::run(&mut command)?;
    }
    Ok(())
}
