"""The client of the native run engine (`xtask engine serve DIR`, xtask/src/engine/).

One engine process per extracted FMU and per worker thread: it loads the FMU once, keeps one
instance (fmi2Reset between runs) and runs case after case, each written as a block of lines
ending in `run` and answered with one line of JSON (docs/sweeps.md, "The run engine"). The
stepping loop, the road (the Rust `road` crate) and the reductions (RMS, mean square, peak, the
fraction below zero, Welch PSD, band RMS, ISO 2631-1 comfort) all run natively, so a run costs
Python one write and one read whatever its length.

A case whose FMU call fails is answered with the error and the FMU's log; an engine that dies
(a crash inside the FMU) is started again for the next case, and the case that killed it raises
EngineError.
"""
from __future__ import annotations

import dataclasses
import json
import os
import pathlib
import subprocess
import tempfile
import threading
from typing import Any, Sequence

# The environment variable naming the engine program (`cargo xtask sweep`, `paper` and
# `test` set it to the release xtask they built).
ENGINE_ENV = "VEHICLECARGO_ENGINE"
INPUTS = ("q1", "q2", "q3", "q4")


class EngineError(RuntimeError):
    """The engine refused a case or a call of the FMU failed (the message says which, with the
    FMU's log)."""


@dataclasses.dataclass(frozen=True)
class Road:
    """The road crate's road under the four wheels: class A..H, seed, speed (m/s), left/right
    coherence (a correlation in [0, 1], or "isotropic": two lines 1.9 m apart on one isotropic
    surface), wheelbase (m; None: the FMU's L1 + L2); events on it, each (kind: bump, pothole,
    step or block; position, length, height in m; tracks: both, left or right), as RoadProfile's;
    and what the wheels feel: "none" (the road under a point) or "tandem-cam" (the tandem
    elliptical cam of docs/model.md, "Tyres that envelop", with its default sizes or
    "tandem-cam A B C SPACING")."""
    road_class: str
    seed: int
    speed: float
    correlation: float | str = 0.0
    wheelbase: float | None = None
    events: Sequence[tuple[str, float, float, float, str]] = ()
    enveloping: str = "none"



def event_option(text: str) -> tuple[str, float, float, float, str]:
    """A Road event from the command line's KIND:POSITION:LENGTH:HEIGHT[:TRACKS] (the engine
    checks the kind, the tracks and the ranges)."""
    kind, *rest = text.split(":")
    tracks = rest.pop() if len(rest) == 4 else "both"
    if len(rest) != 3:
        raise ValueError(f"{text!r}: an event is KIND:POSITION:LENGTH:HEIGHT[:TRACKS]")
    position, length, height = map(float, rest)
    return kind, position, length, height, tracks


def enveloping_option(text: str) -> str:
    """A Road's enveloping from the command line's none or tandem-cam[:A:B:C:SPACING]."""
    return " ".join(text.split(":"))


def _coherence_word(coherence: float | str) -> str:
    """The protocol's word for a road's coherence: "isotropic" or the correlation's repr."""
    if coherence == "isotropic":
        return "isotropic"
    if isinstance(coherence, str):
        raise ValueError(f"coherence must be a number in [0, 1] or \"isotropic\", not {coherence!r}")
    return repr(float(coherence))


