"""The study's runs of the packed FMU, through the native run engine (studies/engine.py).

Each thread gets an engine process of its own (`threading.local`), so the jobs run in a thread
pool (jobs.run_all) with the FMU's work in the engine processes. The call sequence is the
engine's, that of conftest.run_fmu (and of fmpy.simulate_fmu), which test_study checks row for
row.
"""
from __future__ import annotations

import itertools
import os
import pathlib
import shutil
import tempfile
import threading
from typing import Any, Mapping, Sequence

import fmpy
import numpy as np

from ..engine import Case, Engine, Road, read_f64

OUTPUTS = ("floor_acc_z", "floor_acc_pitch", "floor_acc_roll",
           "cargo1_acc_z", "cargo1_acc_pitch", "cargo1_acc_roll",
           "cargo2_acc_z", "cargo2_acc_pitch", "cargo2_acc_roll",
           "floor_cargo_acc_z")
ENUMS = {"rearSuspension": {"air": 1, "leaf": 2}, "integrator": {"exact": 1, "rk4": 2, "adaptive": 3},
         "modelType": {"linear": 1, "nonlinear": 2}}
STATIC = "static"      # start value of P10 meaning: the FMU's P10_static for the other start values


class Fmu:
    """The FMU at `path` (a .fmu archive, extracted once, or an extracted folder)."""

    def __init__(self, path: str | os.PathLike[str]):
        path = pathlib.Path(path)
        self._owned: str | None = None
        if path.is_dir():
            self.unzipdir = str(path)
        else:
            self._owned = tempfile.mkdtemp(prefix="vehiclecargo-study-")
            fmpy.extract(str(path), self._owned)
            self.unzipdir = self._owned
        self.md = fmpy.read_model_description(self.unzipdir)
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self._local = threading.local()
        self._engines: list[Engine] = []
        self._lock = threading.Lock()
        self._files = itertools.count()
        self._scratch = tempfile.mkdtemp(prefix="vehiclecargo-study-runs-")

    def close(self) -> None:
        for engine in self._engines:
            engine.close()
        self._engines.clear()
        shutil.rmtree(self._scratch, ignore_errors=True)
        if self._owned:
            shutil.rmtree(self._owned, ignore_errors=True)
            self._owned = None

    def _engine(self) -> Engine:
        engine = getattr(self._local, "engine", None)
        if engine is None:
            engine = self._local.engine = Engine(self.unzipdir)
            with self._lock:
                self._engines.append(engine)
        return engine

    def _file(self, what: str) -> str:
        return os.path.join(self._scratch, f"{what}-{next(self._files)}.f64")

    def _starts(self, start: Mapping[str, Any]) -> tuple[list[tuple[str, str, Any]], list[tuple[str, str]]]:
        """The engine's start values and copies: P10 = 'static' copies P10_static in
        initialization mode (the calculated parameter follows the masses set before)."""
        starts: list[tuple[str, str, Any]] = []
        for name, value in start.items():
            if name == "P10" and value == STATIC:
                continue
            if self.type[name] == "Enumeration":
                starts.append(("integer", name, ENUMS[name][value] if isinstance(value, str) else int(value)))
            else:
                starts.append(("real", name, float(value)))
        copies = [("P10", "P10_static")] if start.get("P10") == STATIC else []
        return starts, copies

    def values(self, start: Mapping[str, Any], names: Sequence[str]) -> dict[str, float]:
        """Parameters (also calculated ones) by name after initialization with `start`."""
        starts, copies = self._starts(start)
        case = Case(id="values", step=0.0025, steps=0, outputs=list(names), inputs=self._table(np.zeros((1, 4))),
                    starts=starts, copies=copies)
        return dict(zip(names, self._engine().run(case)["initial"]))

    def _table(self, u: np.ndarray) -> str:
        path = self._file("inputs")
        np.ascontiguousarray(u, dtype="<f8").tofile(path)
        return path

    def run(self, start: Mapping[str, Any], u: np.ndarray, h: float, read: Sequence[str] = OUTPUTS) -> np.ndarray:
        """(N, len(read)): row k is read at t_{k+1}, after step k, over which u[k] is held; the
        run starts at static equilibrium for u[0]."""
        inputs = self._table(np.asarray(u, float).reshape(-1, 4))
        try:
            return self._series("run", start, inputs, h, len(u), read)[1]
        finally:
            os.unlink(inputs)

    def road_series(self, start: Mapping[str, Any], road: Road, h: float, steps: int,
                    read: Sequence[str] = OUTPUTS) -> np.ndarray:
        """(steps, len(read)) on the road crate's `road`, row k read after step k as in `run`."""
        return self._series("road-series", start, road, h, steps, read)[1]

    def trace(self, start: Mapping[str, Any], q: np.ndarray, h: float, read: Sequence[str]) -> np.ndarray:
        """(n + 1, len(read)): `read` at t_0 (after initialization) and after each of the n steps
        over which the road is linear from q[k] to q[k + 1] (`hold linear`), q the (n + 1, 4)
        road at t_0..t_n."""
        inputs = self._table(np.asarray(q, float).reshape(-1, 4))
        try:
            answer, rows = self._series("trace", start, inputs, h, len(q) - 1, read, hold="linear")
            return np.vstack([answer["initial"], rows])
        finally:
            os.unlink(inputs)

    def _series(self, what: str, start: Mapping[str, Any], inputs: Road | str, h: float, steps: int,
                read: Sequence[str], hold: str = "zero") -> tuple[dict[str, Any], np.ndarray]:
        """The engine's answer and every output in `read` after every step, through a file the
        engine writes."""
        starts, copies = self._starts(start)
        series = self._file("series")
        case = Case(id=what, step=h, steps=steps, outputs=list(read), inputs=inputs, hold=hold, starts=starts,
                    copies=copies, write_series=series)
        try:
            answer = self._engine().run(case)
            return answer, read_f64(series, len(read))
        finally:
            if os.path.exists(series):
                os.unlink(series)

    def road(self, start: Mapping[str, Any], road: Road, h: float, steps: int, skip: int,
             segment: int) -> dict[str, Any]:
        """One run on the road crate's `road`: per output (OUTPUTS) the mean square and the Welch
        PSD (`segment` samples a segment) after `skip` steps, computed by the engine."""
        starts, copies = self._starts(start)
        case = Case(id="road", step=h, steps=steps, outputs=list(OUTPUTS), inputs=road, skip=skip, starts=starts,
                    copies=copies, psd=list(OUTPUTS), segment=segment, keep_psd=True)
        got = self._engine().run(case)["outputs"]
        return {"ms": np.array([got[o]["ms"] for o in OUTPUTS]),
                "welch_f": np.asarray(got[OUTPUTS[0]]["psd"]["frequency_hz"]),
                "welch": np.column_stack([got[o]["psd"]["density"] for o in OUTPUTS])}

    def road_inputs(self, road: Road, h: float, steps: int) -> np.ndarray:
        """(steps, 4): the road crate's `road` as the engine holds it over each step."""
        path = self._file("road")
        case = Case(id="road-inputs", step=h, steps=steps, outputs=[OUTPUTS[0]], inputs=road, write_inputs=path)
        try:
            self._engine().run(case)
            return read_f64(path, 4)
        finally:
            if os.path.exists(path):
                os.unlink(path)
