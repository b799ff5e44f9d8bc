//! `cargo xtask <task>`: reads the task's name and hands the rest of the command line to it
//! (`xtask::tasks`); see `USAGE`.

use std::process::ExitCode;

use xtask::tasks::{
    bench, bump, cosim, cross, engine, fmu, liftoff, paper, picture, semi_active, simulate, ssp, sweep, test, validity,
};

const USAGE: &str = "\
usage: cargo xtask <task>

tasks:
  fmu        build the release libraries and pack target/fmu/VehicleCargo.fmu,
             target/fmu/RoadProfile.fmu and target/fmu/ValveController.fmu, with their win64,
             aarch64-linux and macOS binaries when the cross toolchains are installed
             (`--require win64|aarch64-linux|darwin|all`: fail when one is not), and the SSPs
             target/ssp/road_truck.ssp and target/ssp/semi_active.ssp
  simulate   drive the packed FMU over an ISO 8608 road (see `cargo xtask simulate --help`)
  test       cargo tests, FMU packing, the win64 DLL under wine, the aarch64 library under
             qemu-user, the macOS dylibs checked statically, then the Python harness in
             fmu-tests/ (`--require NAME`, as for fmu: fail instead of skipping)
  cross-test the win64, aarch64-linux and macOS stages of `test` alone, on the packed FMUs
             (`--require NAME`)
  setup-cross  install the cross toolchains, wine and qemu-user with apt-get (as root) and zig
             from PyPI
  bench      time a step of the packed FMU against its bare arithmetic (`cargo xtask bench --help`)
  picture    draw the model's side and rear views: docs/figures/model_side.svg, model_rear.svg
  validity   the modes and the communication-step errors of docs/validity.md (rewrites its tables)
  paper      the paper's studies through the FMU: target/paper/, docs/validation.md (`--help`)
  ssp        run target/ssp/road_truck.ssp in fmpy and libcosim, print its RMS table (`--help`)
  bump       the speed-bump study: docs/bump.md, docs/figures/bump_*.png (`--help`)
  liftoff    the lift-off study of the nonlinear mode: docs/liftoff.md (`--help`)
  semi-active  the valve strategies in the closed loop: docs/semi_active.md, docs/figures/semi_active_*.png (`--help`)
  sweep      a parameter sweep of a TOML config on Dask: target/sweeps/<name>/ (`--help`)
  engine     the native run engine serving cases on stdin (`serve DIR`; the sweep starts it)
  cosim      one run of the Rust co-simulation master on packed FMUs, as fmpy's or libcosim's
             SSP master exchanges (`--help`; the SSP tests' reference)";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("fmu") => fmu::run(&args[1..]),
        Some("simulate") => simulate::run(&args[1..]),
        Some("test") => test::run(&args[1..]),
        Some("setup-cross") => cross::setup(),
        Some("cross-test") => test::cross(&args[1..]),
        Some("bench") => bench::run(&args[1..]),
        Some("paper") => paper::run(&args[1..]),
        Some("picture") => picture::run(&args[1..]),
        Some("validity") => validity::run(&args[1..]),
        Some("ssp") => ssp::run(&args[1..]),
        Some("bump") => bump::run(&args[1..]),
        Some("liftoff") => liftoff::run(&args[1..]),
        Some("semi-active") => semi_active::run(&args[1..]),
        Some("sweep") => sweep::run(&args[1..]),
        Some("engine") => engine::run(&args[1..]),
        Some("cosim") => cosim::run(&args[1..]),
        Some("help" | "--help" | "-h") => {
            println!("{USAGE}");
            Ok(())
        }
        Some(other) => Err(format!("unknown task {other:?}\n\n{USAGE}").into()),
        None => Err(USAGE.into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::FAILURE
        }
    }
}
