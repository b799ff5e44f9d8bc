"""Self-checks of the reference model: they need no FMU and make its evidence worth something."""
import math

import numpy as np
import pytest

from studies import reference_model as rm

SUSPENSIONS = ("air", "leaf")


@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_stiffness_and_damping_are_symmetric_psd(rear):
    K, C = rm.stiffness_damping(rm.params(rearSuspension=rear))
    for X in (K, C):
        assert np.array_equal(X, X.T)
        assert np.linalg.eigvalsh(X).min() > -1e-12 * np.abs(X).max()
    assert np.linalg.eigvalsh(K).min() > 0      # the tyres hold every coordinate


def test_cushion_quadrature_matches_lumped_elements():
    """The lumped cushion elements of docs/model.md are the exact integral over the footprint."""
    p = rm.params()
    a, b = p["cargo_length"] / 2, p["cargo_width"] / 2
    lumped = (4 * a * b * np.outer(rm.unit(8) - rm.unit(5) - p["L9"] * rm.unit(6),
                                   rm.unit(8) - rm.unit(5) - p["L9"] * rm.unit(6))
              + 4 / 3 * a**3 * b * np.outer(rm.unit(9) - rm.unit(6), rm.unit(9) - rm.unit(6))
              + 4 / 3 * a * b**3 * np.outer(rm.unit(10) - rm.unit(7), rm.unit(10) - rm.unit(7)))
    np.testing.assert_allclose(rm.cushion_matrix(p, rm.BODY, -p["L9"], rm.CARGO1), lumped,
                               rtol=1e-12, atol=1e-12)


def test_stiffness_matches_paper_appendix_magnitudes():
    """Appendix A's K (suspension springs excluded; L7 = a, L8 = b), compared signs aside."""
    p = rm.params(rearSuspension="leaf", Kfl=0.0, Kfr=0.0, Krl=0.0, Krr=0.0)
    K, _ = rm.stiffness_damping(p)
    L5, L6, L9, Ks, Kc = p["L5"], p["L6"], p["L9"], p["Ks"], p["Kc"]
    L7, L8 = p["cargo_length"] / 2, p["cargo_width"] / 2
    paper = {  # 1-based (row, column) as printed
        (1, 1): p["Ktfl"], (3, 3): p["Ktrl"], (5, 5): Ks, (5, 7): L6 * Ks, (5, 8): L5 * Ks,
        (6, 6): Ks + 4 * L7 * L8 * Kc, (6, 7): 4 * L7 * L8 * L9 * Kc - L6 * Ks,
        (7, 7): Ks * L6**2 + 4 * L8 * Kc * L7**3 / 3 + 4 * L8 * Kc * L7 * L9**2,
        (7, 8): L5 * L6 * Ks, (7, 9): 4 * L7 * L8 * L9 * Kc, (7, 10): 4 * L7**3 * L8 * Kc / 3,
        (8, 8): Ks * L5**2 + 4 * L7 * Kc * L8**3 / 3, (9, 9): 8 * L7 * L8 * Kc,
        (10, 10): 8 * L7**3 * L8 * Kc / 3, (11, 14): 4 * L7 * L8**3 * Kc / 3,
    }
    for (i, j), value in paper.items():
        assert abs(K[i - 1, j - 1]) == pytest.approx(abs(value), rel=1e-12), (i, j)


def test_cargo_inertia_matches_table_2():
    ic_pitch, ic_roll = rm.cargo_inertia(rm.params())
    assert ic_pitch == pytest.approx(2125.2, rel=1e-3)
    assert ic_roll == pytest.approx(445.2, rel=1e-3)


def test_air_spring_constants_and_closed_form():
    p = rm.params()
    k = rm.air_constants(p)
    assert k["KV1"] == pytest.approx(76.8e3, rel=2e-3)
    assert k["KV12"] == pytest.approx(15.0e3, rel=3e-3)
    assert k["KA"] == pytest.approx(53.5e3, rel=2e-3)
    assert k["tau"] == pytest.approx(0.010, rel=3e-3)
    w = 2 * np.pi * np.logspace(-2, 3, 200)
    np.testing.assert_allclose(rm.air_spring_stiffness(p, w),
                               rm.air_spring_stiffness_closed_form(p, w), rtol=1e-12)
    low, high = rm.air_spring_stiffness(p, [1e-4, 1e7])
    assert low.real == pytest.approx(k["KV12"] + k["KA"], rel=1e-6)
    assert high.real == pytest.approx(k["KV1"] + k["KA"], rel=1e-6)


@pytest.mark.parametrize("RF, f_peak", [(0.5e6, 11.6), (2e6, 2.9), (8e6, 0.72)])
def test_air_spring_phase_peak(RF, f_peak):
    """docs/model.md: the phase of Kair peaks at about 18 degrees; larger RF moves it lower."""
    f = np.logspace(-2, 3, 20001)
    phase = np.degrees(np.angle(rm.air_spring_stiffness(rm.params(RF=RF), 2 * np.pi * f)))
    i = np.argmax(phase)
    assert phase[i] == pytest.approx(18.0, abs=0.5)
    assert f[i] == pytest.approx(f_peak, rel=0.02)


