"""The FMI 3.0 archive (target/fmu/fmi3/VehicleCargo.fmu) through fmpy: valid, equal to the FMI
2.0 Co-Simulation of the same binary, and its derivatives (adjoint ones, which only FMI 3.0 has,
directional and output ones) agreeing with what FMI 2.0 says of the same point; its event
indicators, named as FMI 2.0's and located by fmpy's CVode as FMI 2.0's are.

Its FMU states, serialization, time, refusals and error state, and its directional and output
derivatives against finite differences, are test_capabilities.py's and test_hardening.py's,
which run on FMI 3.0 Co-Simulation and Model Exchange as on FMI 2.0."""
import zipfile
from xml.etree import ElementTree

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from studies import reference_model as rm
from conftest import INPUTS, fmutool_check
from test_simulate import road_table

# Locals and pressures too: a state that drifts apart shows there before it reaches an output.
COMPARED = list(rm.OUTPUT_NAMES) + list(rm.PRESSURE_NAMES) + list(rm.H_NAMES) + list(rm.DOF_NAMES)

CASES = {
    "default": {},
    "leaf": {"rearSuspension": 2},
    "rk4": {"integrator": 2},
    "stiff-pneumatics": {"RF": 1e5},
}


@pytest.fixture(scope="module")
def md3(fmi3_fmu_path):
    return fmpy.read_model_description(fmi3_fmu_path)


def test_fmpy_validates_the_fmi3_archive(fmi3_fmu_path, md3):
    assert validate_fmu(fmi3_fmu_path) == []
    assert md3.fmiVersion == "3.0" and md3.coSimulation is not None


def fmi2_event_indicators(fmu_path):
    """The names and descriptions the FMI 2.0 archive gives its event indicators (fmpy does not
    read vendor annotations)."""
    with zipfile.ZipFile(fmu_path) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    return [(e.get("name"), e.get("description"))
            for e in root.findall("VendorAnnotations/Tool[@name='eventIndicators']/EventIndicators/EventIndicator")]


def test_fmi3_description_has_the_fmi2_variables_time_and_the_event_indicators(md3, model_description, fmu_path):
    fmi2 = {v.name: v for v in model_description.modelVariables}
    fmi3 = {v.name: v for v in md3.modelVariables}
    indicators = fmi2_event_indicators(fmu_path)
    assert md3.instantiationToken == model_description.guid
    assert set(fmi3) == set(fmi2) | {"time"} | {name for name, _ in indicators}
    # Each event indicator a local continuous Float64 after time, in FMI 2.0's order.
    assert len(indicators) == model_description.numberOfEventIndicators == md3.numberOfEventIndicators == 20
    assert [(u.variable.name, u.variable.description) for u in md3.eventIndicators] == indicators
    time = fmi3["time"].valueReference
    for k, u in enumerate(md3.eventIndicators):
        v = u.variable
        assert (v.type, v.causality, v.variability, v.valueReference) == ("Float64", "local", "continuous",
                                                                          time + 1 + k), v.name
    assert fmi3["time"].causality == "independent"
    for name, v in fmi2.items():
        w = fmi3[name]
        assert (w.valueReference, w.causality, w.variability, w.start, w.unit) == \
            (v.valueReference, v.causality, v.variability, v.start, v.unit), name
        assert w.type == {"Real": "Float64", "Enumeration": "Enumeration", "Integer": "Int32"}[v.type], name
    outputs = [u.variable.name for u in md3.outputs]
    assert outputs == [u.variable.name for u in model_description.outputs]
    deps3 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md3.outputs}
    deps2 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in model_description.outputs}
    assert deps3 == deps2 and "q1" in deps3["wheel_load_fl"] and "q2" not in deps3["wheel_load_fl"]


def test_fmutool_checks_the_fmi3_archive(fmi3_fmu_path, tmp_path):
    fmutool_check(fmi3_fmu_path, tmp_path, version="3.0")


