"""Model Exchange through fmpy's own solvers against the exact Co-Simulation integrator.

The same archive offers both interfaces. The host's CVode (tight tolerance, road inputs
interpolated linearly, the road velocities q1_vel..q4_vel given as the table's slopes, with
tyre damping) must give what Co-Simulation gives with first-order-hold inputs (the input
derivatives set before every step: exact for a piecewise-linear road), within 1e-4 of each
output's peak, at the default orifice resistance and at RF = 1e5 (stiffer pneumatics). Euler
runs too, and agrees as a first-order method can.
"""
from ctypes import c_double

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.sundials import CVodeSolver

from conftest import INPUTS, set_by_name

H = 0.01
ROAD_VELOCITIES = tuple(q + "_vel" for q in INPUTS)
DAMPED = dict(Ctfl=800.0, Ctfr=900.0, Ctrl=1500.0, Ctrr=1600.0)


@pytest.fixture(scope="session")
def outputs(model_description):
    return [v.name for v in model_description.modelVariables if v.causality == "output"]


def road(t_end):
    """A bumpy, asymmetric road sampled every H (linear in between), away from level at t = 0."""
    t = np.arange(0.0, t_end + H / 2, H)
    q = np.stack([0.01 * np.sin(2 * np.pi * 1.3 * t) + 0.004,
                  0.008 * np.sin(2 * np.pi * 2.1 * t + 1.0),
                  0.01 * np.sin(2 * np.pi * 1.7 * t - 2.0) + 0.006 * np.sin(2 * np.pi * 7.0 * t),
                  0.006 * np.sin(2 * np.pi * 2.9 * t - 1.0) + 0.005], axis=1)
    return t, q


def co_simulation(model_description, unzipdir, start, t, q, names, hold=False):
    """The exact integrator over the samples t: with first-order hold (each step's input
    derivatives the road's slope over it), or with the inputs held (`hold`: q and q_vel of the
    step's start, no input derivatives). Each point is read with the road velocity of the step
    that follows it (the last with the last step's), as the tyre damping sees it there."""
    vr = {v.name: v.valueReference for v in model_description.modelVariables}
    variables = {v.name: v for v in model_description.modelVariables}
    refs, in_refs, vel_refs = [vr[n] for n in names], [vr[n] for n in INPUTS], [vr[n] for n in ROAD_VELOCITIES]
    slave = FMU2Slave(guid=model_description.guid, unzipDirectory=unzipdir,
                      modelIdentifier=model_description.coSimulation.modelIdentifier, instanceName="cs")
    slave.instantiate()
    try:
        set_by_name(slave, variables, start)
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal(in_refs, list(q[0]))
        slave.exitInitializationMode()
        slopes = np.diff(q, axis=0) / H
        rows = []
        for k in range(len(t)):
            slope = list(slopes[min(k, len(slopes) - 1)])
            slave.setReal(in_refs, list(q[k]))
            if hold:
                slave.setReal(vel_refs, slope)
            else:
                slave.setRealInputDerivatives(in_refs, [1] * 4, slope)
            rows.append(slave.getReal(refs))
            if k < len(slopes):
                slave.doStep(currentCommunicationPoint=t[k], communicationStepSize=H)
        slave.terminate()
    finally:
        slave.freeInstance()
    return np.array(rows)


def cvode_with_linear_inputs(model_description, unzipdir, start, t, q, names, rtol=1e-10):
    """fmpy's CVode on FMU2Model with the road interpolated linearly: every right-hand side is
    evaluated with q(t) and its slope as q_vel (fmpy's own loop holds inputs between
    communication points). Restarted at every sample, where the slope jumps."""
    vr = {v.name: v.valueReference for v in model_description.modelVariables}
    variables = {v.name: v for v in model_description.modelVariables}
    refs, in_refs = [vr[n] for n in names], [vr[n] for n in INPUTS + ROAD_VELOCITIES]
    slopes = np.diff(q, axis=0) / H
    nx = model_description.numberOfContinuousStates
    fmu = FMU2Model(guid=model_description.guid, unzipDirectory=unzipdir,
                    modelIdentifier=model_description.modelExchange.modelIdentifier, instanceName="me")

    def set_time(time):
        k = min(max(int(np.searchsorted(t, time, side="right")) - 1, 0), len(slopes) - 1)
        fmu.setTime(time)
        fmu.setReal(in_refs, list(q[k] + (time - t[k]) * slopes[k]) + list(slopes[k]))

    fmu.instantiate()
    try:
        set_by_name(fmu, variables, start)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal(in_refs, list(q[0]) + list(slopes[0]))
        fmu.exitInitializationMode()
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
        solver = CVodeSolver(nx=nx, nz=0, get_x=fmu.getContinuousStates, set_x=fmu.setContinuousStates,
                             get_dx=fmu.getDerivatives, get_z=fmu.getEventIndicators,
                             get_nominals=fmu.getNominalsOfContinuousStates, set_time=set_time, input=None,
                             startTime=0.0, maxStep=H, relativeTolerance=rtol, maxNumSteps=100000)
        set_time(t[0])
        rows = [fmu.getReal(refs)]
        for k in range(len(t) - 1):
            solver.step(t[k], t[k + 1])
            set_time(t[k + 1])
            rows.append(fmu.getReal(refs))
            solver.reset(t[k + 1])
        fmu.terminate()
    finally:
        fmu.freeInstance()
    return np.array(rows)


