"""The road_truck SSP (systems/road_truck, packed by `cargo xtask fmu` as target/ssp/road_truck.ssp):
RoadProfile.q1..q4 -> VehicleCargo.q1..q4, co-simulated by fmpy's simulate_ssp and by libcosim
(from the SSP, and assembled in code with connect_real_variables). Each must equal, bit for bit,
the Rust co-simulation master (`xtask cosim`, road_system.rust_master) on the same FMUs with that
master's start and clock (road_system.py says which: fmpy holds q = 0 over the first step and
adds up its steps, libcosim holds q(t_0) and counts nanoseconds; both hold q(t_k) over step k
after that).
"""
import pathlib
import zipfile

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd

from studies import road_system as rs
from conftest import packed
from studies.road_system import OUTPUTS, QS

H = 0.0025
N = 800                 # 2 s of the paper's case


@pytest.fixture(scope="module")
def ssp():
    return packed(rs.ssp_file(), "ROADTRUCK_SSP")


def assert_matches(run, reference):
    diff, scale = rs.max_difference(run, reference)
    print(f"max |co-simulation - Rust master| {diff:.1e}, outputs up to {scale:.2f}")
    assert scale > 1.0, "the road did not excite the truck"
    for o in OUTPUTS:
        np.testing.assert_array_equal(run[f"VehicleCargo.{o}"], reference[f"VehicleCargo.{o}"], err_msg=o)
    np.testing.assert_allclose(run["t"], reference["t"], rtol=0, atol=1e-12)


def test_the_ssp_holds_the_ssd_both_fmus_and_the_parameter_sets(ssp):
    names = zipfile.ZipFile(ssp).namelist()
    assert names[0] == "SystemStructure.ssd"
    for name in ("resources/RoadProfile.fmu", "resources/VehicleCargo.fmu", "resources/paper_case_road.ssv",
                 "resources/paper_case_truck.ssv"):
        assert name in names
    ssd = read_ssd(ssp)                       # validates against the SSP 1.0 schema
    assert [c.name for c in ssd.system.elements] == ["RoadProfile", "VehicleCargo"]
    assert [(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections] \
        == [("RoadProfile", q, "VehicleCargo", q) for q in QS]
    # The paper's case: class B, 20 m/s, seed 1, VehicleCargo's wheelbase.
    road = {k: rs.typed(*v) for k, v in rs.bindings(ssp)["RoadProfile"].items()}
    assert road == {"road_class": 2, "seed": 1, "speed": 20.0, "wheelbase": 6.5, "lr_correlation": 0.0}
    assert rs.default_experiment(ssp) == (60.0, 0.0025)
    # The packed FMUs are the ones `cargo xtask fmu` packed beside it.
    with zipfile.ZipFile(ssp) as archive:
        assert archive.read("resources/RoadProfile.fmu") == pathlib.Path(rs.road_profile_fmu()).read_bytes()
        assert archive.read("resources/VehicleCargo.fmu") == pathlib.Path(rs.vehicle_cargo_fmu()).read_bytes()


def test_fmpy_simulate_ssp_equals_the_rust_master_with_its_start(ssp):
    run = rs.run_fmpy(ssp, N, H)
    reference = rs.rust_master(ssp, N, H, "fmpy")
    assert_matches(run, reference)
    # The parameter set took effect, and the connection holds the road of the communication point:
    # RoadProfile's road (the same alone in the run engine), 0 over the first step.
    np.testing.assert_allclose(run["RoadProfile.distance"], 20.0 * run["t"], rtol=1e-12)
    q = rs.road_alone(ssp, N, H)
    for i, x in enumerate(QS):
        np.testing.assert_array_equal(run[f"RoadProfile.{x}"], q[1:, i])
        np.testing.assert_array_equal(reference[f"RoadProfile.{x}"], q[1:, i])
    np.testing.assert_array_equal(reference["held"][1:], q[1:N])
    assert np.all(reference["held"][0] == 0.0) and np.max(np.abs(q)) > 0.005


def test_libcosim_from_the_ssp_equals_the_rust_master_with_its_start(ssp):
    run = rs.run_libcosim_ssp(ssp, N)
    reference = rs.rust_master(ssp, N, H, "libcosim")
    assert_matches(run, reference)
    np.testing.assert_allclose(run["RoadProfile.distance"], 20.0 * run["t"], rtol=1e-12)
    for x in QS:
        np.testing.assert_array_equal(run[f"RoadProfile.{x}"], reference[f"RoadProfile.{x}"])
    # libcosim's truck holds the road of t_0 over the first step, then the road after each step.
    road = np.column_stack([reference[f"RoadProfile.{x}"] for x in QS])
    np.testing.assert_array_equal(reference["held"][1:], road[:-1])
    np.testing.assert_array_equal(reference["held"][0], rs.road_alone(ssp, 1, H)[0])


def test_libcosim_connected_in_code_equals_the_rust_master_with_its_start(ssp):
    run = rs.run_libcosim_connected(ssp, N, H)
    assert_matches(run, rs.rust_master(ssp, N, H, "libcosim"))


def test_the_rust_masters_starts_differ_as_fmpys_and_libcosims(ssp):
    # The reference could pass by copying one master: its two starts must differ where the
    # masters' do (the first step's road), and nowhere else (the road after it).
    fmpy_start, cosim_start = rs.rust_master(ssp, N, H, "fmpy"), rs.rust_master(ssp, N, H, "libcosim")
    assert np.all(fmpy_start["held"][0] == 0.0) and np.any(cosim_start["held"][0] != 0.0)
    np.testing.assert_allclose(fmpy_start["held"][1:], cosim_start["held"][1:], rtol=0, atol=1e-12)
    assert np.max(np.abs(fmpy_start["VehicleCargo.cargo2_acc_z"][:40] - cosim_start["VehicleCargo.cargo2_acc_z"][:40])) > 0.1


def test_fmpy_and_libcosim_differ_only_by_their_start(ssp):
    # fmpy starts the truck at equilibrium for q = 0 and holds 0 over the first step; libcosim
    # starts it at equilibrium for q(t_0). The difference is a decaying start transient.
    fmpy_run, cosim_run = rs.run_fmpy(ssp, N, H), rs.run_libcosim_ssp(ssp, N)
    gap = np.max(np.abs(np.column_stack([fmpy_run[f"VehicleCargo.{o}"] - cosim_run[f"VehicleCargo.{o}"]
                                         for o in OUTPUTS])), axis=1)
    assert gap[:40].max() > 1.0 and gap[-40:].max() < 0.05 * gap[:40].max(), (gap[:40].max(), gap[-40:].max())


def test_parameter_overrides_reach_both_fmus_in_fmpy(ssp):
    # A speed bump at 10 m and leaf springs: set through simulate_ssp's parameter_set.
    overrides = {"RoadProfile.event1_kind": 1, "RoadProfile.event1_position": 10.0,
                 "VehicleCargo.rearSuspension": 2}
    run = rs.run_fmpy(ssp, N, H, overrides)
    reference = rs.rust_master(ssp, N, H, "fmpy", overrides)
    assert_matches(run, reference)
    assert np.max(run["RoadProfile.q1"]) > 0.04
    plain = rs.run_fmpy(ssp, N, H)
    assert np.max(np.abs(run["VehicleCargo.cargo2_acc_z"] - plain["VehicleCargo.cargo2_acc_z"])) > 1.0
