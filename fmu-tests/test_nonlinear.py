"""The nonlinear mode (modelType = nonlinear, integrator = adaptive) through the packed FMU.

- small motion: the nonlinear outputs of adiabatic chambers (hA1 = hA2 = 0, what the linear
  model linearizes) equal the linear ones to 1e-3 of their peak;
- a slowly compressed rear side of adiabatic chambers: spring force within 0.5 % of the
  adiabatic law, valves open (both chambers) and closed (main chamber alone), written here
  from docs/model.md;
- a violent bump (a 12 cm block at 20 m/s): the linear model pulls the upper cargo layer down
  faster than gravity, the nonlinear one never does, and no total wheel load goes below zero;
- exact with nonlinear is refused at initialization, naming the integrator.
"""
import numpy as np
import pytest

from test_hardening import fmu, refused  # noqa: F401 (fixture)

G = 9.81
H = 0.0025
NONLINEAR = dict(modelType="nonlinear", integrator="adaptive")
# Chambers whose walls take no heat: the linear model is their linearization.
ADIABATIC = dict(hA1=0.0, hA2=0.0, **NONLINEAR)
ACCELERATIONS = ["floor_acc_z", "floor_acc_pitch", "floor_acc_roll", "cargo1_acc_z", "cargo1_acc_pitch",
                 "cargo1_acc_roll", "cargo2_acc_z", "cargo2_acc_pitch", "cargo2_acc_roll", "seat_acc_z"]
CORNERS = ["fl", "fr", "rl", "rr"]


def start_value(variables, name):
    return float(variables[name].start)


def p10_static(run_fmu):
    return run_fmu({}, np.zeros((1, 4)), H, read=["P10_static"])["P10_static"][0]


def smooth_block(t, height, t0, length):
    """A block of the given height, driven over from t0 for `length` s, with 5 ms cosine edges."""
    edge = 0.005
    up = np.clip((t - t0) / edge, 0.0, 1.0)
    down = np.clip((t - t0 - length) / edge, 0.0, 1.0)
    return height * 0.5 * ((1 - np.cos(np.pi * up)) - (1 - np.cos(np.pi * down)))


def test_small_motion_is_the_linear_model(run_fmu):
    p10 = p10_static(run_fmu)
    t = np.arange(1600) * H
    # 0.01 mm: the gas laws' second-order terms stay below 1e-3 of the motion over 4 s. They
    # include a slow rise of the pressures: the orifice's dissipation stays in the adiabatic gas
    # (docs/model.md, "Large motion"), growing with the square of the amplitude and with time
    # (at 0.03 mm p1_rl is 1.1e-3 of its peak off after 4 s).
    a = 1e-5
    u = np.stack([a * np.sin(2 * np.pi * 1.7 * t), a * np.sin(2 * np.pi * 2.9 * t + 1),
                  a * np.sin(2 * np.pi * 11 * t + 2), a * np.sin(2 * np.pi * 7 * t + 3)], axis=1)
    read = ACCELERATIONS + [f"h_{c}" for c in CORNERS] + [f"wheel_load_{c}" for c in CORNERS] + ["p1_rl", "p2_rr"]
    linear = run_fmu(dict(P10=p10), u, H, read=read)
    nonlinear = run_fmu(dict(P10=p10, rtol=1e-8, **ADIABATIC), u, H, read=read)
    for name in read:
        if name.startswith("p"):
            lin, non = linear[name] - p10, nonlinear[name] - p10
        else:
            lin, non = linear[name], nonlinear[name]
        peak = np.max(np.abs(lin))
        assert np.max(np.abs(non - lin)) <= 1e-3 * peak, (name, np.max(np.abs(non - lin)) / peak)


@pytest.mark.parametrize("valve", [1.0, 0.0], ids=["open", "closed"])
def test_slow_compression_follows_the_adiabatic_law(run_fmu, variables, valve):
    p10 = p10_static(run_fmu)
    gamma, nu, alpha = (start_value(variables, n) for n in ("gamma", "nu", "alpha"))
    a0, v10, v20, pa = (start_value(variables, n) for n in ("A0", "V10", "V20", "PA"))
    # The road warped slowly (left rear and right front up, the others down): the body cannot
    # follow by tilting, so the rear-left springs compress.
    t = np.arange(1, 401) * 0.05
    w = 0.1 * 0.5 * (1 - np.cos(np.pi * t / 20.0))
    u = np.stack([-w, w, w, -w], axis=1)
    start = dict(P10=p10, valve_rl=valve, valve_rr=valve, **ADIABATIC)
    out = run_fmu(start, u, 0.05, read=["h_rl", "spring_force_rl"])
    h = out["h_rl"]
    assert h.max() > 0.035
    if valve:
        p = p10 * ((v10 + v20) / (v10 + v20 - nu * h)) ** gamma
    else:
        p = p10 * (v10 / (v10 - nu * h)) ** gamma
    law = 2 * (p - pa) * (a0 - alpha * h)
    static = 2 * (p10 - pa) * a0
    force = out["spring_force_rl"] + static
    assert np.max(np.abs(force / law - 1)) < 5e-3, np.max(np.abs(force / law - 1))
    # and the hardening the linear model misses: closed at the deepest point, the gas force
    # exceeds the linear spring's KV1 + KA by a margin.
    if not valve:
        k_linear = gamma * p10 * nu * a0 / v10 - (p10 - pa) * alpha
        deepest = np.argmax(h)
        assert force[deepest] - static > 1.2 * 2 * k_linear * h[deepest]


def test_a_violent_bump_lifts_the_cargo_instead_of_pulling_it(run_fmu, variables):
    v = 20.0
    wheelbase = start_value(variables, "L1") + start_value(variables, "L2")
    t = np.arange(800) * H
    front = smooth_block(t, 0.12, 0.1, 0.5 / v)
    rear = smooth_block(t, 0.12, 0.1 + wheelbase / v, 0.5 / v)
    u = np.stack([front, front, rear, rear], axis=1)
    loads = [f"wheel_load_{c}" for c in CORNERS] + [f"static_wheel_load_{c}" for c in CORNERS]
    read = ["cargo2_acc_z", "cushion1_margin", "cushion2_margin"] + loads
    linear = run_fmu({}, u, H, read=read)
    nonlinear = run_fmu(NONLINEAR, u, H, read=read)
    # The linear cushion pulls the upper layer down faster than gravity: it cannot.
    assert linear["cargo2_acc_z"].min() < -1.5 * G, linear["cargo2_acc_z"].min()
    assert linear["cushion2_margin"].min() < 0
    # The nonlinear one lets it fly: never below −g (a rounding's worth), and it does lift off.
    # (The lower layer may well go below −g: the upper one lands on it.)
    assert nonlinear["cargo2_acc_z"].min() >= -G * (1 + 1e-9), nonlinear["cargo2_acc_z"].min()
    assert nonlinear["cushion2_margin"].min() < 0
    for c in CORNERS:
        total = nonlinear[f"wheel_load_{c}"] + nonlinear[f"static_wheel_load_{c}"]
        assert total.min() >= -1e-6 * nonlinear[f"static_wheel_load_{c}"][0], (c, total.min())
    # The linear model's wheels pull on the road: its total loads go negative.
    assert min((linear[f"wheel_load_{c}"] + linear[f"static_wheel_load_{c}"]).min() for c in CORNERS) < 0


def test_exact_with_nonlinear_is_refused_at_initialization(fmu):
    handle = fmu()
    handle.set_values(dict(modelType="nonlinear"))
    handle.enter_initialization()
    refused(handle, handle.exit_initialization, "parameter integrator", "(exact) cannot run modelType = nonlinear")
