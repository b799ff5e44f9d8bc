//! `cargo xtask <task>`: see `USAGE`.

use std::process::ExitCode;

use xtask::{package, simulate, test_runner};

const USAGE: &str = "\
usage: cargo xtask <task>

tasks:
  fmu        build the release library and pack target/fmu/VehicleCargo.fmu
  simulate   drive the packed FMU over an ISO 8608 road (see `cargo xtask simulate --help`)
  test       cargo tests, FMU packing, then the Python harness in fmu-tests/";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("fmu") => package::build().map(drop),
        Some("simulate") => simulate::run(&args[1..]),
        Some("test") => test_runner::run(),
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
