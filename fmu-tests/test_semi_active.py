"""The semi_active SSP (systems/semi_active, packed by `cargo xtask fmu` as
target/ssp/semi_active.ssp): RoadProfile drives VehicleCargo, whose rear sensors drive
ValveController, whose valves drive VehicleCargo's. Co-simulated by fmpy's simulate_ssp and by
libcosim (from the SSP, and assembled in code). Each master must equal, bit for bit, the Rust
co-simulation master (`xtask cosim`, road_system.rust_master) exchanging as that master does
(loop_system.py: both exchange Jacobi style, and they differ only in what they hold over the
first step and in how they count time); the two masters then agree once that start has
died away, and the valves really switch in both. The semi-active study's own master
(`cargo xtask semi-active --trace`, natively in Rust) must be libcosim's run of the SSP.
"""
import pathlib
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd

from studies import loop_system as ls
from studies import road_system as rs
from conftest import packed, read_table, xtask
from studies.loop_system import OUTPUTS, SENSORS, VALVES
from studies.road_system import QS

H = 0.0025
N = 4000                # 10 s of the paper's road
SETTLED = 6.0           # s: from here on the two masters' start no longer shows (see the agreement test)


@pytest.fixture(scope="module")
def ssp():
    return packed(ls.ssp_file(), "SEMIACTIVE_SSP")


@pytest.fixture(scope="module")
def runs(ssp):
    """Each master's run of N steps, and the Rust master's exchanging as it does."""
    return {"fmpy": (rs.run_fmpy(ssp, N, H), rust_master(ssp, N, "fmpy")),
            "libcosim": (rs.run_libcosim_ssp(ssp, N, record=ls.RECORD), rust_master(ssp, N, "libcosim"))}


def rust_master(ssp, n, master, overrides=None):
    return rs.rust_master(ssp, n, H, master, overrides, record=OUTPUTS + SENSORS)


def truck_names():
    return [f"VehicleCargo.{o}" for o in OUTPUTS + SENSORS]


def assert_same(run, reference, names):
    for name in names:
        np.testing.assert_array_equal(run[name], reference[name], err_msg=name)
    np.testing.assert_allclose(run["t"], reference["t"], rtol=0, atol=1e-12)


def test_the_ssp_connects_the_loop_name_to_name(ssp):
    names = zipfile.ZipFile(ssp).namelist()
    assert names[0] == "SystemStructure.ssd"
    for name in ("resources/RoadProfile.fmu", "resources/VehicleCargo.fmu", "resources/ValveController.fmu",
                 "resources/paper_case_road.ssv", "resources/paper_case_truck.ssv", "resources/skyhook.ssv"):
        assert name in names
    ssd = read_ssd(ssp)                       # validates against the SSP 1.0 schema
    assert [c.name for c in ssd.system.elements] == ["RoadProfile", "VehicleCargo", "ValveController"]
    connections = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    # Every input of ValveController is fed by the VehicleCargo output of its name, and every valve
    # input of VehicleCargo by ValveController's output of its name.
    controller = fmpy.read_model_description(rs.valve_controller_fmu())
    truck = {v.name: v.causality for v in fmpy.read_model_description(rs.vehicle_cargo_fmu()).modelVariables}
    inputs = [v.name for v in controller.modelVariables if v.causality == "input"]
    assert sorted(inputs) == sorted(SENSORS)
    assert all(truck[name] == "output" for name in inputs)
    expected = ({("RoadProfile", q, "VehicleCargo", q) for q in QS}
                | {("VehicleCargo", s, "ValveController", s) for s in inputs}
                | {("ValveController", v, "VehicleCargo", v) for v in VALVES})
    assert connections == expected
    assert len(ssd.system.connections) == len(expected)
    # The paper's case, and skyhook (ValveController's start value, which libcosim cannot change).
    bound = {c: {k: rs.typed(*v) for k, v in values.items()} for c, values in rs.bindings(ssp).items()}
    assert bound["RoadProfile"] == {"road_class": 2, "seed": 1, "speed": 20.0, "wheelbase": 6.5,
                                    "lr_correlation": 0.0}
    assert bound["VehicleCargo"] == {"Mc": 3000.0, "P10": 570000.0, "RF": 500000.0}
    assert bound["ValveController"] == {"strategy": 3, "velocity_dead_band": 0.005, "compression_dead_band": 0.0005,
                                        "min_dwell_time": 0.02}
    start = {v.name: v.start for v in controller.modelVariables}
    assert start["strategy"] == "3"
    assert rs.default_experiment(ssp) == (60.0, 0.0025)
    with zipfile.ZipFile(ssp) as archive:
        for component in ("RoadProfile", "VehicleCargo", "ValveController"):
            assert archive.read(f"resources/{component}.fmu") == pathlib.Path(rs.FMUS[component]()).read_bytes()


def test_fmpy_simulate_ssp_is_the_rust_master_with_its_start(runs):
    run, loop = runs["fmpy"]
    assert_same(run, loop, truck_names() + [f"ValveController.{v}" for v in VALVES])
    # The connector VehicleCargo.valve_i after step k is the command it holds over step k + 1;
    # over the first step it holds 0 (closed), as every connector starts at 0.
    for i, v in enumerate(VALVES):
        np.testing.assert_array_equal(run[f"VehicleCargo.{v}"], run[f"ValveController.{v}"])
        np.testing.assert_array_equal(loop["held_valves"][1:, i], run[f"VehicleCargo.{v}"][:-1])
    assert np.all(loop["held_valves"][0] == 0.0)


