//! The build-time half of the FMI layer, for an FMU crate's build.rs: the modelDescription
//! source is the single source of truth of a model's variable table, and this crate renders
//! everything from it: the Rust table the runtime reads, the FMI 2.0 modelDescription
//! ([`fmi2`]), its FMI 3.0 translation ([`fmi3`], made from the rendered FMI 2.0 description,
//! so whatever FMI 2.0 derives FMI 3.0 gets the same) and each standard's documentation page.
//! A crate of its own so that the runtime crates fmi2 and fmi3 know nothing of each other.

pub mod fmi2;
pub mod fmi3;
