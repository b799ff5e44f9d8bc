"""Self-checks of the ports' reference (reference_ports.py): they need no FMU.

Each checks the reference against a property the specification implies by another route than the
code under test: a closed form, a conservation law, a force balance, the lever rule.
"""
import math

import numpy as np
import pytest
import scipy.signal

from studies import reference_model as rm
import reference_ports as rp
from studies import signals

H = 0.0025
SUSPENSIONS = ("air", "leaf")
SCHEDULE = [(80, (1.0, 1.0)), (120, (0.0, 0.0)), (120, (1.0, 0.0)), (80, "square"), (80, (0.25, 0.7))]


def road_run(p, n=600, valves=None):
    u = signals.mixed_road(np.arange(n) * H)
    valves = rp.valve_schedule(n, SCHEDULE) if valves is None else valves
    sig, X = rp.run_signals(p, u, H, valves)
    return u, valves, sig, X


def rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


# --- valves -------------------------------------------------------------------------------------

@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_open_valves_are_todays_model(rear):
    """valve = 1 is reference_model's A; the combined run reproduces its outputs and locals."""
    p = rm.params(rearSuspension=rear)
    m = rm.build(p)
    np.testing.assert_allclose(rp.truck_matrix(p, (1.0, 1.0)), m.A, rtol=1e-15, atol=0)
    u = signals.mixed_road(np.arange(800) * H)
    sig, _ = rp.run_signals(p, u, H)
    xs = rm.simulate_zoh(m, rm.equilibrium(m, u[0]), u, H)
    old = {**dict(zip(rm.OUTPUT_NAMES, m.outputs(xs).T)), **m.locals(xs)}
    names = rm.OUTPUT_NAMES + rm.DOF_NAMES + rm.VEL_NAMES + rm.H_NAMES
    worst = max(rel(sig[n], old[n]) for n in names)
    assert worst < 1e-12, worst
    if rear == "air":
        for n in rm.PRESSURE_NAMES:
            assert rel(sig[n] - p["P10"], old[n] - p["P10"]) < 1e-12, n


def test_valves_have_no_effect_with_leaf_springs():
    p = rm.params(rearSuspension="leaf")
    assert np.array_equal(rp.truck_matrix(p, (0.0, 0.3)), rm.build(p).A)
    u = signals.mixed_road(np.arange(300) * H)
    open_, _ = rp.run_signals(p, u, H)
    switched, _ = rp.run_signals(p, u, H, rp.valve_schedule(300, SCHEDULE))
    for n in rp.SIGNAL_NAMES:
        assert np.array_equal(open_[n], switched[n]), n


