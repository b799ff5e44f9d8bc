"""The README's fmpy recipe, run verbatim: what a new user copies must work as printed.

The block is taken from README.md's "Using the FMU from fmpy" section and executed unchanged from
the workspace root (its relative FMU path is the one `cargo xtask fmu` packs), with fmpy's
defaults; the test then checks what the recipe computed.
"""
import contextlib
import io
import pathlib
import re

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent


def readme_block(section: str) -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index(f"## {section}\n")
    end = text.find("\n## ", start + 1)
    blocks = re.findall(r"```python\n(.*?)```", text[start:end if end != -1 else None], re.S)
    assert len(blocks) == 1, f"README's section {section!r} should hold one python block, holds {len(blocks)}"
    return blocks[0]


def test_fmpy_recipe_runs_verbatim(monkeypatch):
    monkeypatch.chdir(ROOT)
    code = readme_block("Using the FMU from fmpy")
    namespace: dict = {}
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, "README.md", "exec"), namespace)
    result = namespace["result"]
    assert len(result) == 4001   # 0 … 10 s at 2.5 ms, both ends
    for name in ("floor_acc_z", "cargo1_acc_z", "cargo2_acc_z", "cargo2_acc_pitch"):
        assert np.all(np.isfinite(result[name])), name
    rms = float(re.search(r"upper cargo RMS: (\S+) m/s²", printed.getvalue()).group(1))
    # 10 mm at 1.5 Hz under a 5000 kg load: a fraction of a m/s², far from zero (a run that did
    # not move) and from a blown-up one.
    assert 0.05 < rms < 5.0, printed.getvalue()
