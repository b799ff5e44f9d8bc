"""The ports of issue 12 through the packed FMU, against the independent reference_ports.

Inputs valve_rl, valve_rr (held over each step); outputs seat_acc_z, seat_acc_z_Wk, h_*_vel,
body_*_z_vel, spring_force_*, wheel_load_*, cushion*_margin, and h_*, p1_*, p2_* now outputs;
calculated parameters static_wheel_load_*. Every signal agrees with the reference to 1e-7 of its
peak (exact integrator; RK4 1e-6), air and leaf, with the valves switched mid-run; the
ModelStructure declares wheel_load_i's direct dependence on q_i and nothing else; reading
wheel_load_i right after fmi2SetReal of q_i shows the new input.
"""
import numpy as np
import pytest

from studies import reference_model as rm
import reference_ports as rp
from studies import signals
from conftest import INPUTS, set_by_name
from driver import H, assert_identical, make_driver  # noqa: F401 (fixture)

SUSPENSIONS = ("air", "leaf")
N = 1600                            # 4 s of mixed road; its step under the rear-right wheel is at 1 s
ROAD = signals.mixed_road(np.arange(N) * H)
# Open, both closed 0.5 s (the road step falls in it), one open 0.5 s each way, a 0/1 square wave
# every step for 1 s, part-open, open again.
SCHEDULE = [(200, (1.0, 1.0)), (200, (0.0, 0.0)), (200, (1.0, 0.0)), (200, (0.0, 1.0)),
            (400, "square"), (200, (0.25, 0.7))]
VALVES = rp.valve_schedule(N, SCHEDULE)
PORT_INPUTS = INPUTS + rp.VALVE_NAMES


@pytest.fixture
def run_ports(new_slave, variables):
    """run(start, u, h, valves, changes=None, read=SIGNAL_NAMES) -> name -> array over t_0..t_N.

    As conftest.run_fmu, with the valves: valves[k] (a pair) set with u[k] at t_k and held over
    step k; valves[0] and u[0] also before exitInitializationMode.
    """
    def run(start, u, h, valves=rp.OPEN, changes=None, read=rp.SIGNAL_NAMES):
        u = np.asarray(u, float)
        hs = np.broadcast_to(np.asarray(h, float), (len(u),))
        vs = np.broadcast_to(np.asarray(valves, float), (len(u), 2))
        times = np.concatenate([[0.0], np.cumsum(hs)])
        refs = [variables[n].valueReference for n in read]
        in_refs = [variables[n].valueReference for n in PORT_INPUTS]
        slave = new_slave("ports")
        slave.instantiate()
        try:
            set_by_name(slave, variables, start)
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
            slave.setReal(in_refs, list(u[0]) + list(vs[0]))
            slave.exitInitializationMode()
            rows = [slave.getReal(refs)]
            for k in range(len(u)):
                set_by_name(slave, variables, (changes or {}).get(k, {}))
                slave.setReal(in_refs, list(u[k]) + list(vs[k]))
                slave.doStep(currentCommunicationPoint=times[k], communicationStepSize=hs[k])
                rows.append(slave.getReal(refs))
            slave.terminate()
        finally:
            slave.freeInstance()
        data = np.array(rows)
        return {n: data[:, i] for i, n in enumerate(read)}
    return run


def offset(p, name):
    """What a signal is compared as a deviation from: P10 for pressures, the static compression
    for the cushion margins, 0 otherwise."""
    if name in rm.PRESSURE_NAMES:
        return p["P10"]
    if name in rp.MARGIN_NAMES:
        return rp.static_compressions(p)[rp.MARGIN_NAMES.index(name)]
    return 0.0


