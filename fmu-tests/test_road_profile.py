"""RoadProfile.fmu, the road as users see it: validation by fmpy and fmutool, the ISO 8608 PSD of
each class, the rear tracks as the front ones one wheelbase later at constant and varying speed,
independence of the communication step, the shapes of the events, and its FMU state.

The FMU comes from ROADPROFILE_FMU (set by `cargo xtask test`), else target/fmu/RoadProfile.fmu.
"""
import zipfile

import numpy as np
import pytest
import scipy.signal
from fmpy.validation import validate_fmu

from studies import road_system as rs
from conftest import Slave, fmutool_check, packed
from studies.road_system import QS

N0, NC = 0.1, 0.011                    # ISO 8608 reference and docs/model.md's low cut-off, cycles/m
WHEELBASE = 6.5                         # VehicleCargo's L1 + L2, RoadProfile's default
KINDS = {"bump": 1, "pothole": 2, "step": 3}


def gd_n0(road_class):
    """ISO 8608 class mean of Gd(n0): 16e-6 m^3 for A (1), four times that per class."""
    return 16e-6 * 4.0 ** (road_class - 1)


@pytest.fixture(scope="module")
def fmu():
    return packed(rs.road_profile_fmu(), "ROADPROFILE_FMU")


def drive(fmu, start, steps, speeds=None, accelerations=None, read=QS + ("distance",)):
    """RoadProfile from t = 0 over the step sizes `steps`; speeds[k] (and its derivative
    accelerations[k]) set before step k. Returns (t_0..t_n, values (n + 1, len(read)))."""
    road = Slave(fmu, start)
    try:
        rows, times = [road.get(read)], [0.0]
        for k, h in enumerate(steps):
            if speeds is not None:
                road.set({"speed": float(speeds[k])})
            if accelerations is not None:
                road.set_derivatives({"speed": float(accelerations[k])})
            road.step(h)
            rows.append(road.get(read))
            times.append(road.t)
    finally:
        road.close()
    return np.array(times), np.array(rows)


# --- validation ---------------------------------------------------------------------------------

def test_fmpy_validates_the_fmu(fmu):
    assert validate_fmu(fmu) == []


def test_fmutool_check_reports_no_error(fmu, tmp_path):
    fmutool_check(fmu, tmp_path)


def test_archive_layout_matches_vehicle_cargo(fmu):
    names = zipfile.ZipFile(fmu).namelist()
    assert names[0] == "modelDescription.xml" and "documentation/index.html" in names
    assert "binaries/linux64/RoadProfile.so" in names
    # The same platforms as VehicleCargo.fmu, packed by the same `cargo xtask fmu`.
    truck = zipfile.ZipFile(rs.vehicle_cargo_fmu()).namelist()
    assert ("binaries/win64/RoadProfile.dll" in names) == ("binaries/win64/VehicleCargo.dll" in truck)


# --- the ISO 8608 spectrum ----------------------------------------------------------------------

SAMPLES = 1 << 17                       # 6.5 km at 5 cm
BANDS = [(0.04, 0.08), (0.08, 0.16), (0.16, 0.32), (0.32, 0.64), (0.64, 1.28)]   # cycles/m


@pytest.fixture(scope="module")
def roads(fmu):
    """The left and right track of classes A..E (independent roads: seeds 11..15) at 20 m/s in
    2.5 ms steps (5 cm)."""
    return {c: drive(fmu, {"road_class": c, "seed": 10 + c}, [0.0025] * SAMPLES, read=QS[:2])[1][1:]
            for c in range(1, 6)}


@pytest.mark.parametrize("road_class", [1, 2, 3, 4, 5], ids=list("ABCDE"))
def test_welch_psd_of_each_class_matches_iso_8608(roads, road_class):
    dx = 20.0 * 0.0025
    gd = gd_n0(road_class)
    for track in (0, 1):
        n, psd = scipy.signal.welch(roads[road_class][:, track], fs=1.0 / dx, nperseg=4096)
        theory = gd * N0 ** 2 / (n ** 2 + NC ** 2)
        for lo, hi in BANDS:
            band = (n >= lo) & (n < hi)
            ratio = np.mean(psd[band]) / np.mean(theory[band])
            print(f"class {'ABCDE'[road_class - 1]} track {track} {lo}-{hi} cycles/m: Welch/ISO {ratio:.3f}")
            assert abs(ratio - 1) < 0.15, (road_class, track, lo, ratio)
        # Gd(n0) itself, from the bins around n0 (n^-2 slope taken out).
        near = (n > 0.07) & (n < 0.14)
        estimate = np.mean(psd[near] * (n[near] ** 2 + NC ** 2)) / N0 ** 2
        assert abs(estimate / gd - 1) < 0.15, (road_class, estimate, gd)


