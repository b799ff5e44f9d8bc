//! `cargo xtask engine serve DIR`: the native run engine (`xtask::engine`) as a process that
//! serves cases on stdin, and `build`, which makes the release binary the sweep and the paper
//! study start (a debug build would step the road at a fraction of the FMU's speed).

use std::path::{Path, PathBuf};

use crate::{command, engine, paths, Result};

const USAGE: &str = "\
usage: cargo xtask engine serve DIR

Loads the FMU extracted at DIR (modelDescription.xml, binaries/linux64/*.so) and runs the cases
read on stdin, answering each with one line of JSON on stdout (the protocol: docs/sweeps.md,
\"The run engine\"). The sweep's workers and the paper study start it themselves.";

pub fn run(args: &[String]) -> Result<()> {
    match args {
        [serve, dir] if serve == "serve" => engine::serve::serve(Path::new(dir)),
        [help] if help == "--help" || help == "-h" => {
            println!("{USAGE}");
            Ok(())
        }
        _ => Err(USAGE.into()),
    }
}

/// Builds the release xtask into <target>/engine (cargo rebuilds only what changed) and returns
/// its path: the program to run as `<path> engine serve DIR`. A target folder of its own,
/// because xtask builds vehicle-cargo as a dependency (its rlib alone) and the FMU's library is
/// built with `--lib` (cdylib and rlib): in one folder the two builds share its artifacts, each
/// invalidated the other, and every sweep recompiled vehicle-cargo and xtask (80 s on 2 cores).
pub fn build() -> Result<PathBuf> {
    let target = paths::target_dir().join("engine");
    command::run(command::cargo().args(["build", "--quiet", "--release", "-p", "xtask", "--target-dir"]).arg(&target))?;
    Ok(target.join("release").join(format!("xtask{}", std::env::consts::EXE_SUFFIX)))
}
