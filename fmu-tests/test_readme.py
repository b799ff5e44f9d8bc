"""The README's fmpy recipes, run verbatim: what a new user copies must work as printed.

Each block is taken from its README section and executed unchanged from the workspace root (its
relative FMU path is the one `cargo xtask fmu` packs), with fmpy's defaults; the test then checks
what the recipe computed. The Model Exchange block continues the Co-Simulation one, as the README
says, and must reproduce it: variants of it (another tolerance, the FMI 3.0 archive, a shorter
run) change only the text named.
"""
import contextlib
import io
import pathlib
import re

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUTPUTS = ("floor_acc_z", "cargo1_acc_z", "cargo2_acc_z", "cargo2_acc_pitch")


def readme_block(section: str) -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index(f"## {section}\n")
    end = text.find("\n## ", start + 1)
    blocks = re.findall(r"```python\n(.*?)```", text[start:end if end != -1 else None], re.S)
    assert len(blocks) == 1, f"README's section {section!r} should hold one python block, holds {len(blocks)}"
    return blocks[0]


def run(code: str, namespace: dict) -> str:
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, "README.md", "exec"), namespace)
    return printed.getvalue()


def replaced(code: str, old: str, new: str) -> str:
    assert code.count(old) == 1, f"the recipe should say {old!r} once"
    return code.replace(old, new)


@pytest.fixture(scope="module")
def co_simulation():
    """The Co-Simulation recipe's namespace and what it printed."""
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(ROOT)
        namespace: dict = {}
        printed = run(readme_block("Using the FMU from fmpy"), namespace)
    return namespace, printed


def test_the_co_simulation_recipe_runs_verbatim(co_simulation):
    namespace, printed = co_simulation
    result = namespace["result"]
    assert len(result) == 4001   # 0 … 10 s at 2.5 ms, both ends
    for name in OUTPUTS:
        assert np.all(np.isfinite(result[name])), name
    rms = float(re.search(r"upper cargo RMS: (\S+) m/s²", printed).group(1))
    # 10 mm at 1.5 Hz under a 5000 kg load: a fraction of a m/s², far from zero (a run that did
    # not move) and from a blown-up one.
    assert 0.05 < rms < 5.0, printed


def model_exchange(co_simulation, monkeypatch, code, rows=4001):
    """Runs a Model Exchange block after the Co-Simulation one (whose result is cut to `rows`,
    the Co-Simulation run of that length) and returns its worst difference to it, of the peak."""
    monkeypatch.chdir(ROOT)
    namespace = dict(co_simulation[0])
    namespace["result"] = namespace["result"][:rows]
    printed = run(code, namespace)
    me, result = namespace["me"], namespace["result"]
    assert np.array_equal(me["time"], result["time"])
    worst = max(np.max(np.abs(me[n] - result[n])) / np.max(np.abs(result[n])) for n in OUTPUTS)
    return worst, printed


def test_the_model_exchange_recipe_runs_verbatim_and_reproduces_co_simulation(co_simulation, monkeypatch):
    worst, printed = model_exchange(co_simulation, monkeypatch, readme_block("Model Exchange from fmpy"))
    assert len(re.findall(r"differs from Co-Simulation by (\S+) of its peak", printed)) == 2, printed
    assert worst < 1e-6   # measured 2.0e-8 (2026-12-24, nominals 1e-3 m and 1e-2 m/s)


# The goal: 1e-6 of each peak at rtol 1e-9 and 1e-10 on both standards (measured over the
# recipe's 10 s, 2026-12-24: 4.4e-7 and 2.0e-8 on each archive). 2 s keep the variants quick.
@pytest.mark.parametrize("archive, tolerance, bound", [
    ("fmu", "1e-9", 1e-6),
    ("fmu3", "1e-9", 1e-6),
    ("fmu3", "1e-10", 1e-6),
])
def test_the_model_exchange_recipe_holds_on_both_standards_and_tolerances(co_simulation, monkeypatch, archive, tolerance, bound):
    code = readme_block("Model Exchange from fmpy")
    code = replaced(code, "relative_tolerance=1e-10", f"relative_tolerance={tolerance}")
    code = replaced(code, "stop_time=10.0", "stop_time=2.0")
    if archive == "fmu3":
        code = replaced(code, "simulate_fmu(fmu,", 'simulate_fmu("target/fmu/fmi3/VehicleCargo.fmu",')
    worst, _ = model_exchange(co_simulation, monkeypatch, code, rows=801)
    assert worst < bound