def test_classes_scale_the_same_road_by_two_per_class(fmu):
    # One seed, one road shape: each class is twice the elevation of the one before (4x the PSD).
    q = {c: drive(fmu, {"road_class": c, "seed": 5}, [0.0025] * 4000)[1][:, :4] for c in range(1, 9)}
    for c in range(2, 9):
        np.testing.assert_allclose(q[c], 2.0 ** (c - 1) * q[1], rtol=1e-12, atol=1e-15)


def test_tracks_are_independent_by_default_and_correlated_on_request(fmu, roads):
    corr = lambda q: np.corrcoef(q[:, 0], q[:, 1])[0, 1]
    assert abs(corr(roads[2])) < 0.15
    _, q = drive(fmu, {"seed": 5, "lr_correlation": 0.8}, [0.0025] * (SAMPLES // 2), read=QS[:2])
    assert abs(corr(q) - 0.8) < 0.1


# --- rear = front one wheelbase later -----------------------------------------------------------

def test_rear_is_the_front_delayed_by_the_wheelbase_at_constant_speed(fmu):
    # 6.5 m at 20 m/s is 0.325 s = 130 steps of 2.5 ms.
    _, q = drive(fmu, {"speed": 20.0, "seed": 3}, [0.0025] * 2000)
    delay = 130
    np.testing.assert_allclose(q[delay:, 2], q[:-delay, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(q[delay:, 3], q[:-delay, 1], rtol=0, atol=1e-12)
    assert np.std(q[:, 0]) > 1e-3 and np.max(np.abs(q[:, 0] - q[:, 1])) > 1e-3


def _split_replay(fmu, start, h, speeds, accelerations, splits):
    """Replays the speed schedule (held speeds with first-order-hold accelerations) with step j
    cut at the offsets splits[j]; returns q at each cut, in order."""
    road = Slave(fmu, start)
    read = QS + ("distance",)
    out = []
    try:
        def advance(j, done, until):
            road.set({"speed": speeds[j] + accelerations[j] * done})
            road.set_derivatives({"speed": accelerations[j]})
            road.step(until - done)

        for j in range(len(speeds)):
            done = 0.0
            for s in sorted(splits.get(j, [])):
                if s > done:
                    advance(j, done, s)
                    done = s
                out.append(road.get(read))
            advance(j, done, h)
    finally:
        road.close()
    return np.array(out)


def test_rear_is_the_front_delayed_by_the_wheelbase_at_varying_speed(fmu):
    # Speed from 8 to 28 m/s and back, linear over each 5 ms step (input derivatives: first-order
    # hold), so the delay wheelbase/speed changes all the time.
    h, n = 0.005, 1600
    t = h * np.arange(n + 1)
    v = 18.0 + 10.0 * np.sin(2 * np.pi * t / 5.0) * np.cos(2 * np.pi * t / 1.7)
    a = np.diff(v) / h
    start = {"seed": 9, "speed": v[0]}
    _, q = drive(fmu, start, [h] * n, speeds=v[:-1], accelerations=a)
    d = q[:, 4]
    np.testing.assert_allclose(d[1:] - d[:-1], v[:-1] * h + 0.5 * a * h * h, rtol=1e-9)
    # When was the front axle where the rear axle is at t_k? Solve d_j + v_j s + a_j s^2 / 2 = d_k - L.
    rear = [k for k in range(n + 1) if d[k] - WHEELBASE > d[0] + 1e-9]
    splits, order = {}, []
    for k in rear:
        target = d[k] - WHEELBASE
        j = int(np.searchsorted(d, target, side="right") - 1)
        gap = target - d[j]
        s = gap / v[j] if a[j] == 0 else (-v[j] + np.sqrt(v[j] ** 2 + 2 * a[j] * gap)) / a[j]
        splits.setdefault(j, []).append(s)
        order.append((j, s, k))
    front = _split_replay(fmu, start, h, v[:-1], a, splits)
    order.sort()
    rear_values = np.array([q[k, 2:4] for _, _, k in order])
    np.testing.assert_allclose(front[:, 4], [d[k] - WHEELBASE for _, _, k in order], rtol=0, atol=1e-9)
    np.testing.assert_allclose(rear_values, front[:, 0:2], rtol=0, atol=1e-12)
    assert len(order) > 1000 and np.ptp(WHEELBASE / v) > 0.4


# --- the communication step ---------------------------------------------------------------------

def test_the_road_is_the_same_for_steps_of_1_ms_and_2_5_ms(fmu):
    start = {"speed": 17.0, "seed": 4, "event1_kind": 1, "event1_position": 40.0, "event1_length": 0.5,
             "event1_height": 0.08}
    _, fine = drive(fmu, start, [0.001] * 5000)
    _, coarse = drive(fmu, start, [0.0025] * 2000)
    # Common points every 5 ms: 5 steps of 1 ms, 2 of 2.5 ms.
    np.testing.assert_allclose(fine[::5, :4], coarse[::2, :4], rtol=0, atol=1e-12)
    np.testing.assert_allclose(fine[::5, 4], coarse[::2, 4], rtol=1e-13)
    assert np.max(fine[:, 0]) > 0.05, "the bump was not crossed"


# --- events -------------------------------------------------------------------------------------

def raised_cosine(s, length):
    return np.where((s >= 0) & (s <= length), 0.5 * (1 - np.cos(2 * np.pi * s / length)), 0.0)


def test_events_have_their_shapes_on_their_tracks(fmu):
    events = {  # slot: (kind, position, length, height, tracks)
        1: ("bump", 20.0, 0.5, 0.08, 1),       # speed bump, left track only
        2: ("pothole", 30.0, 0.8, 0.05, 2),    # pothole, right track only
        3: ("step", 40.0, 0.5, -0.03, 0),      # a 3 cm step down, both tracks
    }
    start = {"speed": 10.0, "seed": 2}
    with_events = dict(start)
    for slot, (kind, position, length, height, tracks) in events.items():
        with_events.update({f"event{slot}_kind": KINDS[kind], f"event{slot}_position": position,
                            f"event{slot}_length": length, f"event{slot}_height": height,
                            f"event{slot}_tracks": tracks})
    steps = [0.001] * 5000                     # 1 cm per step up to 50 m
    _, plain = drive(fmu, start, steps)
    _, q = drive(fmu, with_events, steps)
    d = q[:, 4]
    np.testing.assert_array_equal(d, plain[:, 4])
    added = q[:, :4] - plain[:, :4]

    def shape(x, track):
        total = np.zeros_like(x)
        for kind, position, length, height, tracks in events.values():
            if tracks not in (0, track):
                continue
            if kind == "bump":
                total += height * raised_cosine(x - position, length)
            elif kind == "pothole":
                total -= height * raised_cosine(x - position, length)
            else:
                total += np.where(x >= position, height, 0.0)
        return total

    for wheel, (track, behind) in enumerate([(1, 0.0), (2, 0.0), (1, WHEELBASE), (2, WHEELBASE)]):
        expected = shape(d - behind, track)
        # Steps in the distance grid can fall a rounding away from an event's start: skip those.
        edge = np.zeros_like(d, bool)
        for _, position, length, _, _ in events.values():
            for x in (position, position + length):
                edge |= np.abs(d - behind - x) < 1e-9
        np.testing.assert_allclose(added[~edge, wheel], expected[~edge], rtol=0, atol=1e-12,
                                   err_msg=f"wheel q{wheel + 1}")
    # The peaks: the bump's height at its middle, the pothole's depth, the step's level after it.
    middle = np.argmin(np.abs(d - 20.25))
    assert added[middle, 0] == pytest.approx(0.08, abs=1e-6) and added[middle, 1] == 0.0
    assert np.min(added[:, 1]) == pytest.approx(-0.05, abs=1e-5) and np.min(added[:, 0]) > -0.03 - 1e-12
    assert added[-1, 0] == pytest.approx(-0.03) and added[-1, 1] == pytest.approx(-0.03)


# --- FMU state ----------------------------------------------------------------------------------

def test_fmu_state_round_trip_and_serialized_state_in_another_instance(fmu):
    start = {"speed": 25.0, "seed": 7, "road_class": 3, "event1_kind": 1, "event1_position": 30.0}
    a = Slave(fmu, start, name="a")
    b = Slave(fmu, {"seed": 99}, name="b")     # another road: the state must replace it all
    try:
        def run(slave, n):
            rows = []
            for _ in range(n):
                slave.step(0.0025)
                rows.append(slave.get(QS + ("distance",)))
            return np.array(rows)

        run(a, 400)
        saved_at = a.t
        state = a.slave.getFMUstate()
        serialized = a.slave.serializeFMUstate(state)
        first = run(a, 800)                     # over the bump at 30 m (1.2 s) and on
        a.slave.setFMUstate(state)
        a.t = saved_at
        again = run(a, 800)
        np.testing.assert_array_equal(again, first)
        a.slave.freeFMUstate(state)

        restored = b.slave.deSerializeFMUstate(serialized)
        b.slave.setFMUstate(restored)
        b.slave.freeFMUstate(restored)
        b.t = saved_at
        assert b.get(["seed"]) == [7]
        np.testing.assert_array_equal(run(b, 800), first)
        assert np.max(first[:, 0]) > 0.04
    finally:
        a.close()
        b.close()