def compare(fmu, ref, p, tol, label, names=rp.SIGNAL_NAMES):
    """Every signal within tol of its peak (as a deviation, see `offset`); with leaf springs the
    pressures must read P10 exactly. Prints the worst, names every offender."""
    errs = {}
    for n in names:
        if n in rm.PRESSURE_NAMES and not rm.is_air(p):
            assert np.all(fmu[n] == p["P10"]), n
            continue
        base = offset(p, n)
        errs[n] = signals.peak_error(fmu[n] - base, ref[n] - base)
    worst = max(errs, key=errs.get)
    print(f"\n{label}: max relative error {errs[worst]:.2e} ({worst})")
    bad = {n: f"{e:.2e}" for n, e in errs.items() if not e <= tol}
    assert not bad, f"{label}: relative errors above {tol:g}: {bad}"


# --- the variables and the ModelStructure -------------------------------------------------------

def test_port_variables(variables):
    for n in rp.VALVE_NAMES:
        v = variables[n]
        # Discrete: Model Exchange changes them in event mode only.
        assert (v.type, v.causality, v.variability) == ("Real", "input", "discrete"), n
        assert v.start is not None and float(v.start) == 1.0, (n, v.start)
        assert v.min is not None and v.max is not None, f"{n}: declare the range 0 ... 1"
        assert (float(v.min), float(v.max)) == (0.0, 1.0), (n, v.min, v.max)
    for n in rp.PORT_OUTPUT_NAMES:
        assert variables[n].causality == "output", n
        assert variables[n].variability == "continuous", n
    for n in rp.STATIC_LOAD_NAMES:
        v = variables[n]
        assert (v.causality, v.variability) == ("calculatedParameter", "fixed"), n
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
        assert unit == "N", (n, unit)


def test_model_structure_declares_the_wheel_loads_feedthrough(model_description, variables):
    """wheel_load_i depends directly on q_i and q_i_vel of the inputs, out_of_range on all of them
    (its tyre condition reads the wheel loads); every other output on no input (the lists name the
    states too, never left out, which would mean all)."""
    structure = {u.variable.name: u for u in model_description.outputs}
    declared_outputs = {n for n, v in variables.items() if v.causality == "output"}
    assert set(structure) == declared_outputs
    assert set(rp.PORT_OUTPUT_NAMES) <= declared_outputs
    feedthrough = dict(zip(rp.WHEEL_LOAD_NAMES, INPUTS))
    for name, unknown in structure.items():
        assert unknown.dependencies is not None, name
        deps = [v.name for v in unknown.dependencies if v.causality == "input"]
        expected = [feedthrough[name], feedthrough[name] + "_vel"] if name in feedthrough else []
        if name == "out_of_range":
            expected = [q + rate for q in INPUTS for rate in ("", "_vel")]
        assert sorted(deps) == sorted(expected), (name, deps)
    initial = {u.variable.name for u in model_description.initialUnknowns}
    assert set(rp.PORT_OUTPUT_NAMES + rp.STATIC_LOAD_NAMES) <= initial


# --- runs against the reference -----------------------------------------------------------------

@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_ports_match_the_reference_with_valves_switched(run_ports, rear):
    p = rm.params(rearSuspension=rear)
    fmu = run_ports(dict(rearSuspension=rear), ROAD, H, VALVES)
    ref, _ = rp.run_signals(p, ROAD, H, VALVES)
    compare(fmu, ref, p, 1e-7, f"ports {rear}, valves switched")


def test_variable_steps_with_the_valves_switching(run_ports):
    """Steps of 1 and 4 ms under a valve square wave whose period is 3 steps: every combination of
    step size and valve position, none of them in step with the other."""
    hs = np.tile([0.001, 0.004], 300)
    t = np.concatenate([[0.0], np.cumsum(hs)[:-1]])
    u = signals.mixed_road(t)
    phase = (np.arange(len(hs)) % 3 == 0).astype(float)
    valves = np.column_stack([phase, 1 - phase])
    valves[:50] = 1.0
    fmu = run_ports({}, u, hs, valves)
    ref, _ = rp.run_signals(rm.params(), u, hs, valves)
    compare(fmu, ref, rm.params(), 1e-7, "variable steps, valves switching")