def input_table(t, q, held):
    """The road for fmpy's own loop, every sample twice (fmpy makes each an input event, where
    it restarts CVode): q_vel is the slope of the interval that follows; q is the sample's value
    over the interval (`held`) or linear between the samples."""
    slopes = np.diff(q, axis=0) / H
    values = q[:-1] if held else q[1:]
    rows = [(t[0], *q[0], *slopes[0])]
    for k in range(1, len(t)):
        rows.append((t[k], *values[k - 1], *slopes[k - 1]))
        if k < len(slopes):
            rows.append((t[k], *q[k], *slopes[k]))
    names = INPUTS + ROAD_VELOCITIES
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])


def fmpy_model_exchange(fmu_path, start, t, q, names, held, output_interval=H, **solver):
    """fmpy.simulate_fmu's Model Exchange loop, read at the samples t (fmpy records before and
    after every event: the value after it)."""
    result = fmpy.simulate_fmu(fmu_path, fmi_type="ModelExchange", start_values=start, stop_time=t[-1],
                               output_interval=output_interval, input=input_table(t, q, held), output=names,
                               **solver)
    last = [np.flatnonzero(np.isclose(result["time"], tk, rtol=0, atol=1e-9))[-1] for tk in t]
    return np.stack([result[n][last] for n in names], axis=1)


def worst(actual, expected, names):
    """The largest error of each output relative to its peak, and the worst output."""
    peak = np.max(np.abs(expected), axis=0)
    errors = np.max(np.abs(actual - expected), axis=0) / np.where(peak > 0, peak, 1.0)
    k = int(np.argmax(errors))
    return errors[k], names[k]


RF = pytest.mark.parametrize("rf", [None, 1e5], ids=["default RF", "RF 1e5"])


def test_the_archive_offers_model_exchange_beside_co_simulation(model_description):
    me, cs = model_description.modelExchange, model_description.coSimulation
    assert me is not None and me.modelIdentifier == cs.modelIdentifier
    assert model_description.numberOfEventIndicators == 20
    states = [d.variable.derivative for d in model_description.derivatives]
    assert len(states) == 44
    nominals = {v.name: float(v.nominal) for v in states}
    assert nominals["p1_rl"] == 1e5 and nominals["body_z"] == 1e-3 and nominals["T2_rr"] == 300, nominals


@RF
def test_cvode_with_linear_inputs_equals_the_exact_integrator_with_first_order_hold(model_description, unzipdir,
                                                                                   outputs, rf):
    start = dict(DAMPED, **({"RF": rf} if rf else {}))
    t, q = road(2.0)
    expected = co_simulation(model_description, unzipdir, start, t, q, outputs)
    actual = cvode_with_linear_inputs(model_description, unzipdir, start, t, q, outputs)
    error, name = worst(actual, expected, outputs)
    assert error <= 1e-4, f"{name}: {error:.2e} of its peak"


@RF
def test_fmpy_simulates_model_exchange_with_cvode_as_co_simulation_with_held_inputs(
        fmu_path, model_description, unzipdir, outputs, rf):
    """fmpy's own loop sets inputs only at communication points and events (never inside
    CVode's right-hand side): with the road a staircase of events, that is Co-Simulation with
    the inputs held, exactly."""
    start = dict(DAMPED, **({"RF": rf} if rf else {}))
    t, q = road(2.0)
    expected = co_simulation(model_description, unzipdir, start, t, q, outputs, hold=True)
    actual = fmpy_model_exchange(fmu_path, start, t, q, outputs, held=True, solver="CVode", relative_tolerance=1e-10)
    # At the stop time fmpy processes no event: the road there is still the last interval's.
    error, name = worst(actual[:-1], expected[:-1], outputs)
    assert error <= 1e-4, f"{name}: {error:.2e} of its peak"


def test_fmpy_simulates_model_exchange_with_euler_to_first_order(fmu_path, model_description, unzipdir, outputs):
    """fmpy's Euler takes one step per output interval (step_size only has to divide it): 5e-5 s,
    well inside its stability limit of 2.25 ms (the Wk filter's 100 Hz poles), with the road
    linear between the samples (set at every step) against first-order hold: first order, the
    error halves with the step (1.8e-2 of a peak at 1e-4 s)."""
    t, q = road(0.5)
    expected = co_simulation(model_description, unzipdir, DAMPED, t, q, outputs)
    actual = fmpy_model_exchange(fmu_path, DAMPED, t, q, outputs, held=False, output_interval=5e-5, solver="Euler",
                                 step_size=5e-5)
    assert np.all(np.isfinite(actual))
    error, name = worst(actual, expected, outputs)
    assert error <= 2e-2, f"{name}: {error:.2e} of its peak"


def test_nominals_and_initial_states_through_fmpy(model_description, unzipdir):
    """fmpy's FMU2Model: nominals before initialization, states at equilibrium after it, and the
    derivatives of displacements are the velocities."""
    fmu = FMU2Model(guid=model_description.guid, unzipDirectory=unzipdir,
                    modelIdentifier=model_description.modelExchange.modelIdentifier, instanceName="me")
    fmu.instantiate()
    try:
        nx = model_description.numberOfContinuousStates
        x, dx, nominals = (c_double * nx)(), (c_double * nx)(), (c_double * nx)()
        fmu.getNominalsOfContinuousStates(nominals, nx)
        assert all(n > 0 for n in nominals)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
        fmu.getContinuousStates(x, nx)
        fmu.getDerivatives(dx, nx)
        assert all(abs(d) < 1e-9 for d in dx), "at rest on a level road"
        names = [d.variable.derivative.name for d in model_description.derivatives]
        assert x[names.index("p1_rl")] == pytest.approx(0.57e6)
        x[names.index("body_z_vel")] = 0.1
        fmu.setContinuousStates(x, nx)
        fmu.getDerivatives(dx, nx)
        assert dx[names.index("body_z")] == pytest.approx(0.1)
        fmu.terminate()
    finally:
        fmu.freeInstance()
