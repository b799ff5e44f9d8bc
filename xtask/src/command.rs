//! Running child processes with their output shown, failing with the command line.

use std::process::Command;

use crate::{paths, Result};

/// The cargo that runs this task (`CARGO`, as cargo sets it), in the workspace root.
pub fn cargo() -> Command {
    let mut command = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    command.current_dir(paths::workspace_root());
    command
}

/// Runs `command` with inherited stdio; a non-zero exit is an error naming the command.
pub fn run(command: &mut Command) -> Result<()> {
    let status = command.status().map_err(|error| format!("cannot start {command:?}: {error}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{command:?} failed ({status})").into())
    }
}
