"""The FMU in importers other than fmpy: fmu-manipulation-toolbox's checker, libcosim (the
Open Simulation Platform's C++ master, with its own FMI Library) running two instances at once,
and Ecos (a C++ master with its own FMI 2.0 and 3.0 loaders) running either archive.
"""
import subprocess

import numpy as np
import pytest

from studies import reference_model as rm
from studies import road_system
from studies import signals
from conftest import INPUTS, fmutool_check

H = 0.0025
STEP_NS = 2_500_000            # libcosim counts time in integer nanoseconds
OUTPUTS = rm.OUTPUT_NAMES


def test_fmutool_check_reports_no_error(fmu_path, tmp_path):
    fmutool_check(fmu_path, tmp_path)


@pytest.fixture(scope="module")
def libcosim():
    """libcosimpy's classes, after making sure the Debian package libtbb12 it links is there."""
    try:
        road_system.ensure_libtbb()
    except (RuntimeError, subprocess.CalledProcessError) as error:
        pytest.fail(f"libcosimpy cannot load: {error}", pytrace=False)
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    return CosimExecution, CosimLocalSlave, CosimObserver, CosimManipulator


N = 200
CASES = {
    "truck_a": (dict(RF=2e6, Mc=5000.0), signals.mixed_road(np.arange(N) * H)),
    "truck_b": (dict(P10=0.7e6, Kc=5e5, Cc=4000.0, Ctfl=500.0),
                signals.sine_on(np.arange(N) * H, 4.1, [0, 2], 0.008) + [0.003, 0.0, 0.0, 0.001]),
}
READ = OUTPUTS + ("body_z", "cargo2_z", "p1_rl", "h_rr")


def assert_as_fmpy(master, rows, start, u, run_fmu):
    """`rows` (READ after each step) equal fmpy's FMI 2.0 run of the case to 1e-12 of each
    variable's excursion, on a road that excites the truck."""
    expected = run_fmu(start, u, H, read=READ)
    fmpy_rows = np.column_stack([expected[n][1:] for n in READ])
    assert np.max(np.abs(fmpy_rows[:, :len(OUTPUTS)])) > 0.1, "the road did not excite the truck"
    peaks = np.max(np.abs(fmpy_rows - fmpy_rows[0]), axis=0)
    errors = np.max(np.abs(rows - fmpy_rows), axis=0) / peaks
    worst = int(np.argmax(errors))
    print(f"\n{master} vs fmpy FMI 2.0: max relative error {errors[worst]:.1e} ({READ[worst]}), "
          f"bit-identical: {np.array_equal(rows, fmpy_rows)}")
    assert errors[worst] <= 1e-12, {n: f"{e:.1e}" for n, e in zip(READ, errors) if e > 1e-12}


def test_two_instances_in_libcosim_give_what_fmpy_gives(libcosim, fmu_path, variables, run_fmu):
    CosimExecution, CosimLocalSlave, CosimObserver, CosimManipulator = libcosim
    vr = {n: v.valueReference for n, v in variables.items()}
    execution = CosimExecution.from_step_size(step_size=STEP_NS)
    index = {name: execution.add_local_slave(CosimLocalSlave(fmu_path=fmu_path, instance_name=name))
             for name in CASES}
    assert sorted(index.values()) == [0, 1]
    observer = CosimObserver.create_last_value()
    assert execution.add_observer(observer)
    manipulator = CosimManipulator.create_override()
    assert execution.add_manipulator(manipulator)

    # What docs/interface.md and docs/capabilities.md say of libcosim: Real variables only, enumerations ignored.
    seen = {v.name.decode() for v in execution.slave_variables(index["truck_a"])}
    assert {"RF", "Mc", "q1", "floor_acc_z", "p1_rl"} <= seen
    assert "rearSuspension" not in seen and "integrator" not in seen

    # Parameters and the first inputs as initial values: the run starts at that equilibrium.
    for name, (start, u) in CASES.items():
        for p, value in {**start, **dict(zip(INPUTS, u[0]))}.items():
            assert execution.real_initial_value(index[name], vr[p], float(value)), p
    in_refs = [vr[n] for n in INPUTS]
    rows = {name: [] for name in CASES}
    for k in range(N):
        # An override set before step() is applied to that step, which starts at t_k: the same
        # held input as fmpy's setReal at t_k followed by doStep(t_k, H).
        if k > 0:
            for name, (_, u) in CASES.items():
                assert manipulator.slave_real_values(index[name], in_refs, [float(x) for x in u[k]])
        assert execution.step(), f"libcosim step {k} failed"
        for name in CASES:
            rows[name].append(observer.last_real_values(index[name], [vr[n] for n in READ]))
    assert execution.status().current_time == N * STEP_NS

    for name, (start, u) in CASES.items():
        assert_as_fmpy(f"libcosim {name}", np.array(rows[name]), start, u, run_fmu)
    a, b = (np.array(rows[n]) for n in CASES)
    assert not np.allclose(a, b), "the two instances gave the same results"


@pytest.mark.parametrize("archive", ["fmi2", "fmi3"])
def test_ecos_runs_either_archive_as_fmpy_runs_fmi2(archive, fmu_path, fmi3_fmu_path, run_fmu):
    """Ecos (ecospy's CLI library) loads the FMI 2.0 or the FMI 3.0 archive, takes parameters as
    a parameter set and inputs between steps, and gives what fmpy gives with FMI 2.0 to 1e-12.
    What it does not take: FMI 3.0 enumerations (it skips `rearSuspension`, `integrator`,
    `levelling`, `modelType` with a warning), so the case keeps their defaults."""
    from ecospy import EcosSimulation, EcosSimulationStructure

    start, u = CASES["truck_a"]
    path = fmu_path if archive == "fmi2" else fmi3_fmu_path
    rows = []
    with EcosSimulationStructure() as structure:
        structure.add_model("truck", path)
        structure.add_parameter_set("case", {f"truck::{p}": v for p, v in start.items()})
        with EcosSimulation(structure=structure, step_size=H) as sim:
            for name, value in zip(INPUTS, u[0]):
                sim.set_real(f"truck::{name}", float(value))
            assert sim.init(parameter_set="case"), "Ecos could not initialize the FMU"
            assert sim.get_real("truck::RF") == start["RF"], "the parameter set was not applied"
            for k in range(N):
                for name, value in zip(INPUTS, u[k]):
                    sim.set_real(f"truck::{name}", float(value))
                sim.step()
                rows.append([sim.get_real(f"truck::{n}") for n in READ])
            assert abs(sim.get_time() - N * H) < 1e-9
            sim.terminate()
    assert_as_fmpy(f"Ecos {archive}", np.array(rows), start, u, run_fmu)
