//! VehicleCargo: an FMI 2.0 Co-Simulation FMU of a truck carrying two stacked cargo layers.
//!
//! - [`model`]: the physics (MODEL.md), with no notion of FMI;
//! - [`fmi`]: a generic FMI 2.0 Co-Simulation layer, with no notion of trucks;
//! - [`vehicle_cargo`]: the glue between them, and the exported C API;
//! - [`package`]: what `cargo xtask fmu` packs next to the binary.

pub mod fmi;
pub mod model;
pub mod package;
pub mod vehicle_cargo;

crate::export_fmi2!(vehicle_cargo::VehicleCargo);