@pytest.mark.parametrize("case", CASES)
def test_fmi3_cs_equals_fmi2_cs(case, fmu_path, fmi3_fmu_path):
    """The same core behind both: every compared variable equal to 1e-12 of its peak."""
    t = np.linspace(0.0, 3.0, 1201)
    runs = [fmpy.simulate_fmu(path, start_values=CASES[case], input=road_table(t), output=COMPARED,
                              output_interval=0.0025, stop_time=3.0, fmi_type="CoSimulation")
            for path in (fmu_path, fmi3_fmu_path)]
    fmi2, fmi3 = runs
    assert len(fmi2) == len(fmi3) == 1201
    np.testing.assert_array_equal(fmi2["time"], fmi3["time"])
    for name in COMPARED:
        peak = max(np.max(np.abs(fmi2[name])), 1e-300)
        assert np.max(np.abs(fmi3[name] - fmi2[name])) <= 1e-12 * peak, name
        assert np.max(np.abs(fmi2[name])) > 0 or name in rm.PRESSURE_NAMES, name


@pytest.fixture
def slaves(fmu_path, fmi3_fmu_path, model_description, md3, tmp_path):
    """An FMI 2.0 and an FMI 3.0 slave of the same binary, both initialized and 0.5 s into the
    same mixed road."""
    made = []
    for path, md, cls in ((fmu_path, model_description, FMU2Slave), (fmi3_fmu_path, md3, FMU3Slave)):
        d = tmp_path / md.fmiVersion
        fmpy.extract(path, str(d))
        token = md.guid if md.fmiVersion == "2.0" else md.instantiationToken
        made.append(cls(guid=token, unzipDirectory=str(d), modelIdentifier="VehicleCargo", instanceName="cmp"))
    s2, s3 = made
    vr = {v.name: v.valueReference for v in md3.modelVariables}
    ins = [vr[q] for q in INPUTS]
    table = road_table(np.arange(0, 0.5, 0.005))
    s2.instantiate()
    s2.setupExperiment(startTime=0.0)
    s2.enterInitializationMode()
    s2.exitInitializationMode()
    s3.instantiate()
    s3.enterInitializationMode(startTime=0.0)
    s3.exitInitializationMode()
    for row in table:
        u = [row[q] for q in INPUTS]
        s2.setReal(ins, u)
        s3.setFloat64(ins, u)
        s2.doStep(row["time"], 0.005)
        s3.doStep(row["time"], 0.005)
    yield s2, s3, vr
    for s in made:
        s.terminate()
        s.freeInstance()


def test_directional_and_adjoint_derivatives_agree_with_fmi2(slaves):
    s2, s3, vr = slaves
    unknowns = [vr[n] for n in ("wheel_load_fl", "wheel_load_fr", "wheel_load_rl", "floor_acc_z", "h_rl")]
    knowns = [vr[q] for q in INPUTS]
    seed = [1.0, -2.0, 0.5, 3.0]
    d2 = s2.getDirectionalDerivative(unknowns, knowns, seed)
    d3 = s3.getDirectionalDerivative(unknowns, knowns, seed)
    assert d3 == d2 and any(abs(x) > 1 for x in d3)
    # Jᵀ·w from the adjoint equals (J column by column)ᵀ·w.
    w = [0.3, -1.0, 2.0, 0.7, 5.0]
    jac = np.column_stack([s2.getDirectionalDerivative(unknowns, [k], [1.0]) for k in knowns])
    adjoint = s3.getAdjointDerivative(unknowns, knowns, w, nSensitivity=len(knowns))
    np.testing.assert_allclose(adjoint, jac.T @ np.array(w), rtol=1e-14, atol=1e-9)
    assert abs(adjoint[0]) > 1


def test_output_derivatives_agree_with_fmi2(slaves):
    s2, s3, vr = slaves
    names = ("h_fl", "h_rr", "body_fl_z_vel", "p1_rl")
    refs = [vr[n] for n in names]
    assert s3.getOutputDerivatives(refs, [1] * len(refs)) == s2.getRealOutputDerivatives(refs, [1] * len(refs))


# Model Exchange: fmpy's own loop on both archives, and against the exact Co-Simulation integrator.
from test_model_exchange import DAMPED, co_simulation, fmpy_model_exchange, road, worst  # noqa: E402
from test_model_exchange_nonlinear import (  # noqa: E402
    assert_equal_to_the_adaptive_co_simulation, assert_the_first_contact_change_located, block_runs)