def test_closed_valve_gives_the_high_frequency_stiffness_at_every_frequency():
    """valve = 0: Kair(s) = KV1 + KA for all s, on that side only; valve = v: Eq. 7 at RF/v."""
    p = rm.params()
    pm = rp.build(p)
    k = rm.air_constants(p)
    w = 2 * np.pi * np.logspace(-3, 3, 61)
    closed = rp.side_stiffness(pm, 0, (0.0, 1.0), w)
    np.testing.assert_allclose(closed, k["KV1"] + k["KA"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(rp.side_stiffness(pm, 1, (0.0, 1.0), w),
                               rm.air_spring_stiffness_closed_form(p, w), rtol=1e-12)
    for side in (0, 1):
        np.testing.assert_allclose(rp.side_stiffness(pm, side, (1.0, 1.0), w),
                                   rm.air_spring_stiffness_closed_form(p, w), rtol=1e-12)
    for v in (0.5, 0.01):
        np.testing.assert_allclose(rp.side_stiffness(pm, 1, (1.0, v), w),
                                   rm.air_spring_stiffness_closed_form(rm.params(RF=p["RF"] / v), w),
                                   rtol=1e-12)


def test_closed_valve_keeps_each_chambers_gas():
    """No flow: p2 stays where it was and p1 - c_h h is constant, c_h = gamma P10 nu/V10, while
    the valve is closed; the whole spring's gas V10 p1 + V20 p2 - gamma P10 nu h stays zero for
    any valve schedule."""
    p = rm.params()
    c_h = p["gamma"] * p["P10"] * p["nu"] / p["V10"]
    u, valves, sig, _ = road_run(p)
    closed = slice(80, 201)          # t_80 .. t_200: both valves closed over steps 80..199
    for c in rp.REAR:
        p1, p2, h = sig["p1_" + c] - p["P10"], sig["p2_" + c] - p["P10"], sig["h_" + c]
        scale = np.abs(p1).max()
        assert np.ptp(p2[closed]) < 1e-10 * scale, c
        assert np.ptp((p1 - c_h * h)[closed]) < 1e-10 * scale, c
        assert np.ptp(p2[:81]) > 1e-2 * scale, c     # the chambers do exchange when open
        gas = p["V10"] * p1 + p["V20"] * p2 - p["gamma"] * p["P10"] * p["nu"] * h
        assert np.abs(gas).max() < 1e-10 * p["V10"] * scale, c


# --- the Wk-weighted seat acceleration ----------------------------------------------------------

@pytest.mark.parametrize("valves", [(1.0, 1.0), (0.0, 1.0)])
def test_weighted_seat_acceleration_is_wk_times_the_seat_acceleration(valves):
    """The combined system's transfer function from q is Wk(s) times the seat's, for each wheel."""
    pm = rp.build(rm.params())
    f = np.logspace(-1, 2, 40)
    weighted = rp.weighted_seat_response(pm, 2 * np.pi * f, valves)
    expected = rm.wk_response(f)[:, None] * rp.seat_response(pm, 2 * np.pi * f, valves)
    np.testing.assert_allclose(weighted, expected, rtol=1e-8)


def test_weighted_seat_acceleration_starts_at_rest_and_is_independent_of_the_realization():
    """seat_acc_z_Wk from the balanced companion form equals a cascade of the four sections
    (each section tf2ss'd on its own) to 1e-12 of its peak; the unbalanced companion form is
    printed for comparison."""
    p = rm.params()
    u, valves, sig, _ = road_run(p)
    assert sig["seat_acc_z_Wk"][0] == 0.0
    A, B, C = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0))
    D = np.eye(1)
    for num, den in rm._weighting_sections():
        a, b, c, d = scipy.signal.tf2ss(num, den)
        k, j = A.shape[0], a.shape[0]
        A2 = np.zeros((k + j, k + j))
        A2[:k, :k], A2[k:, k:], A2[k:, :k] = A, a, b @ C
        A, B, C, D = A2, np.vstack([B, b @ D]), np.hstack([d @ C, c]), d @ D
    assert np.all(D == 0)
    scale = np.max(np.abs(A), axis=1) ** 0.5          # a rough diagonal scaling of the cascade
    base = rm.build(p)
    for label, (Aw, bw, cw), tol in [
        ("cascade", (A / scale[:, None] * scale[None, :], B[:, 0] / scale, C[0] * scale), 1e-12),
        ("companion, unbalanced", (rm.wk_state_space()[0], rm.wk_state_space()[1][:, 0],
                                   rm.wk_state_space()[2][0]), 1e-7),
    ]:
        other = rp.PortsModel(p, base, Aw, bw, cw)
        X = rp.simulate(other, rp.initial_state(other, u[0]), u, H, valves)
        err = rel(X[:, other.nt:] @ other.cw, sig["seat_acc_z_Wk"])
        print(f"\n{label}: seat_acc_z_Wk differs by {err:.1e} of its peak")
        assert err < tol, label