def test_valves_with_an_orifice_change_mid_run(run_ports):
    """The valve scales the conductance 1/RF of the RF in force: RF from 0.5e6 to 4e6 mid-run."""
    k = 600
    valves = rp.valve_schedule(1200, [(300, (1.0, 1.0)), (600, (0.5, 0.0)), (100, "square")])
    u = ROAD[:1200]
    fmu = run_ports({}, u, H, valves, changes={k: {"RF": 4e6}})
    first, X = rp.run_signals(rm.params(), u[:k], H, valves[:k])
    pm = rp.build(rm.params(RF=4e6))
    X2 = rp.simulate(pm, X[-1], u[k:], H, valves[k:])
    second = rp.signals(pm, X2, rp.held_inputs(u[k:]))
    ref = {n: np.concatenate([first[n], second[n][1:]]) for n in first}
    compare(fmu, ref, rm.params(), 1e-7, "valves and RF change")


@pytest.mark.parametrize("rear", SUSPENSIONS)
@pytest.mark.parametrize("h, substeps", [(0.0025, 1), (0.01, 4)])
def test_rk4_with_the_ports_matches_plain_rk4(run_ports, rear, h, substeps):
    """integrator=rk4: plain RK4 of the truck and Wk together, inputs and valves held."""
    start = dict(rearSuspension=rear, integrator="rk4", rk4_step=0.0025)
    n = int(round(4.0 / h))
    u = signals.mixed_road(np.arange(n) * h)
    valves = rp.valve_schedule(n, [(n // 8, (1.0, 1.0)), (n // 8, (0.0, 0.0)), (n // 8, (1.0, 0.0)),
                                   (n // 4, "square"), (n // 8, (0.25, 0.7))])
    fmu = run_ports(start, u, h, valves)
    p = rm.params(**start)
    pm = rp.build(p)
    X = rp.simulate_rk4(pm, rp.initial_state(pm, u[0]), u, h, valves, substeps)
    compare(fmu, rp.signals(pm, X, rp.held_inputs(u)), p, 1e-6, f"rk4 {rear} h={h}")


@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_todays_signals_are_unchanged_with_open_valves(run_ports, run_fmu, rear):
    """Valves set to 1 at every step change nothing of what the FMU showed before the ports, and
    that still agrees with reference_model."""
    start = dict(rearSuspension=rear)
    names = rm.OUTPUT_NAMES + rm.PRESSURE_NAMES + rm.H_NAMES + rm.DOF_NAMES + rm.VEL_NAMES
    u = ROAD[:800]
    opened = run_ports(start, u, H, np.ones((800, 2)), read=names)
    untouched = run_fmu(start, u, H, read=names)
    for n in names:
        assert_identical(opened[n], untouched[n], n)
    m = rm.build(rm.params(**start))
    xs = rm.simulate_zoh(m, rm.equilibrium(m, u[0]), u, H)
    old = {**dict(zip(rm.OUTPUT_NAMES, m.outputs(xs).T)), **m.locals(xs)}
    compare(opened, old, rm.params(**start), 1e-7, f"today's signals, {rear}", names)


def test_valves_have_no_effect_with_leaf_springs(run_ports):
    start = dict(rearSuspension="leaf")
    u = ROAD[:1000]
    switched = run_ports(start, u, H, VALVES[:1000])
    opened = run_ports(start, u, H)
    for n in rp.SIGNAL_NAMES:
        assert_identical(switched[n], opened[n], n)


def test_closed_valve_holds_the_auxiliary_chamber(run_ports):
    """With the valve shut no gas flows: p2 stays where it was, to rounding, while p1 moves."""
    fmu = run_ports({}, ROAD[:600], H, VALVES[:600], read=rm.PRESSURE_NAMES)
    closed = slice(200, 401)                # t_200 .. t_400: both closed over steps 200..399
    for c in rp.REAR:
        p1, p2 = fmu["p1_" + c] - rm.DEFAULTS["P10"], fmu["p2_" + c] - rm.DEFAULTS["P10"]
        scale = np.abs(p1).max()
        assert np.ptp(p2[closed]) < 1e-9 * scale, c
        assert np.ptp(p1[closed]) > 1e-2 * scale, c


# --- direct feedthrough of the road into the wheel loads ----------------------------------------

def test_wheel_load_reflects_a_new_road_input_without_a_step(make_driver):
    """After fmi2SetReal of q_i, wheel_load_i reads Kt_i (q_i - Z_i) with the new q_i; nothing
    else moves; the directional derivatives are Kt_i on that diagonal and zero elsewhere (also
    for the valves); the run then goes on as if nothing had happened."""
    p = rm.params()
    n = 40
    d = make_driver("feedthrough")
    d.initialize(ROAD[0])
    for k in range(n):
        d.set(dict(zip(rp.VALVE_NAMES, VALVES[200 + k])))        # both closed
        d.step(ROAD[k], read=("body_z",))
    before = d.read(rp.PORT_OUTPUT_NAMES)
    ref, _ = rp.run_signals(p, ROAD[:n], H, VALVES[200:200 + n])
    loads = [rp.PORT_OUTPUT_NAMES.index(w) for w in rp.WHEEL_LOAD_NAMES]
    for j, c in enumerate(rm.CORNERS):
        q = ROAD[n - 1].copy()
        q[j] += 0.004
        d.set_inputs(q)
        after = d.read(rp.PORT_OUTPUT_NAMES)
        others = np.ones(len(after), bool)
        others[loads[j]] = False
        assert_identical(after[others], before[others], f"outputs but wheel_load_{c} after setting q{j + 1}")
        assert after[loads[j]] - before[loads[j]] == pytest.approx(p["Kt" + c] * 0.004, rel=1e-9)
        expected = p["Kt" + c] * (q[j] - ref["wheel_" + c + "_z"][-1])
        assert after[loads[j]] == pytest.approx(expected, abs=1e-7 * np.abs(ref["wheel_load_" + c]).max())
        d.set_inputs(ROAD[n - 1])
    assert_identical(d.read(rp.PORT_OUTPUT_NAMES), before, "outputs with the inputs put back")
    refs = d.refs(rp.PORT_OUTPUT_NAMES)
    for j in range(4):
        got = np.array(d.slave.getDirectionalDerivative(refs, d.in_refs, list(np.eye(4)[j])))
        expected = np.zeros(len(refs))
        expected[loads[j]] = p["Kt" + rm.CORNERS[j]]
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=0, err_msg=f"d outputs / d q{j + 1}")
    valves = d.refs(rp.VALVE_NAMES)
    assert np.all(np.array(d.slave.getDirectionalDerivative(refs, valves, [1.0, 1.0])) == 0.0)
    assert_identical(d.read(rp.PORT_OUTPUT_NAMES), before, "outputs after the directional derivatives")
    # the run goes on undisturbed
    rest = []
    for k in range(n, 2 * n):
        d.set(dict(zip(rp.VALVE_NAMES, VALVES[200 + k])))
        rest.append(d.step(ROAD[k], read=rp.SIGNAL_NAMES))
    ref, _ = rp.run_signals(p, ROAD[:2 * n], H, VALVES[200:200 + 2 * n])
    rest = np.array(rest)
    compare({nm: rest[:, i] for i, nm in enumerate(rp.SIGNAL_NAMES)},
            {nm: v[n + 1:] for nm, v in ref.items()}, p, 1e-7, "after the feedthrough probes")


def test_wheel_load_with_tyre_damping_uses_the_input_derivative(make_driver):
    """Ct_i (qdot_i - Zdot_i): qdot_i is the input derivative set for the next step (read before
    the step), and zero once a step has used it."""
    start = dict(Ctfl=400.0, Ctfr=0.0, Ctrl=900.0, Ctrr=1500.0)
    p = rm.params(**start)
    pm = rp.build(p)
    n = 60
    d = make_driver("tyre damping")
    d.initialize(ROAD[0], start=start)
    held = np.array([d.step(ROAD[k], read=rp.WHEEL_LOAD_NAMES) for k in range(n)])
    X = rp.simulate(pm, rp.initial_state(pm, ROAD[0]), ROAD[:n], H)
    ref = rp.signals(pm, X, rp.held_inputs(ROAD[:n]))
    scale = {w: np.abs(ref[w]).max() for w in rp.WHEEL_LOAD_NAMES}
    for i, w in enumerate(rp.WHEEL_LOAD_NAMES):
        assert signals.peak_error(held[:, i], ref[w][1:]) < 1e-7, w
    q0, r = ROAD[n], np.array([0.3, -0.2, 0.1, 0.5])
    d.set_inputs(q0)
    d.slave.setRealInputDerivatives(d.in_refs, [1] * 4, list(r))
    before_step = d.read(rp.WHEEL_LOAD_NAMES)
    expected = rp.signals(pm, X[-1], q0, r)
    for i, w in enumerate(rp.WHEEL_LOAD_NAMES):
        assert before_step[i] == pytest.approx(expected[w][0], abs=1e-7 * scale[w]), w
    d.slave.doStep(currentCommunicationPoint=d.t, communicationStepSize=H)
    d.t += H
    X1 = rp.simulate(pm, X[-1], [q0], H, slopes=[r])[-1]
    q1 = q0 + H * r
    d.set_inputs(q1)                      # the ramp's end, set explicitly
    after_step = d.read(rp.WHEEL_LOAD_NAMES)
    expected = rp.signals(pm, X1, q1)     # qdot = 0: the derivatives were for that step only
    for i, w in enumerate(rp.WHEEL_LOAD_NAMES):
        assert after_step[i] == pytest.approx(expected[w][0], abs=1e-7 * scale[w]), w


# --- static wheel loads -------------------------------------------------------------------------

STATIC_CASES = [
    dict(),
    dict(rearSuspension="leaf"),
    dict(Mc=5000.0, L9=1.5, Ms=200.0, L5=0.4, L6=-0.5, Ktfl=1.1e6, Krr=5e5, Mrl=600.0),
    dict(rearSuspension="leaf", Mc=1.0, Mb=2000.0, L1=3.0, L2=2.5, L3=1.1, Kfl=2e5),
]


@pytest.mark.parametrize("start", STATIC_CASES)
def test_static_wheel_loads_match_the_reference(new_slave, variables, start):
    """In initialization mode and after it, for any road input: the reference's loads; their sum
    is g times the total mass and the axles split by the lever rule, to rounding."""
    p = rm.params(**start)
    expected = rp.static_wheel_loads(p)
    refs = [variables[n].valueReference for n in rp.STATIC_LOAD_NAMES]
    slave = new_slave("static loads")
    slave.instantiate()
    try:
        set_by_name(slave, variables, start)
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        readings = [slave.getReal(refs)]
        slave.setReal([variables[q].valueReference for q in INPUTS], [0.01, -0.02, 0.03, 0.0])
        readings.append(slave.getReal(refs))
        slave.exitInitializationMode()
        readings.append(slave.getReal(refs))
        slave.terminate()
    finally:
        slave.freeInstance()
    for got in readings:
        got = dict(zip(rp.STATIC_LOAD_NAMES, got))
        for n in rp.STATIC_LOAD_NAMES:
            assert got[n] == pytest.approx(expected[n], rel=1e-9), n
        assert sum(got.values()) == pytest.approx(rm.G_ACC * rp.total_mass(p), rel=1e-10)
        front, rear = rp.axle_loads(p)
        assert got["static_wheel_load_fl"] + got["static_wheel_load_fr"] == pytest.approx(front, rel=1e-10)
        assert got["static_wheel_load_rl"] + got["static_wheel_load_rr"] == pytest.approx(rear, rel=1e-10)
