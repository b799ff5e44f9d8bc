"""The product side of the Python code: what `cargo xtask sweep`, `paper`, `bump`, `liftoff` and `ssp`
run, on top of the native run engine (`engine`, driving the packed FMU through its C ABI)
and, for cross-checks and hand-stepped systems, fmpy (`fmu_driver`).

- `engine`: the client of `xtask engine serve` (docs/sweeps.md, "The run engine");
- `fmu_driver`: the one fmpy driver of an FMU instance (the SSP systems, `sweep --fmpy`);
- `sweep`: parameter sweeps on Dask (`python -m studies.sweep CONFIG`, docs/sweeps.md);
- `paper`: the studies of the paper (`python -m studies.paper`, docs/validation.md);
- `bump`: the speed-bump study on the engine (`python -m studies.bump`, docs/bump.md);
- `liftoff`: the lift-off study of the nonlinear mode (`python -m studies.liftoff`, docs/liftoff.md);
- `road_system`, `loop_system`: the SSP systems in fmpy and libcosim (`cargo xtask ssp`);
- `signals`: test signals and phasor fits shared by the studies and the tests.

Type-checked by mypy (`cargo xtask test`, studies/mypy.ini).
"""
