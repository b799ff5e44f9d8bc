"""Start values set before initialization take effect (a common fault of third-party FMUs)."""
import numpy as np
import pytest

from studies import reference_model as rm
from studies import signals

H = 0.0025
T = np.arange(400) * H          # 1 s of road


def responses(run_fmu, **start):
    out = run_fmu(start, signals.mixed_road(T), H, read=rm.OUTPUT_NAMES)
    return np.array([out[n] for n in rm.OUTPUT_NAMES])


def relative_change(a, b):
    return np.max(np.abs(a - b), axis=1) / np.max(np.abs(a), axis=1)


@pytest.mark.parametrize("change", [dict(rearSuspension="leaf"), dict(RF=8e6)])
def test_start_value_changes_every_output(run_fmu, change):
    base = responses(run_fmu)
    changed = responses(run_fmu, **change)
    assert np.all(relative_change(base, changed) > 1e-3)


@pytest.mark.parametrize("Mc, expected", [(1000, 0.373e6), (3000, 0.568e6), (5000, 0.762e6)])
def test_cargo_mass_sets_calculated_parameters(run_fmu, Mc, expected):
    out = run_fmu(dict(Mc=Mc), np.zeros((1, 4)), H, read=("P10_static", "Ic_pitch", "Ic_roll"))
    assert out["P10_static"][0] == pytest.approx(expected, rel=1e-2)      # Table 4 via docs/model.md
    p = rm.params(Mc=Mc)
    assert out["P10_static"][0] == pytest.approx(rm.p10_static(p), rel=1e-12)
    assert (out["Ic_pitch"][0], out["Ic_roll"][0]) == pytest.approx(rm.cargo_inertia(p), rel=1e-12)


def test_geometry_enters_p10_static(run_fmu):
    start = dict(L9=1.0, Mb=4000.0, Ms=200.0, L6=0.5, A0=0.02, PA=0.101325e6)
    out = run_fmu(start, np.zeros((1, 4)), H, read=("P10_static",))
    assert out["P10_static"][0] == pytest.approx(rm.p10_static(rm.params(**start)), rel=1e-12)
