"""The Co-Simulation state machine as fmpy users meet it: tunable and fixed parameters between
steps, fmi2Reset, several instances at once, start and stop times, and the error state.

(The exhaustive table, every function in every state, is xtask/tests/capabilities.rs.)
"""
import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2LastSuccessfulTime

from studies import reference_model as rm
from studies import signals
from conftest import RECORDED
from driver import H, assert_close, assert_identical, make_driver  # noqa: F401 (fixture)

OUTPUTS = rm.OUTPUT_NAMES
ROAD = signals.mixed_road(np.arange(240) * H)


def fresh_run(make_driver, u=ROAD, start=None, name="fresh"):
    d = make_driver(name)
    d.initialize(u[0], start=start)
    return np.vstack([d.read(), d.run(u)])


def reference_rows(models, x0, pieces):
    """The reference's RECORDED rows at t_0..t_N for consecutive pieces of the input, each run
    with its own model (a parameter change between them keeps the state)."""
    xs, rows = x0, []
    for m, u in zip(models, pieces):
        states = rm.simulate_zoh(m, xs, u, H)
        signals_ = {**dict(zip(OUTPUTS, m.outputs(states).T)), **m.locals(states)}
        block = np.column_stack([signals_[n] for n in RECORDED])
        rows.append(block if not rows else block[1:])
        xs = states[-1]
    return np.vstack(rows)


def test_rf_changed_mid_run_takes_effect_from_the_next_step(make_driver):
    k = 80
    unchanged = fresh_run(make_driver)
    d = make_driver("tuned")
    d.initialize(ROAD[0])
    before = np.vstack([d.read(), d.run(ROAD[:k])])
    d.slave.setReal([d.vr["RF"]], [4e6])
    assert d.slave.getReal([d.vr["RF"]]) == [4e6]
    tuned = np.vstack([before, d.run(ROAD[k:])])
    assert_identical(tuned[:k + 1], unchanged[:k + 1], "the run before the change")

    m_default, m_tuned = rm.build(rm.params()), rm.build(rm.params(RF=4e6))
    x0 = rm.equilibrium(m_default, ROAD[0])
    expected = reference_rows([m_default, m_tuned], x0, [ROAD[:k], ROAD[k:]])
    errs = assert_close(tuned, expected, RECORDED, 1e-7, "RF 0.5e6 -> 4e6 at step 80 vs the reference")
    # Not changing RF is far off the same reference: the change did take effect.
    stale = assert_close(unchanged, expected, RECORDED, np.inf, "unchanged RF vs the same")
    assert max(stale.values()) > 1e4 * max(errs.values())


@pytest.mark.parametrize("name", ["Mc", "P10", "Kc", "cargo_length", "L9", "Mb"])
def test_a_fixed_parameter_is_refused_mid_run_and_the_instance_recovers_by_reset(make_driver, name):
    expected = fresh_run(make_driver, ROAD[:20])
    d = make_driver("fixed")
    d.initialize(ROAD[0])
    d.run(ROAD[:5])
    value = d.slave.getReal([d.vr[name]])[0]
    with pytest.raises(FMICallException):
        d.slave.setReal([d.vr[name]], [value * 1.01])
    assert d.errors(name), d.log
    assert d.slave.getReal([d.vr[name]]) == [value], "a refused value was applied"
    with pytest.raises(FMICallException):         # the error state refuses to step
        d.slave.doStep(currentCommunicationPoint=d.t, communicationStepSize=H)
    d.slave.reset()
    d.initialize(ROAD[0])
    assert_identical(np.vstack([d.read(), d.run(ROAD[:20])]), expected, "the run after reset")


@pytest.mark.parametrize("name, item", [("rearSuspension", 2), ("integrator", 2)])
def test_an_enumeration_is_refused_mid_run(make_driver, name, item):
    d = make_driver("enumeration")
    d.initialize(ROAD[0])
    d.run(ROAD[:2])
    with pytest.raises(FMICallException):
        d.slave.setInteger([d.vr[name]], [item])
    assert d.errors(name), d.log
    assert d.slave.getInteger([d.vr[name]]) == [1]


def test_fixed_parameters_take_effect_in_initialization_mode(make_driver):
    d = make_driver("initialization")
    d.slave.setupExperiment(startTime=0.0)
    d.slave.enterInitializationMode()
    light = d.slave.getReal([d.vr["P10_static"]])[0]
    d.set(dict(Mc=5000.0))
    assert d.slave.getReal([d.vr["P10_static"]])[0] > light
    d.set_inputs(ROAD[0])
    d.slave.exitInitializationMode()
    heavy = np.vstack([d.read(), d.run(ROAD[:40])])
    assert_identical(heavy, fresh_run(make_driver, ROAD[:40], start=dict(Mc=5000.0)),
                     "Mc set in initialization mode vs Mc as a start value")