def test_libcosim_from_the_ssp_is_the_rust_master_with_its_start(runs):
    run, loop = runs["libcosim"]
    assert_same(run, loop, truck_names() + [f"ValveController.{v}" for v in VALVES])
    # Its observer reports VehicleCargo.valve_i as held over the step just taken: the command read
    # after the step before. The first step holds the command for the truck's sensors at t_0.
    for i, v in enumerate(VALVES):
        np.testing.assert_array_equal(run[f"VehicleCargo.{v}"], loop["held_valves"][:, i])
        np.testing.assert_array_equal(run[f"VehicleCargo.{v}"][1:], run[f"ValveController.{v}"][:-1])


def test_libcosim_connected_in_code_equals_libcosim_from_the_ssp(ssp, runs):
    run, _ = runs["libcosim"]
    connected = rs.run_libcosim_connected(ssp, N, H, record=ls.RECORD)
    assert_same(connected, run, truck_names() + [f"ValveController.{v}" for v in VALVES])


def test_the_valves_switch_in_both_masters(runs):
    for master, (run, _) in runs.items():
        counts = [ls.switches(run[f"ValveController.{v}"]) for v in VALVES]
        print(f"{master}: {counts} switches in {N * H:g} s")
        # Skyhook on a class-B road at 20 m/s: about 30 switches a second a side, never faster
        # than its 20 ms dwell allows.
        assert all(50 < count <= N * H / 0.02 for count in counts), (master, counts)


def test_fmpy_and_libcosim_agree_once_their_start_has_died_away(runs):
    # fmpy holds q = 0, closed valves and zero sensors over the first step; libcosim holds q(t_0),
    # the sensors at t_0 and their command. The difference is a start transient: for a while the
    # controllers switch at different instants, then the same ones (the sensors differ by less
    # than their dead bands and signs decide), and what is left decays with the truck's slowest
    # modes to rounding (the masters' steps differ in the last bits: fmpy adds up h, libcosim
    # counts nanoseconds). Measured: the last differing switch at 0.61 s, differences below 1e-6
    # from 4.5 s and below 1e-9 from 8.8 s.
    fmpy_run, cosim_run = runs["fmpy"][0], runs["libcosim"][0]
    t = fmpy_run["t"]
    gap = np.max(np.abs(np.column_stack([fmpy_run[n] - cosim_run[n] for n in truck_names()])), axis=1)
    scale = max(np.max(np.abs(cosim_run[n])) for n in truck_names())
    settled = t >= SETTLED
    print(f"largest gap {gap.max():.2e} (outputs up to {scale:.2f}); from {SETTLED:g} s {gap[settled].max():.1e}")
    assert gap[t < 0.5].max() > 0.1, "the masters' starts should differ"
    assert gap[settled].max() <= 1e-6 * scale, gap[settled].max()
    # The same switching instants from 1 s on: the commands read after each step.
    late = t >= 1.0
    for v in VALVES:
        np.testing.assert_array_equal(fmpy_run[f"ValveController.{v}"][late], cosim_run[f"ValveController.{v}"][late])
    # RMS over [1 s, 10 s]: what a study would report.
    for name in truck_names():
        a, b = (np.sqrt(np.mean(run[name][late] ** 2)) for run in (fmpy_run, cosim_run))
        assert abs(a - b) <= 2e-3 * b, (name, a, b)


def test_fmpy_takes_another_strategy_from_the_parameter_set(ssp):
    # libcosim ignores Enumeration variables, so only fmpy can run the loop with another strategy.
    n = 400
    closed = rs.run_fmpy(ssp, n, H, {"ValveController.strategy": 2})
    assert np.all(closed["ValveController.valve_rl"] == 0.0) and np.all(closed["ValveController.valve_rr"] == 0.0)
    loop = rust_master(ssp, n, "fmpy", {"ValveController.strategy": 2})
    assert_same(closed, loop, truck_names())
    opened = rs.run_fmpy(ssp, n, H, {"ValveController.strategy": 1})
    assert np.all(opened["ValveController.valve_rl"] == 1.0)


def test_the_studys_master_is_libcosim_on_the_ssp(ssp, runs, tmp_path):
    # `cargo xtask semi-active` runs the loop natively (xtask::cosim, the Rust road): its
    # `--trace` mode runs the SSP's case with the packed FMUs. It must be libcosim's run: the same
    # start, the same Jacobi exchange, the same valves. The road differs in the last bits only
    # (RoadProfile adds up its steps, the study takes speed·t; libcosim's steps are whole
    # nanoseconds), so the outputs agree to rounding and every switch falls on the same step.
    csv = tmp_path / "trace.csv"
    done = rs.subprocess.run(xtask() + ["semi-active", "--trace", str(csv), "--stop-time", str(N * H)],
                             cwd=rs.ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    trace, units = read_table(csv)
    assert units["time"] == "s" and units["cargo2_acc_z"] == "m/s2" and units["valve_rl"] == "1"
    assert len(trace["time"]) == N + 1
    run, _ = runs["libcosim"]
    # libcosim's row k is after step k, at t_k+1: the trace's row k + 1.
    np.testing.assert_allclose(trace["time"][1:], run["t"], rtol=0, atol=1e-12)
    worst = 0.0
    for name in OUTPUTS + SENSORS:
        cosim = run[f"VehicleCargo.{name}"]
        diff = np.max(np.abs(trace[name][1:] - cosim))
        worst = max(worst, diff)
        assert diff <= 1e-9 * max(1.0, np.max(np.abs(cosim))), (name, diff)
    print(f"the study's master against libcosim: max |difference| {worst:.1e}")
    for v in VALVES:
        # The trace's valves at t_k are held from t_k; libcosim reports at row k the valves held
        # over step k, which starts at the trace's row k.
        np.testing.assert_array_equal(trace[v][:-1], run[f"VehicleCargo.{v}"])
        assert ls.switches(trace[v]) > 50
