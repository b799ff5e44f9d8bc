"""The Python road generator (road.py) against ISO 8608: by its Welch PSD and its variance, not by
its formula; and the geometry of the four wheels: rear follows front, left and right as chosen."""
import math

import numpy as np
import pytest
import scipy.signal

import road

DT = 0.0025
SPEED = 20.0
LONG = 2**22 * DT      # about 2.9 h of road: 1000 Welch segments of 8192 samples


@pytest.fixture(scope="module")
def long_road():
    return road.generate(LONG, DT, SPEED, "B", seed=3)


def third_octave_ratios(f, psd, target, lo=0.5, hi=30.0, per_octave=3):
    """Band-averaged measured/target PSD in 1/3-octave bands from lo to hi: {centre: ratio}."""
    edges = lo * 2.0 ** np.arange(0.0, math.log2(hi / lo) + 1e-9, 1 / per_octave)
    out = {}
    for a, b in zip(edges[:-1], edges[1:]):
        band = (f >= a) & (f < b)
        out[round(math.sqrt(a * b), 2)] = psd[band].mean() / target[band].mean()
    return out


def test_class_levels_follow_iso_8608():
    assert road.gd_n0("A") == 16e-6
    assert road.gd_n0("B") == 64e-6
    assert road.gd_n0("c") == 256e-6
    assert road.gd_n0("E") == 4096e-6
    assert math.isclose(road.gd_n0("H"), 262144e-6)
    for bad in ("I", "", "BB", 1):
        with pytest.raises(ValueError):
            road.gd_n0(bad)
    # sigma of class B: about 9.6 mm, whatever the speed
    assert math.isclose(math.sqrt(road.variance("B")), 9.56e-3, rel_tol=1e-3)


def test_welch_psd_matches_the_target(long_road):
    """Every track's Welch PSD within 4 % of Sq(f) in each 1/3-octave band from 0.5 to 30 Hz."""
    for wheel in (0, 1):
        f, psd = scipy.signal.welch(long_road[:, wheel], fs=1 / DT, nperseg=8192)
        ratios = third_octave_ratios(f, psd, road.target_psd(f, SPEED, "B"))
        print(f"\nwheel {wheel}: worst band {max(ratios.values(), key=lambda r: abs(r - 1)):.4f}")
        bad = {c: round(r, 3) for c, r in ratios.items() if abs(r - 1) > 0.04}
        assert not bad, f"PSD ratio off by more than 4 % in bands {bad}"


@pytest.mark.parametrize("road_class, speed", [("A", 10.0), ("E", 30.0)])
def test_other_classes_and_speeds(road_class, speed):
    """The level scales with the class and the corner nc*v with the speed (shorter roads, 8 %)."""
    q = road.generate(2**20 * DT, DT, speed, road_class, seed=5)
    f, psd = scipy.signal.welch(q[:, 0], fs=1 / DT, nperseg=4096)
    ratios = third_octave_ratios(f, psd, road.target_psd(f, speed, road_class), lo=0.5, hi=20.0)
    bad = {c: round(r, 3) for c, r in ratios.items() if abs(r - 1) > 0.08}
    assert not bad, f"class {road_class} at {speed} m/s: {bad}"


def test_variance_is_the_integral_of_the_psd(long_road):
    for wheel in range(4):
        ratio = long_road[:, wheel].var() / road.variance("B")
        assert abs(ratio - 1) < 0.03, f"wheel {wheel}: variance ratio {ratio:.4f}"


def test_rear_wheels_follow_the_front_track_one_wheelbase_later():
    q = road.generate(20.0, DT, SPEED, seed=1)
    lag = 130                                    # 6.5 m / 20 m/s = 0.325 s = 130 steps
    assert np.array_equal(q[lag:, 2], q[:-lag, 0])
    assert np.array_equal(q[lag:, 3], q[:-lag, 1])
    assert not np.allclose(q[:lag, 2], 0.0)      # road under the rear wheels from the start


def test_a_delay_between_samples_is_interpolated():
    dt = 0.003                                   # 0.325 s = 108.33 steps
    q = road.generate(20.0, dt, SPEED, seed=1)
    t = np.arange(len(q)) * dt
    later = t >= 0.325
    np.testing.assert_allclose(q[later, 2], np.interp(t[later] - 0.325, t, q[:, 0]), atol=1e-12)


def test_same_seed_same_road_other_seed_other_road():
    a = road.generate(5.0, DT, seed=7)
    assert np.array_equal(a, road.generate(5.0, DT, seed=7))
    assert not np.allclose(a, road.generate(5.0, DT, seed=8))
    assert a.shape == (2000, 4)


def test_left_and_right_are_independent_by_default(long_road):
    left, right = long_road[:, 0], long_road[:, 1]
    correlation = np.corrcoef(left, right)[0, 1]
    assert abs(correlation) < 0.05, correlation
    f, coh = scipy.signal.coherence(left, right, fs=1 / DT, nperseg=4096)
    band = (f > 0.5) & (f < 30)
    assert coh[band].mean() < 0.01, coh[band].mean()


def test_constant_correlation():
    q = road.generate(2**21 * DT, DT, SPEED, seed=2, coherence=0.6)
    f, coh = scipy.signal.coherence(q[:, 0], q[:, 1], fs=1 / DT, nperseg=4096)
    band = (f > 0.5) & (f < 30)
    assert abs(coh[band].mean() - 0.36) < 0.02
    assert abs(q[:, 1].var() / road.variance() - 1) < 0.05


def test_isotropic_coherence_model():
    """The magnitude-squared coherence of the two tracks is rho(f)^2 = (x K1(x))^2, and the right
    track keeps the target PSD (octave bands: this road is shorter, so the estimate is noisier)."""
    assert math.isclose(road.isotropic_coherence(0.0, SPEED, 0.0 + 1e-12), 1.0, rel_tol=1e-6)
    q = road.generate(2**21 * DT, DT, SPEED, seed=4, coherence="isotropic")
    f, coh = scipy.signal.coherence(q[:, 0], q[:, 1], fs=1 / DT, nperseg=4096)
    expected = road.isotropic_coherence(f, SPEED) ** 2
    for lo, hi in [(0.3, 0.6), (0.6, 1.2), (1.2, 2.4), (2.4, 4.8), (4.8, 9.6)]:
        band = (f >= lo) & (f < hi)
        assert abs(coh[band].mean() - expected[band].mean()) < 0.03, (lo, hi)
    f, psd = scipy.signal.welch(q[:, 1], fs=1 / DT, nperseg=4096)
    ratios = third_octave_ratios(f, psd, road.target_psd(f, SPEED), lo=0.5, hi=32.0, per_octave=1)
    bad = {c: round(r, 3) for c, r in ratios.items() if abs(r - 1) > 0.08}
    assert not bad, bad