@pytest.mark.parametrize("Mc, expected", [(1000, 0.373e6), (3000, 0.568e6), (5000, 0.762e6)])
def test_p10_static_matches_table_4(Mc, expected):
    assert rm.p10_static(rm.params(Mc=Mc)) == pytest.approx(expected, rel=1e-3)


def test_gas_invariant_is_conserved():
    """V10*p1 + V20*p2 - gamma*P10*nu*h has zero time derivative on every trajectory."""
    p = rm.params()
    m = rm.build(p)
    rows = rm.suspension_rows(p)
    for s, c in enumerate(("rl", "rr")):
        w = np.zeros(m.n)
        w[2 * rm.NZ + 2 * s] = p["V10"] * rm.P_SCALE
        w[2 * rm.NZ + 2 * s + 1] = p["V20"] * rm.P_SCALE
        w[:rm.NZ] = -p["gamma"] * p["P10"] * p["nu"] * rows[c]
        assert np.abs(w @ m.A).max() < 1e-12 * np.abs(w).max() * np.abs(m.A).max()
        assert np.abs(w @ m.B).max() == 0


@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_equilibrium_is_a_rest_point(rear):
    m = rm.build(rm.params(rearSuspension=rear))
    q = np.array([0.01, -0.005, 0.02, 0.003])
    x = rm.equilibrium(m, q)
    assert np.abs(m.A @ x + m.B @ q).max() < 1e-12 * np.abs(m.B @ q).max()
    if rear == "air":
        pr = x[2 * rm.NZ:]
        assert pr[0] == pr[1] and pr[2] == pr[3]


@pytest.mark.parametrize("rear", SUSPENSIONS)
def test_zoh_is_a_semigroup_and_rk4_is_fourth_order(rear):
    m = rm.build(rm.params(rearSuspension=rear))
    Phi, Gam = rm.zoh(m, 0.005)
    Phi2, Gam2 = rm.zoh(m, 0.0025)
    np.testing.assert_allclose(Phi, Phi2 @ Phi2, atol=1e-12 * np.abs(Phi).max())
    np.testing.assert_allclose(Gam, Phi2 @ Gam2 + Gam2, atol=1e-12 * np.abs(Gam).max())
    u = np.tile([0.01, 0.0, -0.01, 0.005], (200, 1))
    x0 = np.zeros(m.n)
    exact = rm.simulate_zoh(m, x0, u, 0.0025)
    err = [np.abs(rm.simulate_rk4(m, x0, u, 0.0025, n) - exact).max() for n in (2, 4)]
    assert 12 < err[0] / err[1] < 20


@pytest.mark.parametrize("freq", [1.5, 8.0])
def test_sampled_frequency_response_matches_discretization(freq):
    """The aliasing sum from continuous H(jw) equals the transfer function of (Phi, Gam)."""
    m = rm.build(rm.params())
    T = 0.0025
    Phi, Gam = rm.zoh(m, T)
    z = np.exp(2j * math.pi * freq * T)
    Hd = m.Cy @ np.linalg.solve(z * np.eye(m.n) - Phi, Gam)
    Hs = rm.sampled_zoh_response(m, 2 * math.pi * freq, T)
    assert np.all(np.abs(Hs - Hd) < 1e-10 * np.abs(Hd))
    # and why the sum is needed: the plain H(jw) misses the hold's half-step delay
    H = rm.freq_response(m, 2 * math.pi * freq)[0]
    assert np.abs(H - Hd).max() > 1e-2 * np.abs(Hd).max()


# ISO 2631-1 Table 3 (Wk) and the Wd values at 1 and 4 Hz.
WK_TABLE = [(1.0, 0.482), (4.0, 0.967), (6.3, 1.054), (10.0, 0.988), (16.0, 0.768)]
WD_TABLE = [(1.0, 1.011), (4.0, 0.512)]


@pytest.mark.parametrize("f, expected", WK_TABLE)
def test_weighting_wk_matches_iso_2631_table(f, expected):
    gain = abs(rm.wk_response(f))
    print(f"|Wk({f} Hz)| = {gain:.5f} (table {expected})")
    assert gain == pytest.approx(expected, rel=0.015)


@pytest.mark.parametrize("f, expected", WD_TABLE)
def test_weighting_wd_matches_iso_2631_table(f, expected):
    gain = abs(rm.wd_response(f))
    print(f"|Wd({f} Hz)| = {gain:.5f} (table {expected})")
    assert gain == pytest.approx(expected, rel=0.015)


@pytest.mark.parametrize("vertical, order", [(True, 8), (False, 6)])
def test_weighting_state_space_is_the_product(vertical, order):
    """tf2ss of the product polynomial: its order, D = 0, damped poles, the same response."""
    A, B, C, D = rm.wk_state_space(vertical)
    assert A.shape == (order, order)
    assert np.all(D == 0)
    assert np.linalg.eigvals(A).real.max() < 0
    f = np.logspace(-1, math.log10(400), 50)
    np.testing.assert_allclose(rm.state_space_response(A, B, C, D, f), rm.wk_response(f, vertical), rtol=1e-8)