def test_reset_then_a_new_run_equals_a_fresh_instance(make_driver):
    expected = fresh_run(make_driver, ROAD[:60])
    d = make_driver("reused")
    # A first run that leaves every kind of trace: other parameters, start time, error state.
    d.initialize(ROAD[0] * 3, start=dict(rearSuspension="leaf", RF=2e6, Mc=5000.0, P10=0.7e6),
                 start_time=5.0, stop_time=6.0)
    d.run(ROAD[:50] * 3)
    with pytest.raises(FMICallException):
        d.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    d.slave.reset()
    d.initialize(ROAD[0])
    assert d.slave.getInteger([d.vr["rearSuspension"]]) == [1]
    assert d.slave.getReal(d.refs(("RF", "Mc", "P10"))) == [0.5e6, 3000.0, 0.57e6]
    assert_identical(np.vstack([d.read(), d.run(ROAD[:60])]), expected, "the run after reset")
    d.slave.terminate()
    d.slave.reset()                                   # and once more, from terminated
    d.initialize(ROAD[0])
    assert_identical(np.vstack([d.read(), d.run(ROAD[:60])]), expected, "the run after a second reset")


def test_two_interleaved_instances_equal_two_separate_runs(make_driver, run_fmu):
    starts = [dict(RF=2e6), dict(rearSuspension="leaf", Mc=5000.0)]
    roads = [ROAD[:150], signals.sine_on(np.arange(150) * H, 3.3, [2, 3]) + 0.002]
    separate = [run_fmu(s, u, H) for s, u in zip(starts, roads)]
    a, b = make_driver("a"), make_driver("b")
    a.initialize(roads[0][0], start=starts[0])
    b.initialize(roads[1][0], start=starts[1])
    rows = [[a.read()], [b.read()]]
    for k in range(150):
        rows[0].append(a.step(roads[0][k]))
        rows[1].append(b.step(roads[1][k]))
    for mine, theirs, name in zip(rows, separate, "ab"):
        assert_identical(np.array(mine), np.column_stack([theirs[n] for n in RECORDED]),
                         f"interleaved instance {name}")
    assert not np.array_equal(rows[0], rows[1])


def test_a_start_time_of_five_is_honoured_and_the_stop_time_is_not_passed(make_driver):
    n = 80
    start, stop = 5.0, 5.0 + n * H
    expected = fresh_run(make_driver, ROAD[:n])
    d = make_driver("late")
    d.initialize(ROAD[0], start_time=start, stop_time=stop)
    assert d.t == 5.0
    assert_identical(np.vstack([d.read(), d.run(ROAD[:n])]), expected, "the run from t = 5")
    assert d.slave.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(stop, abs=1e-12)
    with pytest.raises(FMICallException):
        d.slave.doStep(currentCommunicationPoint=d.t, communicationStepSize=H)
    assert d.errors("stop time"), d.log

    early = make_driver("from zero")
    early.initialize(ROAD[0], start_time=start, stop_time=stop)
    with pytest.raises(FMICallException):
        early.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    assert early.errors("currentCommunicationPoint"), early.log

    overshoot = make_driver("overshoot")
    overshoot.initialize(ROAD[0], start_time=start, stop_time=stop)
    overshoot.run(ROAD[:n - 1])
    with pytest.raises(FMICallException):
        overshoot.slave.doStep(currentCommunicationPoint=overshoot.t, communicationStepSize=1.5 * H)
    assert overshoot.errors("stop time"), overshoot.log


def test_simulate_fmu_from_a_start_time_of_five(fmu_path, run_fmu):
    """fmpy's own driver with startTime 5: the same response as a run from 0."""
    n = 200
    t = np.arange(n + 1) * H
    road = np.zeros(n + 1, dtype=[("time", float), ("q1", float), ("q2", float), ("q3", float), ("q4", float)])
    road["time"] = 5.0 + t
    for j, name in enumerate(("q1", "q2", "q3", "q4")):
        road[name] = ROAD[:n + 1, j]
    result = simulate_fmu(fmu_path, start_time=5.0, stop_time=5.0 + n * H, output_interval=H,
                          input=road, output=list(OUTPUTS))
    assert result["time"][0] == 5.0 and result["time"][-1] == pytest.approx(5.0 + n * H)
    assert len(result) == n + 1
    expected = run_fmu({}, ROAD[:n], H, read=OUTPUTS)
    assert_close(np.column_stack([result[o] for o in OUTPUTS]), np.column_stack([expected[o] for o in OUTPUTS]),
                 OUTPUTS, 1e-9, "simulate_fmu from t = 5 vs a run from 0")


# --- illegal calls and the error state ----------------------------------------------------------

def instantiated(d):
    pass


def initialization_mode(d):
    d.slave.setupExperiment(startTime=0.0)
    d.slave.enterInitializationMode()


def step_complete(d):
    d.initialize(ROAD[0])
    d.step(ROAD[0])


def terminated(d):
    step_complete(d)
    d.slave.terminate()


