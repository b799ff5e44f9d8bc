"""The robust findings of the lift-off study (studies/liftoff.py, docs/liftoff.md), on 10 s runs
instead of 60 s: a light load lifts off far more than a heavy one, a rougher road more than a
smoother one, the upper layer at least as much as the lower one; the reduction of the engine's
series to shares, spells and first times; a run the FMU refuses is a row of the table, not a crash.
"""
import numpy as np
import pytest

from studies import liftoff as lo
from studies.paper.fmu import Fmu

SHORT = dict(duration=10.0)
KEYS = [("C", 20.0, 1000.0), ("C", 20.0, 5000.0), ("B", 20.0, 1000.0), ("D", 20.0, 1000.0), ("H", 30.0, 1000.0)]


@pytest.fixture(scope="module")
def results(fmu_path):
    fmu = Fmu(fmu_path)
    try:
        return lo.study(fmu, KEYS, threads=2, progress=False, **SHORT)
    finally:
        fmu.close()


def test_a_light_load_and_a_rough_road_lift_the_cargo_off_more(results):
    light, heavy = results[("C", 20.0, 1000.0)], results[("C", 20.0, 5000.0)]
    assert light["upper"].share > 0.3 and light["upper"].share > 5 * heavy["upper"].share, (light, heavy)
    assert light["lower"].share > 5 * heavy["lower"].share + 0.05, (light, heavy)
    shares = [results[(c, 20.0, 1000.0)]["upper"].share for c in ("B", "C", "D")]      # 12, 53, 89 % over 60 s
    assert shares[0] < shares[1] < shares[2] and shares[0] > 0, shares
    assert results[("C", 20.0, 1000.0)]["wheel"].share > 0.05


def test_the_upper_layer_is_off_at_least_as_long_as_the_lower_one_and_spells_are_consistent(results):
    duration = SHORT["duration"]
    for key, r in results.items():
        if isinstance(r, str):
            continue
        assert r["upper"].share >= r["lower"].share, (key, r)
        for what, s in r.items():
            assert 0 <= s.share <= 1 and s.longest <= s.share * duration + 1e-9, (key, what, s)
            if s.first is None:
                assert s.share == 0 and s.longest == 0, (key, what, s)
            if s.share > 0:
                assert s.first is not None and 0 < s.first <= lo.WARMUP + duration, (key, what, s)


def test_a_run_the_fmu_refuses_is_reported_with_its_message(results):
    refused = results[("H", 30.0, 1000.0)]
    # Class H throws a rear wheel past its rebound limit until the air spring has no area left:
    # the end stops bound the travel, but not that far, and the step is refused saying so.
    assert isinstance(refused, str) and "fmi2DoStep" in refused and "air spring" in refused, refused
    text = lo.document(results, 1.0)
    assert "| H | 30 m/s | 1000 kg | refused: fmi2DoStep" in text
    assert "runs were refused by the FMU" in text


def test_spells_count_shares_and_spells_after_the_warm_up_and_the_first_time_from_the_start():
    h = 0.5
    flags = np.array([0, 1, 0, 1, 1, 0, 1, 1, 1, 0], bool)
    s = lo.spells(flags, skip=2, h=h)
    assert s == lo.Spells(share=5 / 8, longest=3 * h, first=2 * h)
    assert lo.spells(np.zeros(6, bool), skip=2, h=h) == lo.Spells(0.0, 0.0, None)
    assert lo.spells(np.ones(4, bool), skip=1, h=h) == lo.Spells(1.0, 3 * h, h)
    # off only in the warm-up: no share after it, but it did lift off
    assert lo.spells(np.array([1, 0, 0, 0], bool), skip=1, h=h) == lo.Spells(0.0, 0.0, h)