def test_seat_acceleration_is_the_seat_force_over_its_mass():
    """Ms Zs'' = -Ks d - Cs d', d the seat spring's deflection to the body point (L6, L5)."""
    p = rm.params()
    u, valves, sig, X = road_run(p, n=300)
    seat = rm.unit(rp.SEAT) - rm.point(rm.BODY, p["L6"], p["L5"])
    Z, Zdot = X[:, :rm.NZ], X[:, rm.NZ:2 * rm.NZ]
    expected = -(p["Ks"] * Z @ seat + p["Cs"] * Zdot @ seat) / p["Ms"]
    assert rel(sig["seat_acc_z"], expected) < 1e-12


def test_rk4_of_the_combined_system_is_fourth_order():
    p = rm.params()
    pm = rp.build(p)
    u = np.tile([0.01, 0.0, -0.01, 0.005], (200, 1))
    valves = rp.valve_schedule(200, [(50, (1.0, 1.0)), (50, (0.0, 0.0)), (50, "square")])
    X0 = np.zeros(pm.n)
    exact = rp.simulate(pm, X0, u, H, valves)
    err = [np.abs(rp.simulate_rk4(pm, X0, u, H, valves, n) - exact).max() for n in (2, 4)]
    assert 12 < err[0] / err[1] < 20, err


# --- kinematics, forces and margins -------------------------------------------------------------

@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_body_corner_velocity_is_wheel_velocity_minus_suspension_velocity(rear):
    _, _, sig, _ = road_run(rm.params(rearSuspension=rear), n=300)
    for c in rm.CORNERS:
        scale = np.abs(sig[f"body_{c}_z_vel"]).max()
        diff = sig[f"wheel_{c}_z_vel"] - sig[f"h_{c}_vel"] - sig[f"body_{c}_z_vel"]
        assert np.abs(diff).max() < 1e-13 * scale, c
        # and h_vel is the derivative of h (trapezoidal rule, second order in the step)
        dh = np.diff(sig["h_" + c]) / H
        mid = (sig[f"h_{c}_vel"][1:] + sig[f"h_{c}_vel"][:-1]) / 2
        assert np.abs(dh - mid).max() < 1e-2 * np.abs(mid).max(), c


@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_each_wheel_obeys_its_force_balance(rear):
    """M_i Z_i'' = wheel_load_i - spring_force_i - C_i h_i' along a run with tyre damping, a road
    slope, valves switching: the spring forces (K_A h in K, A0 p1 in the pressure columns) and the
    wheel loads are those of the state equations."""
    p = rm.params(rearSuspension=rear, Ctfl=400.0, Ctfr=0.0, Ctrl=900.0, Ctrr=1500.0)
    pm = rp.build(p)
    n = 400
    u = signals.mixed_road(np.arange(n) * H)
    slopes = np.gradient(u, H, axis=0)
    valves = rp.valve_schedule(n, SCHEDULE)
    X = rp.simulate(pm, rp.initial_state(pm, u[0]), u, H, valves, slopes)[:-1]   # t_k, inputs of step k
    sig = rp.signals(pm, X, u, slopes)
    acc = np.array([pm.A(v) @ x + pm.Bq @ q + pm.Bqdot @ r for x, q, r, v in zip(X, u, slopes, valves)])
    for i, c in enumerate(rm.CORNERS):
        force = sig["wheel_load_" + c] - sig["spring_force_" + c] - p["C" + c] * sig[f"h_{c}_vel"]
        expected = p["M" + c] * acc[:, rm.NZ + i]
        assert np.abs(force - expected).max() < 1e-10 * np.abs(expected).max(), c


