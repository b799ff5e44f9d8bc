"""The product side of the Python code: what `cargo xtask sweep`, `paper`, `bump`, `liftoff` and `ssp`
run, on top of the Rust FMU host: the native run engine (`engine`, driving the packed FMU through
its C ABI) and the co-simulation master (`cargo xtask cosim`, the SSP systems' reference). Its
only FMU access of its own is fmpy itself, for the cross-checks about fmpy (simulate_ssp, the
sweeps' `--fmpy` path on fmpy's FMU2Slave).

- `engine`: the client of `xtask engine serve` (docs/sweeps.md, "The run engine");
- `sweep`: parameter sweeps on Dask (`python -m studies.sweep CONFIG`, docs/sweeps.md);
- `paper`: the studies of the paper (`python -m studies.paper`, docs/validation.md);
- `bump`: the speed-bump study on the engine (`python -m studies.bump`, docs/bump.md);
- `liftoff`: the lift-off study of the nonlinear mode (`python -m studies.liftoff`, docs/liftoff.md);
- `road_system`, `loop_system`: the SSP systems in fmpy and libcosim, against the Rust master (`cargo xtask ssp`);
- `signals`: test signals and phasor fits shared by the studies and the tests.

Type-checked by mypy (`cargo xtask test`, studies/mypy.ini).
"""
