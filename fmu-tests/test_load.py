"""The load through fmpy: a P10 that does not carry it is a warning at initialization, the
levelling valve runs the springs at P10_static, and cargo_split moves mass between the layers;
the last two against the independent reference model."""
import numpy as np
import pytest

from studies import reference_model as rm
from studies import signals
from test_cross_check import assert_within, peak_errors, reference
from test_hardening import fmu  # noqa: F401 (fixture)

H = 0.0025
WARNING = 1


def initialize(fmu, start):
    """An instance with logging on, `start` set, initialized: (its warnings, the exit's status,
    P10_used, P10_static)."""
    handle = fmu("load")
    handle.set_values(start)
    handle.enter_initialization()
    status = handle.exit_initialization()
    p10_used, p10_static = handle.get_real(handle.refs(["P10_used", "P10_static"]))
    warnings = [m for s, _, m in handle.log if s == WARNING]
    return warnings, status, p10_used, p10_static


def test_default_truck_initializes_silently(fmu):
    warnings, status, p10_used, _ = initialize(fmu, {})
    assert (warnings, status, p10_used) == ([], 0, 0.57e6)


def test_a_heavier_load_on_the_default_p10_is_a_warning(fmu):
    warnings, status, p10_used, p10_static = initialize(fmu, dict(Mc=5000.0))
    assert status == WARNING, "fmpy passes fmi2Warning on, it does not raise"
    assert len(warnings) == 1, warnings
    mismatch = 100 * (0.57e6 - p10_static) / p10_static
    assert f"P10 = 570000 Pa is {abs(mismatch):.1f} % below P10_static = {p10_static:.0f} Pa" in warnings[0]
    assert p10_static == pytest.approx(rm.p10_static(rm.params(Mc=5000.0)), rel=1e-12)
    assert p10_used == 0.57e6


@pytest.mark.parametrize("split", [0.5, 0.7])
def test_levelling_and_the_split_match_the_reference(run_fmu, split):
    start = dict(Mc=5000.0, cargo_split=split, levelling="on")
    u = signals.mixed_road(np.arange(800) * H)
    fmu = run_fmu(start, u, H, read=rm.OUTPUT_NAMES + rm.PRESSURE_NAMES + ("P10_used", "P10_static"))
    assert np.all(fmu["P10_used"] == fmu["P10_static"])
    p10 = rm.p10_static(rm.params(**start))
    assert fmu["P10_used"][0] == pytest.approx(p10, rel=1e-12)
    ref, _ = reference(start, u, H)
    assert_within(peak_errors(fmu, ref, rm.OUTPUT_NAMES + rm.PRESSURE_NAMES, P10=p10), 1e-7,
                  f"levelling, split {split}")


def test_levelling_is_p10_set_to_p10_static(run_fmu):
    u = signals.mixed_road(np.arange(400) * H)
    levelled = run_fmu(dict(Mc=5000.0, levelling="on"), u, H, read=rm.OUTPUT_NAMES + ("P10_static",))
    by_hand = run_fmu(dict(Mc=5000.0, P10=levelled["P10_static"][0]), u, H, read=rm.OUTPUT_NAMES)
    unlevelled = run_fmu(dict(Mc=5000.0), u, H, read=rm.OUTPUT_NAMES)
    for name in rm.OUTPUT_NAMES:
        assert np.array_equal(levelled[name], by_hand[name]), name
    assert not np.array_equal(levelled["cargo2_acc_z"], unlevelled["cargo2_acc_z"])
