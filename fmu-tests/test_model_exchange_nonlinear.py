"""Model Exchange in the nonlinear mode: fmpy's CVode, locating the contacts' state events from
the 20 event indicators, against Co-Simulation's adaptive integrator (which steps onto contact
changes itself), over a block that throws the upper cargo layer off its cushion and the wheels
off the road.

The road is the staircase fmpy's own loop makes of an input table (every sample an input
event), so Co-Simulation with held inputs is the same problem (test_model_exchange.py). Both
integrators run at rtol = 1e-9: what is left is their error and where each puts a contact
change, measured at 1.3e-6 of the worst output's peak (cargo1_acc_roll); the bar, 1e-4 of each
output's peak, is the linear mode's and lies 75 times above it, 10 times below the 1e-3 at
which a lost or misplaced contact would show (a contact change moves an acceleration by a
sizeable part of its peak within a sample).
"""
import fmpy
import numpy as np
import pytest

from test_model_exchange import H, co_simulation, input_table, worst
from test_nonlinear import smooth_block

RTOL = 1e-9
CORNERS = ["fl", "fr", "rl", "rr"]


def block_runs(me_path, model_description, unzipdir):
    """A 12 cm block, 0.5 m long, at 10 m/s: the outputs at the samples of the adaptive
    Co-Simulation (FMI 2.0) and of CVode on `me_path`'s Model Exchange (FMI 2.0 or 3.0), and
    fmpy's times (the located state events among them)."""
    variables = {v.name: v for v in model_description.modelVariables}
    outputs = [v.name for v in model_description.modelVariables if v.causality == "output"]
    wheelbase = float(variables["L1"].start) + float(variables["L2"].start)
    speed = 10.0
    t = np.arange(0.0, 1.5 + H / 2, H)
    front, rear = (smooth_block(t, 0.12, 0.1 + delay, 0.5 / speed) for delay in (0.0, wheelbase / speed))
    q = np.stack([front, front, rear, rear], axis=1)
    statics = [f"static_wheel_load_{c}" for c in CORNERS]
    cs = co_simulation(model_description, unzipdir, dict(modelType="nonlinear", integrator="adaptive", rtol=RTOL),
                       t, q, outputs + statics, hold=True)
    static = dict(zip(statics, cs[0, len(outputs):]))
    cs = cs[:, :len(outputs)]
    items = {name: {i.name: i.value for i in variables[name].declaredType.items} for name in ("modelType", "integrator")}
    start = dict(modelType=int(items["modelType"]["nonlinear"]), integrator=int(items["integrator"]["adaptive"]))
    result = fmpy.simulate_fmu(me_path, fmi_type="ModelExchange", start_values=start, stop_time=t[-1],
                               output_interval=H, input=input_table(t, q, held=True), output=outputs,
                               solver="CVode", relative_tolerance=RTOL)
    last = [np.flatnonzero(np.isclose(result["time"], tk, rtol=0, atol=1e-9))[-1] for tk in t]
    me = np.stack([result[n][last] for n in outputs], axis=1)
    return dict(t=t, outputs=outputs, cs=cs, me=me, times=result["time"], static=static)


@pytest.fixture(scope="module")
def bump(fmu_path, model_description, unzipdir):
    return block_runs(fmu_path, model_description, unzipdir)


def column(bump, run, name):
    return bump[run][:, bump["outputs"].index(name)]


def test_the_archive_declares_the_contacts_as_event_indicators(model_description):
    assert model_description.numberOfEventIndicators == 20


def test_cvode_with_state_events_equals_the_adaptive_co_simulation(bump):
    assert_equal_to_the_adaptive_co_simulation(bump)


def assert_equal_to_the_adaptive_co_simulation(bump):
    # The upper layer leaves its cushion (in both runs), so the contacts do change.
    assert column(bump, "cs", "cushion2_margin").min() < 0
    assert column(bump, "me", "cushion2_margin").min() < 0
    # At the stop time fmpy processes no input event: the road there is still the last interval's.
    error, name = worst(bump["me"][:-1], bump["cs"][:-1], bump["outputs"])
    assert error <= 1e-4, f"{name}: {error:.2e} of its peak"


def test_fmpy_locates_the_contact_changes_as_state_events(bump):
    assert_the_first_contact_change_located(bump)


def assert_the_first_contact_change_located(bump):
    """fmpy records a state event at the time CVode's root finding puts it, off the output grid
    (input events are on it). The first lies inside the sample interval in which Co-Simulation
    first opens or closes a contact (a tyre's total load or a cushion's smallest compression at
    zero, or an end stop reached)."""
    t = bump["t"]
    located = [x for x in bump["times"] if np.min(np.abs(x - t)) > 1e-9]
    assert len(located) >= 2, located
    contacts = [column(bump, "cs", f"cushion{k}_margin") for k in (1, 2)]
    contacts += [column(bump, "cs", f"wheel_load_{c}") + bump["static"][f"static_wheel_load_{c}"] for c in CORNERS]
    # A stop's force is zero in the free travel and nothing else: 1 there, 0 once it is reached.
    contacts += [(column(bump, "cs", f"stop_force_{c}") == 0).astype(float) for c in CORNERS]
    first = min(int(np.argmax(c <= 1e-9)) for c in contacts if np.any(c <= 1e-9))
    assert t[first - 1] < located[0] < t[first], (located[0], t[first - 1], t[first])
