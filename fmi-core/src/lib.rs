//! What every FMI standard's layer shares, whatever its C names: the registry of live handles.

pub mod handles;