@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_wheel_loads_at_an_equilibrium(rear):
    """At rest each tyre carries its spring's force; the dynamic loads have no resultant force or
    moment (gravity is in the static loads); equal offsets under all wheels load nothing."""
    p = rm.params(rearSuspension=rear)
    pm = rp.build(p)
    q = np.array([0.01, -0.005, 0.02, 0.003])
    sig = rp.signals(pm, rp.initial_state(pm, q), q)
    load = np.array([sig["wheel_load_" + c][0] for c in rm.CORNERS])
    spring = np.array([sig["spring_force_" + c][0] for c in rm.CORNERS])
    scale = np.abs(load).max()
    assert scale > 10.0
    np.testing.assert_allclose(load, spring, rtol=0, atol=1e-10 * scale)
    x = np.array([xy[0] for xy in rm.corner_xy(p).values()])
    y = np.array([xy[1] for xy in rm.corner_xy(p).values()])
    assert abs(load.sum()) < 1e-10 * scale
    assert abs(load @ x) < 1e-10 * scale and abs(load @ y) < 1e-10 * scale
    flat = rp.signals(pm, rp.initial_state(pm, np.full(4, 0.02)), np.full(4, 0.02))
    for n in rp.WHEEL_LOAD_NAMES + rp.SPRING_FORCE_NAMES:
        assert abs(flat[n][0]) < 1e-9 * scale, n


def test_wheel_load_is_linear_in_its_own_input_only():
    """The direct feedthrough: d wheel_load_i/d q_j = Kt_i if i = j, else 0."""
    p = rm.params(Ctrl=700.0)
    Z, Zdot = np.full(rm.NZ, 0.003), np.full(rm.NZ, 0.02)
    q = np.array([0.01, 0.0, -0.01, 0.002])
    base = rp.wheel_loads(p, Z, Zdot, q)
    for j in range(4):
        moved = rp.wheel_loads(p, Z, Zdot, q + 1e-3 * np.eye(4)[j])
        for i, c in enumerate(rm.CORNERS):
            d = (moved["wheel_load_" + c] - base["wheel_load_" + c])[0] / 1e-3
            assert d == pytest.approx(p["Kt" + c] if i == j else 0.0, rel=1e-9, abs=1e-9), (i, j)
    slope = rp.wheel_loads(p, Z, Zdot, q, qdot=[0, 0, 0.1, 0])["wheel_load_rl"]
    assert slope[0] - base["wheel_load_rl"][0] == pytest.approx(70.0, rel=1e-12)


def test_margins_at_rest_equal_the_static_compressions():
    p = rm.params()
    s1, s2 = rp.static_compressions(p)
    assert s1 == pytest.approx(11.8e-3, abs=0.05e-3) and s2 == pytest.approx(5.9e-3, abs=0.05e-3)
    assert s1 == pytest.approx(p["Mc"] * rm.G_ACC / (4 * 2.0 * 0.8 * p["Kc"]), rel=1e-15)
    at_rest = rp.cushion_margins(p, np.zeros(rm.NZ))
    assert at_rest["cushion1_margin"][0] == s1 and at_rest["cushion2_margin"][0] == s2
    pm = rp.build(p)
    flat = rp.signals(pm, rp.initial_state(pm, np.full(4, 0.03)), np.full(4, 0.03))
    assert flat["cushion1_margin"][0] == pytest.approx(s1, abs=1e-15)
    assert flat["cushion2_margin"][0] == pytest.approx(s2, abs=1e-15)


def test_margins_follow_the_corners_of_the_footprint():
    """Lifting the lower layer by d opens its cushion by d and closes the upper one by d; pitching
    or rolling it by an angle closes both at their worst corner by a|theta| or b|phi|."""
    p = rm.params()
    a, b = p["cargo_length"] / 2, p["cargo_width"] / 2
    s1, s2 = rp.static_compressions(p)
    cases = [({rm.CARGO1: 1e-3}, (s1 - 1e-3, s2 + 1e-3)),
             ({rm.CARGO1 + 1: 1e-3}, (s1 - a * 1e-3, s2 - a * 1e-3)),
             ({rm.CARGO1 + 2: -2e-3}, (s1 - b * 2e-3, s2 - b * 2e-3)),
             ({rm.CARGO2: -1e-3}, (s1, s2 + 1e-3)),
             ({rm.BODY: 1e-3}, (s1 + 1e-3, s2)),
             # the body pitching about its own CM moves the floor under the cargo by L9 theta
             ({rm.BODY + 1: 1e-3}, (s1 + p["L9"] * 1e-3 - a * 1e-3, s2))]
    for coords, (m1, m2) in cases:
        Z = np.zeros(rm.NZ)
        for k, v in coords.items():
            Z[k] = v
        got = rp.cushion_margins(p, Z)
        assert got["cushion1_margin"][0] == pytest.approx(m1, abs=1e-15), coords
        assert got["cushion2_margin"][0] == pytest.approx(m2, abs=1e-15), coords


