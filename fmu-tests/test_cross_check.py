"""The acceptance criterion: the FMU against the independent reference model, step by step.

Every output and every observable local of the FMU is compared with the reference's, relative
to that signal's peak magnitude over the run (run with -s to see the measured errors).
"""
import math

import numpy as np
import pytest

from studies import reference_model as rm
from studies import signals

H = 0.0025
STATE_LOCALS = rm.DOF_NAMES + rm.VEL_NAMES + rm.H_NAMES
SUSPENSIONS = ("air", "leaf")


def reference(start, u, h, substeps=None, x0=None):
    """Reference outputs and locals for the FMU's run: ZOH, or plain RK4 with `substeps`."""
    m = rm.build(rm.params(**start))
    x0 = rm.equilibrium(m, u[0]) if x0 is None else x0
    if substeps is None:
        xs = rm.simulate_zoh(m, x0, u, h)
    else:
        xs = rm.simulate_rk4(m, x0, u, h, substeps)
    return {**dict(zip(rm.OUTPUT_NAMES, m.outputs(xs).T)), **m.locals(xs)}, xs


def peak_errors(fmu, ref, names, P10=rm.DEFAULTS["P10"]):
    """Name -> max deviation / peak of the reference signal (pressures as deviations from P10)."""
    errs = {}
    for n in names:
        offset = P10 if n in rm.PRESSURE_NAMES else 0.0
        errs[n] = signals.peak_error(fmu[n] - offset, ref[n] - offset)
    return errs


def assert_within(errs, tol, label):
    """All relative errors <= tol; prints the worst, names every offender."""
    worst = max(errs, key=errs.get)
    print(f"\n{label}: max relative error {errs[worst]:.2e} ({worst})")
    bad = {n: f"{e:.2e}" for n, e in errs.items() if not e <= tol}
    assert not bad, f"{label}: relative errors above {tol:g}: {bad}"


def mixed_road(n, h):
    return signals.mixed_road(np.arange(n) * h)


@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_exact_integrator_matches_zoh_reference(run_fmu, rear):
    """integrator=exact is the exact discretization with inputs held over each step."""
    start = dict(rearSuspension=rear, integrator="exact")
    u = mixed_road(1600, H)
    fmu = run_fmu(start, u, H)
    ref, _ = reference(start, u, H)
    assert_within(peak_errors(fmu, ref, rm.OUTPUT_NAMES), 1e-7, f"exact {rear} outputs")
    assert_within(peak_errors(fmu, ref, STATE_LOCALS), 1e-7, f"exact {rear} locals")
    if rear == "air":
        assert_within(peak_errors(fmu, ref, rm.PRESSURE_NAMES), 1e-7, "exact air pressures")
    else:   # no air spring is fitted: the pressure locals read P10
        for n in rm.PRESSURE_NAMES:
            assert np.all(fmu[n] == rm.DEFAULTS["P10"]), n


@pytest.mark.parametrize("rear", SUSPENSIONS)
@pytest.mark.parametrize("h, substeps", [(0.0025, 1), (0.01, 4)])
def test_rk4_integrator_matches_plain_rk4(run_fmu, rear, h, substeps):
    """integrator=rk4 takes ceil(h/rk4_step) equal RK4 sub-steps with the input held."""
    start = dict(rearSuspension=rear, integrator="rk4", rk4_step=0.0025)
    u = mixed_road(int(round(4.0 / h)), h)
    fmu = run_fmu(start, u, h)
    ref, _ = reference(start, u, h, substeps=substeps)
    names = rm.OUTPUT_NAMES + STATE_LOCALS + (rm.PRESSURE_NAMES if rear == "air" else ())
    assert_within(peak_errors(fmu, ref, names), 1e-6, f"rk4 {rear} h={h}")


def test_variable_step_sizes(run_fmu):
    """fmi2DoStep advances by whatever step it is given, here alternating 1 ms and 4 ms."""
    hs = np.tile([0.001, 0.004], 500)
    u = signals.mixed_road(np.concatenate([[0.0], np.cumsum(hs)[:-1]]))
    fmu = run_fmu({}, u, hs)
    ref, _ = reference({}, u, hs)
    assert_within(peak_errors(fmu, ref, rm.OUTPUT_NAMES + STATE_LOCALS + rm.PRESSURE_NAMES),
                  1e-7, "variable steps")