SOLVERS = {
    "CVode": dict(solver="CVode", relative_tolerance=1e-10),
    "Euler": dict(solver="Euler", step_size=1e-4, output_interval=1e-4),
}
# Both archives declare the 20 contacts as event indicators (constant in the linear mode), so
# CVode carries the same root functions behind both and takes the same steps: identical (0
# measured), as Euler.
SAME_SOLUTION = {"CVode": 1e-12, "Euler": 1e-12}


def test_fmi3_description_declares_the_fmi2_states_and_nominals(md3, model_description):
    assert md3.modelExchange is not None and md3.modelExchange.modelIdentifier == "VehicleCargo"
    states2 = [(d.variable.name, d.variable.derivative.name) for d in model_description.derivatives]
    states3 = [(d.variable.name, d.variable.derivative.name) for d in md3.derivatives]
    assert states3 == states2 and len(states3) == 44
    nominals = {d.variable.derivative.name: float(d.variable.derivative.nominal) for d in md3.derivatives}
    assert nominals["p1_rl"] == 1e5 and nominals["body_z"] == 1e-3


@pytest.mark.parametrize("solver", SOLVERS)
def test_fmi3_model_exchange_in_fmpy_equals_fmi2_model_exchange(solver, fmu_path, fmi3_fmu_path, model_description):
    """The same solver on the same right-hand side behind both standards' functions."""
    outputs = [u.variable.name for u in model_description.outputs]
    t, q = road(0.5)
    fmi2, fmi3 = (fmpy_model_exchange(path, DAMPED, t, q, outputs, held=True, **SOLVERS[solver])
                  for path in (fmu_path, fmi3_fmu_path))
    assert np.all(np.isfinite(fmi3))
    error, name = worst(fmi3, fmi2, outputs)
    assert error <= SAME_SOLUTION[solver], f"{name}: {error:.2e} of its peak"


@pytest.mark.parametrize("rf", [None, 1e5], ids=["default RF", "RF 1e5"])
def test_fmi3_model_exchange_with_cvode_equals_co_simulation_with_held_inputs(rf, fmi3_fmu_path, model_description,
                                                                             unzipdir):
    outputs = [u.variable.name for u in model_description.outputs]
    start = dict(DAMPED, **({"RF": rf} if rf else {}))
    t, q = road(2.0)
    expected = co_simulation(model_description, unzipdir, start, t, q, outputs, hold=True)
    actual = fmpy_model_exchange(fmi3_fmu_path, start, t, q, outputs, held=True, solver="CVode",
                                 relative_tolerance=1e-10)
    error, name = worst(actual[:-1], expected[:-1], outputs)
    assert error <= 1e-4, f"{name}: {error:.2e} of its peak"


@pytest.fixture(scope="module")
def bumps(fmu_path, fmi3_fmu_path, model_description, unzipdir):
    """test_model_exchange_nonlinear.py's 12 cm block, CVode on each standard's Model Exchange."""
    return {version: block_runs(path, model_description, unzipdir)
            for version, path in (("2.0", fmu_path), ("3.0", fmi3_fmu_path))}


def test_fmi3_cvode_locates_the_lift_off_and_equals_the_adaptive_co_simulation(bumps):
    """The event indicators are FMI 3.0's too: CVode locates the first contact change, and the run
    equals the adaptive Co-Simulation within the FMI 2.0 test's bar (1.3e-6 measured, as FMI
    2.0's; without the indicators FMI 3.0 located nothing and read 1.8e-6, so the bar alone
    would not tell)."""
    assert_the_first_contact_change_located(bumps["3.0"])
    assert_equal_to_the_adaptive_co_simulation(bumps["3.0"])


def test_fmi3_cvode_puts_every_state_event_where_fmi2_does(bumps):
    """The same root functions behind both standards: the same event times and outputs, exactly."""
    fmi2, fmi3 = bumps["2.0"], bumps["3.0"]
    off_grid = [x for x in fmi3["times"] if np.min(np.abs(x - fmi3["t"])) > 1e-9]
    assert len(off_grid) > 100, f"{len(off_grid)} state events located"
    assert np.array_equal(fmi3["times"], fmi2["times"])
    assert np.array_equal(fmi3["me"], fmi2["me"])