# --- static wheel loads -------------------------------------------------------------------------

STATIC_CASES = [
    dict(),
    dict(rearSuspension="leaf"),
    dict(Mc=5000.0, L9=1.5, Ms=200.0, L5=0.4, L6=-0.5, Ktfl=1.1e6, Krr=5e5, Mrl=600.0),
    dict(rearSuspension="leaf", Mc=1.0, Mb=2000.0, L1=3.0, L2=2.5, L3=1.1, Kfl=2e5),
]


@pytest.mark.parametrize("start", STATIC_CASES)
def test_static_wheel_loads_add_up_and_split_by_the_lever_rule(start):
    p = rm.params(**start)
    loads = rp.static_wheel_loads(p)
    total = rm.G_ACC * rp.total_mass(p)
    assert sum(loads.values()) == pytest.approx(total, rel=1e-12)
    front, rear = rp.axle_loads(p)
    assert loads["static_wheel_load_fl"] + loads["static_wheel_load_fr"] == pytest.approx(front, rel=1e-12)
    assert loads["static_wheel_load_rl"] + loads["static_wheel_load_rr"] == pytest.approx(rear, rel=1e-12)
    # the rear sprung load is the one that docs/model.md's P10_static carries
    rear_sprung = rear - rm.G_ACC * (p["Mrl"] + p["Mrr"])
    assert rm.p10_static(p) == pytest.approx(p["PA"] + rear_sprung / 4 / p["A0"], rel=1e-12)
    assert all(v > 0 for v in loads.values())


def test_static_wheel_loads_are_symmetric_for_a_symmetric_truck():
    """With the seat on the centre line the left and right loads are equal; the seat to the left
    (L5 > 0) loads the left wheels more."""
    sym = rp.static_wheel_loads(rm.params(L5=0.0))
    assert sym["static_wheel_load_fl"] == pytest.approx(sym["static_wheel_load_fr"], rel=1e-12)
    assert sym["static_wheel_load_rl"] == pytest.approx(sym["static_wheel_load_rr"], rel=1e-12)
    left = rp.static_wheel_loads(rm.params(L5=0.3))
    assert left["static_wheel_load_fl"] > left["static_wheel_load_fr"]
    assert left["static_wheel_load_rl"] > left["static_wheel_load_rr"]


@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_static_stiffness_is_the_equilibriums(rear):
    """K_static is the matrix whose solve reference_model.equilibrium uses for a road offset."""
    p = rm.params(rearSuspension=rear)
    m = rm.build(p)
    q = np.array([0.01, -0.005, 0.02, 0.003])
    Z = rm.equilibrium(m, q)[:rm.NZ]
    Q = np.concatenate([[p["Kt" + c] for c in rm.CORNERS] * q, np.zeros(rm.NZ - 4)])
    np.testing.assert_allclose(rp.static_stiffness(p) @ Z, Q, rtol=0, atol=1e-9 * np.abs(Q).max())


def test_valve_schedule():
    v = rp.valve_schedule(9, [(2, (0.0, 0.0)), (4, "square"), (1, (0.5, 0.2))])
    np.testing.assert_array_equal(v, [[0, 0], [0, 0], [0, 1], [1, 0], [0, 1], [1, 0],
                                      [0.5, 0.2], [1, 1], [1, 1]])
    assert math.isclose(rp.held_inputs(np.arange(3.0))[0], 0.0)
    np.testing.assert_array_equal(rp.held_inputs(np.arange(3.0)), [0, 0, 1, 2])