def test_tunable_orifice_change_mid_run(run_fmu):
    """Changing RF between steps acts from the next step on; the states stay continuous."""
    u = mixed_road(1200, H)
    k = 600
    fmu = run_fmu({}, u, H, changes={k: {"RF": 8e6}})
    first, xs = reference({}, u[:k], H)
    second, _ = reference(dict(RF=8e6), u[k:], H, x0=xs[-1])
    ref = {n: np.concatenate([first[n], second[n][1:]]) for n in first}
    assert_within(peak_errors(fmu, ref, rm.OUTPUT_NAMES + STATE_LOCALS + rm.PRESSURE_NAMES),
                  1e-7, "RF change")


@pytest.mark.parametrize("rear, freq, wheels", [
    ("air", 1.5, (0,)), ("air", 8.0, (0,)), ("air", 1.5, (2,)), ("air", 8.0, (0, 1, 2, 3)),
    ("leaf", 8.0, (2,)),
])
def test_sine_steady_state_matches_frequency_response(run_fmu, rear, freq, wheels):
    """Amplitude and phase after the transient against the continuous H(jw).

    The FMU holds each sample over a step, so the comparison uses H(jw) folded over the
    sampling lines (reference_model.sampled_zoh_response); the plain H(jw) would be off by the
    half-step delay (6% at 8 Hz).
    """
    start = dict(rearSuspension=rear)
    m = rm.build(rm.params(**start))
    slowest = -max(ev.real for ev in np.linalg.eigvals(m.A) if abs(ev) > 1e-9)
    settle = 20.0 / slowest                         # the transient has decayed by e^-20
    window = math.ceil(2.0 * freq) / freq           # whole periods, about 2 s
    n_total = int(round((settle + window) / H))
    n_fit = int(round(window / H))
    t = np.arange(n_total + 1) * H
    fmu = run_fmu(start, signals.sine_on(t[:-1], freq, wheels), H, read=rm.OUTPUT_NAMES)
    expected = rm.sampled_zoh_response(m, 2 * math.pi * freq, H)[:, list(wheels)].sum(axis=1) * 0.01
    errs = {}
    for i, n in enumerate(rm.OUTPUT_NAMES):
        fitted = signals.fit_phasor(t[-n_fit:], fmu[n][-n_fit:], freq)
        errs[n] = abs(fitted - expected[i]) / abs(expected[i])
    assert_within(errs, 1e-4, f"sine {rear} {freq} Hz wheels {wheels}")


@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_starts_at_static_equilibrium_for_initial_inputs(run_fmu, rear):
    """A constant road offset given before exitInitializationMode causes no transient."""
    q = np.array([0.01, -0.005, 0.02, 0.003])
    start = dict(rearSuspension=rear)
    fmu = run_fmu(start, np.tile(q, (200, 1)), H)
    m = rm.build(rm.params(**start))
    x = rm.equilibrium(m, q)
    eq = m.locals(x)
    wheel_acc = np.abs(m.B @ q).max()      # the size of the forces that must cancel
    for n in rm.OUTPUT_NAMES:
        assert np.abs(fmu[n]).max() < 1e-9 * wheel_acc, n
    scale = np.abs(x[:rm.NZ]).max()
    for n in rm.DOF_NAMES + rm.H_NAMES:
        assert np.abs(fmu[n] - eq[n][0]).max() < 1e-9 * scale, n
    if rear == "air":
        dev = eq["p1_rl"][0] - rm.DEFAULTS["P10"]
        for n in rm.PRESSURE_NAMES:
            assert abs(fmu[n][0] - eq[n][0]) < 1e-9 * abs(dev), n
        assert fmu["p1_rl"][0] == pytest.approx(fmu["p2_rl"][0], rel=1e-12)
        assert fmu["p1_rr"][0] == pytest.approx(fmu["p2_rr"][0], rel=1e-12)


def test_leaf_pressure_locals_read_p10(run_fmu):
    fmu = run_fmu(dict(rearSuspension="leaf", P10=0.6e6), mixed_road(100, H), H,
                  read=rm.PRESSURE_NAMES)
    for n in rm.PRESSURE_NAMES:
        assert np.all(fmu[n] == 0.6e6), n
