//! `cargo xtask ssp`: runs `target/ssp/road_truck.ssp` (packed by `cargo xtask fmu`, see
//! `archive::ssp`) in fmpy and in libcosim through `studies/road_system.py`, checks each against
//! the Rust master (`cargo xtask cosim`, run by the release engine program) and prints the RMS
//! table.

use crate::tasks;
use crate::{paths, python, Result};

const USAGE: &str = "\
usage: cargo xtask ssp [options]

Packs the FMUs and target/ssp/road_truck.ssp (RoadProfile.q1..q4 -> VehicleCargo.q1..q4, the
paper's case: ISO 8608 class B, 20 m/s, seed 1), runs the system in fmpy (simulate_ssp) and in
libcosim (CosimExecution.from_ssp_file), checks both against the Rust co-simulation master on the
same FMUs exchanging as each does (`cargo xtask cosim`), and prints the RMS of every output.

options:
  --stop-time S   simulated seconds (default: the SSD's DefaultExperiment, 60)
  --step H        communication step in s (default: the SSD's OSP annotation, 0.0025)
  --masters LIST  comma-separated, of fmpy, libcosim (default fmpy,libcosim)
  --leaf          add an fmpy run with rearSuspension = leaf, and E = (rms_leaf - rms_air)/rms_leaf";

/// `cargo xtask ssp [options]`: the options go to `python -m road_system`.
pub fn run(args: &[String]) -> Result<()> {
    if args.iter().any(|arg| arg == "--help" || arg == "-h") {
        println!("{USAGE}");
        return Ok(());
    }
    tasks::fmu::build()?;
    let engine = tasks::engine::build()?;
    let mut arguments = vec!["--ssp".to_owned(), paths::ssp_path().display().to_string()];
    arguments.extend_from_slice(args);
    python::run_module_on_engine("studies.road_system", &arguments, &engine)
}