@dataclasses.dataclass
class Case:
    """One run (xtask/src/engine/case.rs says what each field means)."""
    id: str
    step: float
    steps: int
    outputs: Sequence[str]
    inputs: Road | str | None = None     # a road, or a file of (steps, 4) little-endian f64
    hold: str = "zero"                   # or "linear": the inputs linear over each step (input derivatives)
    skip: int = 0
    starts: Sequence[tuple[str, str, Any]] = ()      # (kind: real|integer|boolean, name, value)
    copies: Sequence[tuple[str, str]] = ()           # (parameter, calculated parameter)
    psd: Sequence[str] = ()
    segment: int = 4096
    keep_psd: bool = False
    peaks: tuple[float, float, float] | None = None  # (lo, hi, share): the PSDs' prominent peaks
    bands: Sequence[tuple[float, float]] = ()
    comfort: Sequence[str] = ()
    write_inputs: str | None = None
    write_series: str | None = None
    spectral: bool = False               # the spectral engine: no steps, the stationary response

    def text(self) -> str:
        lines = [f"case {self.id}", f"step {float(self.step)!r}", f"steps {int(self.steps)}", f"skip {int(self.skip)}",
                 "outputs " + " ".join(self.outputs)]
        for kind, name, value in self.starts:
            lines.append(f"{kind} {name} {_word(kind, value)}")
        lines += [f"copy {name} {source}" for name, source in self.copies]
        if isinstance(self.inputs, Road):
            r = self.inputs
            wheelbase = "" if r.wheelbase is None else f" {float(r.wheelbase)!r}"
            lines.append(f"road {r.road_class} {int(r.seed)} {float(r.speed)!r} {_coherence_word(r.correlation)}{wheelbase}")
            lines += [f"event {kind} {float(p)!r} {float(l)!r} {float(z)!r} {tracks}" for kind, p, l, z, tracks in r.events]
            if r.enveloping != "none":
                lines.append(f"enveloping {r.enveloping}")
        elif self.inputs is not None:
            lines.append(f"inputs {_path_word(self.inputs)}")
        if self.hold != "zero":
            lines.append(f"hold {self.hold}")
        if self.psd:
            lines.append(f"psd {self.segment} " + " ".join(self.psd))
        if self.keep_psd:
            lines.append("keep-psd")
        if self.peaks is not None:
            lines.append("peaks " + " ".join(repr(float(v)) for v in self.peaks))
        lines += [f"band {float(lo)!r} {float(hi)!r}" for lo, hi in self.bands]
        if self.comfort:
            lines.append("comfort " + " ".join(self.comfort))
        if self.write_inputs:
            lines.append(f"write-inputs {_path_word(self.write_inputs)}")
        if self.write_series:
            lines.append(f"write-series {_path_word(self.write_series)}")
        if self.spectral:
            lines.append("spectral")
        return "\n".join(lines + ["run", ""])


def _word(kind: str, value: Any) -> str:
    if kind == "boolean":
        return "true" if value else "false"
    if kind == "integer":
        return str(int(value))
    return repr(float(value))


def _path_word(path: str | os.PathLike[str]) -> str:
    text = str(path)
    if any(c.isspace() for c in text):
        raise ValueError(f"the engine's protocol takes paths without spaces, not {text!r}")
    return text


def program() -> str:
    """The engine program: $VEHICLECARGO_ENGINE (set by the xtask tasks)."""
    path = os.environ.get(ENGINE_ENV)
    if not path:
        raise EngineError(f"${ENGINE_ENV} is not set: run through `cargo xtask sweep|paper|test`, or set it to "
                          "target/release/xtask (`cargo build --release -p xtask`)")
    return path


class Engine:
    """One `engine serve` process on the FMU extracted at `fmu_dir`."""

    def __init__(self, fmu_dir: str | os.PathLike[str], engine: str | None = None):
        self.fmu_dir = str(fmu_dir)
        self.program = engine or program()
        self.lock = threading.Lock()
        self.process: subprocess.Popen[str] | None = None
        self.stderr: Any = None

    def _start(self) -> subprocess.Popen[str]:
        if self.process is None or self.process.poll() is not None:
            self.stderr = tempfile.TemporaryFile(mode="w+")
            self.process = subprocess.Popen([self.program, "engine", "serve", self.fmu_dir], stdin=subprocess.PIPE,
                                            stdout=subprocess.PIPE, stderr=self.stderr, text=True, bufsize=1)
        return self.process

    def run(self, case: Case) -> dict[str, Any]:
        """The engine's answer to `case` (a dict: copied, initial, outputs: {name: metrics})."""
        with self.lock:
            process = self._start()
            assert process.stdin is not None and process.stdout is not None
            try:
                process.stdin.write(case.text())
                process.stdin.flush()
                line = process.stdout.readline()
            except (BrokenPipeError, OSError):
                line = ""
            if not line:
                process.wait()
                self.stderr.seek(0)
                said = self.stderr.read().strip()
                self.process = None
                raise EngineError(f"the engine ended (exit {process.returncode}) running case {case.id}"
                                  + (f": {said}" if said else ""))
        answer: dict[str, Any] = json.loads(line)
        if answer["error"] is not None:
            raise EngineError(answer["error"])
        return answer

    def close(self) -> None:
        with self.lock:
            if self.process is not None:
                assert self.process.stdin is not None
                self.process.stdin.close()
                self.process.wait(timeout=30)
                self.process = None


def read_f64(path: str | os.PathLike[str], columns: int) -> Any:
    """A file the engine wrote (`write-inputs`, `write-series`) as an (n, columns) array."""
    import numpy as np

    return np.fromfile(pathlib.Path(path), dtype="<f8").reshape(-1, columns)
