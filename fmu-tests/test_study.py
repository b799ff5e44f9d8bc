"""The paper study (python -m studies.paper) in its quick form: what is robust about the paper's claims
for this model, asserted through the FMU. `cargo xtask paper` runs the full study and writes
docs/validation.md; the numbers quoted in comments are from there."""
import math

import numpy as np
import pytest

from studies import reference_model as rm
from studies import signals
from studies import paper as study
from studies.paper.analysis import CARGO, NINE
from studies.paper.config import QUICK
from studies.paper.fmu import OUTPUTS, Fmu


@pytest.fixture(scope="module")
def quick(fmu_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    results = study.run(QUICK, fmu_path, out, processes=2, progress=False)
    return results, out


def test_native_engine_matches_the_harness_runner(run_fmu, fmu_path):
    """The study's runs go through the native engine (studies.paper.fmu); row for row the same as
    conftest.run_fmu driving the FMU through fmpy."""
    h = 0.0025
    u = signals.mixed_road(np.arange(800) * h)
    fmu = Fmu(fmu_path)
    try:
        for start in ({}, {"rearSuspension": "leaf", "Mc": 1000.0}):
            fast = fmu.run(start, u, h)
            slow = run_fmu(start, u, h, read=OUTPUTS)
            np.testing.assert_array_equal(fast, np.column_stack([slow[o][1:] for o in OUTPUTS]))
        p10 = fmu.values({"Mc": 5000.0, "P10": "static"}, ("P10", "P10_static"))
        assert p10["P10"] == p10["P10_static"]
        assert math.isclose(p10["P10"], rm.p10_static(rm.params(Mc=5000.0)), rel_tol=1e-9)
    finally:
        fmu.close()


def test_report_is_written(quick):
    results, out = quick
    text = (out / "report.md").read_text()
    assert "| # | section | the paper says | we get | verdict |" in text
    for name in results["figures"]:
        assert (out / "figures" / name).stat().st_size > 10_000, name
    assert (out / "results.json").stat().st_size > 1000
    assert {c["verdict"] for c in results["claims"]} <= {"holds", "partly", "does not hold", "not checkable"}


def test_kair_transition_moves_lower_as_rf_grows(quick):
    kair = quick[0]["kair"]
    transitions = [kair[k]["transition_hz"] for k in ("500000", "2e+06", "8e+06")]
    assert transitions[0] > transitions[1] > transitions[2]          # 11.6, 2.9, 0.72 Hz
    for k in kair.values():
        assert k["max_rel_error"] < 1e-4                              # measured vs Eq. 7: ~1e-6
        assert k["magnitude_increasing"]
        assert math.isclose(k["fit"]["low"], 68.5e3, rel_tol=2e-3)
        assert math.isclose(k["fit"]["high"], 130.3e3, rel_tol=2e-3)


def test_air_reduces_cargo_vibration_in_vertical_and_pitch_upper_layer_most(quick):
    """E > 0 for both cargo layers in vertical and pitch, and the upper layer gains more
    (RF = 0.5e6: E from RMS 5.7 / 7.1 % vertical, 10.5 / 14.5 % pitch, lower / upper layer)."""
    e = quick[0]["E"]["air"]
    for axis in ("z", "pitch"):
        lower, upper = f"cargo1_acc_{axis}", f"cargo2_acc_{axis}"
        for source in (e["rms_exact"], {o: v["mean"] for o, v in e["rms"].items()}):
            assert source[lower] > 0 and source[upper] > 0, axis
            assert source[upper] > source[lower], axis
    # the time-domain E of two short roads agree with the infinitely long road's to within noise
    for o in NINE:
        assert abs(e["rms"][o]["mean"] - e["rms_exact"][o]) < 0.015, o


def test_more_load_moves_the_first_vertical_peak_of_the_cargo_lower(quick):
    c = quick[0]["configs"]
    sets = ("air_Mc1000_static", "air_Mc3000_static", "air_Mc5000_static")
    first = [c[s]["peaks"]["cargo2_acc_z"][0][0] for s in sets]
    assert first[0] > first[1] > first[2]                            # 9.06, 4.53, 1.21 Hz
    cushion = [max((p for p in c[s]["peaks"]["cargo2_acc_z"] if p[0] > 6), key=lambda p: p[1])[0] for s in sets]
    assert cushion[0] > cushion[1] > cushion[2]                      # 9.06, 8.42, 7.69 Hz
    # Not for the lower layer: its first vertical peak is 8.90, 4.33, 8.99 Hz. At 1000 and
    # 5000 kg its PSD has a single peak, the rear wheel hop near 9 Hz, which load does not move.
    lower = [c[s]["peaks"]["cargo1_acc_z"] for s in sets]
    assert not lower[0][0][0] > lower[1][0][0] > lower[2][0][0]
    for peaks in lower:
        assert 8.5 < max(peaks, key=lambda p: p[1])[0] < 9.5


def test_rk4_at_2_5_ms_is_within_half_a_percent_of_exact(quick):
    rk4 = quick[0]["rk4"]["0.0025"]
    for case, v in rk4.items():
        outputs = NINE if case == "road" else [o for o in NINE if not o.endswith("roll")]  # sines: no roll
        worst = max(abs(v["rk4_vs_exact"][o]) for o in outputs)
        assert worst < 0.005, (case, worst)                            # measured: ~0.002 %


def test_claim_s2_tolerances_from_1e_3_to_1e_5_change_the_rms_by_less_than_0_1_percent(quick):
    """The adaptive integrator in both modes against rtol = 1e-9 (the quick study's 20 s road)."""
    results = quick[0]
    for model in ("linear", "nonlinear"):
        changes = results["tolerance"][model]["change"]
        assert set(changes) == {"0.001", "0.0001", "1e-05"}
        for rtol, change in changes.items():
            assert max(abs(change[o]) for o in NINE) < 1e-3, (model, rtol, change)
    # the modes differ: the nonlinear one is not the linear one run again
    linear, nonlinear = (results["tolerance"][m]["rms"] for m in ("linear", "nonlinear"))
    assert any(linear[o] != nonlinear[o] for o in NINE)
    s2 = next(c for c in results["claims"] if c["id"] == "S2")
    assert s2["verdict"] == "holds", s2


def test_time_and_frequency_domain_rms_agree(quick):
    """Time-domain RMS of the FMU runs against the reference model's H(jw) times the road PSD
    (with the front/rear cross-spectrum): a few percent (statistical, two 300 s roads: ~1.4 %);
    the FMU's transfer function against H(jw): the hold of the input only (~0.1 %)."""
    for name, sol in quick[0]["solution"].items():
        for o in NINE:
            assert abs(sol["time_vs_reference"][o]) < 0.03, (name, o)
            assert abs(sol["pulse_vs_reference"][o]) < 0.005, (name, o)
        assert all(abs(sol["welch_ratio_median"][o]) < 0.05 for o in CARGO)