ILLEGAL = [
    (instantiated, "fmi2DoStep", lambda d: d.slave.doStep(0.0, H)),
    (instantiated, "fmi2ExitInitializationMode", lambda d: d.slave.exitInitializationMode()),
    (instantiated, "fmi2GetReal", lambda d: d.slave.getReal([d.vr["floor_acc_z"]])),
    (instantiated, "fmi2Terminate", lambda d: d.slave.terminate()),
    (initialization_mode, "fmi2DoStep", lambda d: d.slave.doStep(0.0, H)),
    (initialization_mode, "fmi2EnterInitializationMode", lambda d: d.slave.enterInitializationMode()),
    (initialization_mode, "fmi2SetupExperiment", lambda d: d.slave.setupExperiment(startTime=0.0)),
    (initialization_mode, "fmi2GetRealOutputDerivatives",
     lambda d: d.slave.getRealOutputDerivatives([d.vr["floor_acc_z"]], [1])),
    (step_complete, "fmi2ExitInitializationMode", lambda d: d.slave.exitInitializationMode()),
    (step_complete, "fmi2SetupExperiment", lambda d: d.slave.setupExperiment(startTime=0.0)),
    (step_complete, "fmi2CancelStep", lambda d: d.slave.cancelStep()),
    (terminated, "fmi2DoStep", lambda d: d.slave.doStep(d.t, H)),
    (terminated, "fmi2SetReal", lambda d: d.slave.setReal([d.vr["q1"]], [0.0])),
    (terminated, "fmi2SetRealInputDerivatives", lambda d: d.slave.setRealInputDerivatives([d.vr["q1"]], [1], [0.1])),
    (terminated, "fmi2Terminate", lambda d: d.slave.terminate()),
]


@pytest.mark.parametrize("setup, function, call", ILLEGAL,
                         ids=[f"{s.__name__}-{f}" for s, f, _ in ILLEGAL])
def test_an_illegal_call_is_an_error_that_says_so_and_reset_recovers(make_driver, setup, function, call):
    d = make_driver("illegal")
    setup(d)
    with pytest.raises(FMICallException) as error:
        call(d)
    assert error.value.function == function
    assert d.errors(f"{function}: illegal call sequence"), d.log
    with pytest.raises(FMICallException):
        d.slave.doStep(currentCommunicationPoint=d.t, communicationStepSize=H)
    d.slave.reset()
    step_complete(d)


@pytest.mark.parametrize("setup", [instantiated, initialization_mode, step_complete, terminated])
def test_cancel_step_is_always_an_error(make_driver, setup):
    d = make_driver("cancel")
    setup(d)
    with pytest.raises(FMICallException):
        d.slave.cancelStep()
    assert d.errors("fmi2CancelStep"), d.log


def test_the_error_state_allows_only_free_reset_logging_getters_and_fmu_states(make_driver):
    d = make_driver("error state")
    step_complete(d)
    saved = d.slave.getFMUstate()
    with pytest.raises(FMICallException):
        d.slave.doStep(currentCommunicationPoint=d.t + 1.0, communicationStepSize=H)
    # Allowed: getters (values for debugging), logging, the FMU-state functions.
    d.read()
    d.slave.getInteger([d.vr["rearSuspension"]])
    d.slave.getDirectionalDerivative([d.vr["floor_acc_z"]], [d.vr["q1"]], [1.0])
    d.slave.getRealOutputDerivatives([d.vr["floor_acc_z"]], [1])
    d.slave.setDebugLogging(True, ["logEvents"])
    state = d.slave.getFMUstate()
    blob = d.slave.serializeFMUstate(state)
    d.slave.freeFMUstate(state)
    d.slave.freeFMUstate(d.slave.deSerializeFMUstate(blob))
    # Refused: everything that would go on with the run.
    refused = {
        "fmi2SetReal": lambda: d.slave.setReal([d.vr["q1"]], [0.0]),
        "fmi2SetInteger": lambda: d.slave.setInteger([d.vr["integrator"]], [1]),
        "fmi2SetRealInputDerivatives": lambda: d.slave.setRealInputDerivatives([d.vr["q1"]], [1], [0.0]),
        "fmi2DoStep": lambda: d.slave.doStep(currentCommunicationPoint=d.t, communicationStepSize=H),
        "fmi2Terminate": lambda: d.slave.terminate(),
        "fmi2SetupExperiment": lambda: d.slave.setupExperiment(startTime=0.0),
        "fmi2EnterInitializationMode": lambda: d.slave.enterInitializationMode(),
        "fmi2ExitInitializationMode": lambda: d.slave.exitInitializationMode(),
        "fmi2GetRealStatus": lambda: d.slave.getRealStatus(fmi2LastSuccessfulTime),
        "fmi2CancelStep": lambda: d.slave.cancelStep(),
    }
    for function, call in refused.items():
        with pytest.raises(FMICallException):
            call()
        assert d.errors(f"{function}: illegal call sequence"), (function, d.log)
    # fmi2SetFMUstate leaves it, like fmi2Reset.
    d.slave.setFMUstate(saved)
    d.slave.freeFMUstate(saved)
    d.step(ROAD[1])
