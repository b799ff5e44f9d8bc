"""The lift-off study: on which road, at which speed and with which load does each cargo layer
first leave its cushion (a corner, an edge or the whole layer), and for how long, and when does
a wheel leave the road? VehicleCargo in its nonlinear mode (modelType = nonlinear, integrator =
adaptive) on the road crate's ISO 8608 roads, run by the native run engine (studies/engine.py).
`cargo xtask liftoff` runs it (`python -m studies.liftoff --docs docs`, from the workspace root)
and writes docs/liftoff.md; fmu-tests/test_liftoff_study.py checks its robust findings.

Each run has the engine write its outputs step by step (`write-series`), reduced here, rather
than being a sweep (sweeps/) with the `lift_off` metric: that metric is the share of the time a
margin is below zero, and the table also needs the longest spell, the first lift-off and whether
any wheel is in the air (a total load, an output plus a calculated parameter, at zero).
"""
from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import os
import pathlib
import sys
import time
from typing import Any, Mapping, Sequence, Union

import numpy as np

from .engine import EngineError, Road, enveloping_option, event_option, program
from .paper.fmu import STATIC, Fmu

ROOT = pathlib.Path(__file__).resolve().parent.parent
H = 0.0025              # s: communication step
DURATION = 60.0         # s of road per run, after the warm-up
WARMUP = 2.0            # s simulated first and left out
SEED = 1
CLASSES = ("B", "C", "D")
SPEEDS = (10.0, 20.0, 30.0)
LOADS = (1000.0, 3000.0, 5000.0)
LAYERS = ("lower", "upper")     # cushion1 under the lower layer, cushion2 under the upper one
CORNERS = ("fl", "fr", "rl", "rr")
READ = ("cushion1_margin", "cushion2_margin") + tuple(f"wheel_load_{c}" for c in CORNERS)
STATIC_LOADS = tuple(f"static_wheel_load_{c}" for c in CORNERS)


@dataclasses.dataclass(frozen=True)
class Spells:
    """Where a condition held: its share of the time and its longest spell (s) after the
    warm-up, and when it first began (s from the start of the run, warm-up included; None:
    never)."""
    share: float
    longest: float
    first: float | None


Key = tuple[str, float, float]                   # road class, speed (m/s), cargo mass (kg)
Outcome = Union[dict[str, Spells], str]          # per "lower", "upper", "wheel"; or the refusal


def start(load: float) -> dict[str, Any]:
    """The truck at its design height (P10 = P10_static) with `load` kg of cargo, nonlinear."""
    return {"modelType": "nonlinear", "integrator": "adaptive", "Mc": load, "P10": STATIC}


def spells(flags: np.ndarray, skip: int, h: float = H) -> Spells:
    """`flags[k]`: the condition after step k (at t_k+1); the first `skip` steps are the warm-up."""
    flags = np.asarray(flags, bool)
    hits = np.flatnonzero(flags)
    first = float(hits[0] + 1) * h if len(hits) else None
    edges = np.diff(np.concatenate(([0], flags[skip:].astype(np.int8), [0])))
    lengths = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
    return Spells(float(np.mean(flags[skip:])), float(lengths.max() * h) if len(lengths) else 0.0, first)


def case(fmu: Fmu, road_class: str, speed: float, load: float, duration: float = DURATION,
         warmup: float = WARMUP, seed: int = SEED, events: Sequence[tuple] = (),
         enveloping: str = "none") -> dict[str, Spells]:
    """One run: when each cushion has a corner off (margin below zero) and a wheel carries no
    load (its total load at zero); left and right tracks independent, the rear wheels one
    wheelbase (the FMU's L1 + L2) behind the front ones; `events` on the road and the tyres'
    `enveloping` as studies.engine.Road takes them."""
    steps, skip = round((warmup + duration) / H), round(warmup / H)
    road = Road(road_class, seed, speed, events=tuple(events), enveloping=enveloping)
    y = fmu.road_series(start(load), road, H, steps, READ)
    static = fmu.values(start(load), STATIC_LOADS)
    out = {layer: spells(y[:, k] < 0, skip) for k, layer in enumerate(LAYERS)}
    total = y[:, 2:6] + np.array([static[name] for name in STATIC_LOADS])
    out["wheel"] = spells((total <= 0).any(axis=1), skip)
    return out


def attempt(fmu: Fmu, key: Key, **options: Any) -> Outcome:
    """`case`, or the FMU's refusal: beyond the gas laws' validity (no bump stops) it stops the
    run with fmi2Error, which the table shows."""
    try:
        return case(fmu, *key, **options)
    except EngineError as error:
        return str(error)


def study(fmu: Fmu, keys: Sequence[Key], threads: int | None = None, progress: bool = True,
          **options: Any) -> dict[Key, Outcome]:
    """Every case of `keys`, on `threads` engine processes (default: every core)."""
    program()       # no engine at all is an error, not a refused case
    results: dict[Key, Outcome] = {}
    with concurrent.futures.ThreadPoolExecutor(threads or os.cpu_count() or 1) as pool:
        futures = {pool.submit(attempt, fmu, key, **options): key for key in keys}
        for future in concurrent.futures.as_completed(futures):
            key = futures[future]
            results[key] = future.result()
            if progress:
                print("liftoff:", *key, results[key], file=sys.stderr, flush=True)
    return {key: results[key] for key in keys}


def table(results: Mapping[Key, Outcome]) -> list[str]:
    pct = lambda x: f"{100 * x:.2f} %" if x else "0"
    ms = lambda x: f"{1e3 * x:.0f} ms" if x else "–"
    lines = ["| road | speed | cargo | lower layer off | longest | upper layer off | longest | first upper lift-off "
             "| a wheel off |", "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for (road_class, speed, load), r in results.items():
        row = f"| {road_class} | {speed:g} m/s | {load:g} kg |"
        if isinstance(r, str):
            lines.append(f"{row} refused: {r[:120]} | | | | | |")
            continue
        first = r["upper"].first
        lines.append(f"{row} {pct(r['lower'].share)} | {ms(r['lower'].longest)} | {pct(r['upper'].share)} | "
                     f"{ms(r['upper'].longest)} | {'never' if first is None else f'{first:.1f} s'} | "
                     f"{pct(r['wheel'].share)} |")
    return lines


def findings(results: Mapping[Key, Outcome]) -> list[str]:
    """The statements the table supports (test_liftoff_study.py checks the robust ones)."""
    ran = {k: r for k, r in results.items() if not isinstance(r, str)}
    lines = []
    lifted = [k for k, r in ran.items() if r["upper"].share > 0]
    if lifted:
        mild = min(lifted, key=lambda k: (CLASSES.index(k[0]), k[1], -k[2]))
        lines.append(f"- The upper layer first leaves its cushion on class {mild[0]} at {mild[1]:g} m/s "
                     f"with {mild[2]:g} kg of cargo (the mildest road and lowest speed in the table where it does).")
    else:
        lines.append("- The upper layer never leaves its cushion in these cases.")
    share = lambda load: np.mean([r["upper"].share for k, r in ran.items() if k[2] == load] or [np.nan])
    lines.append(f"- Averaged over roads and speeds the upper layer is off {100 * share(LOADS[0]):.2f} % of the time "
                 f"with {LOADS[0]:g} kg and {100 * share(LOADS[-1]):.2f} % with {LOADS[-1]:g} kg.")
    above = sum(r["upper"].share >= r["lower"].share for r in ran.values())
    lines.append(f"- The upper layer is off at least as long as the lower one in {above} of the {len(ran)} runs.")
    refused = len(results) - len(ran)
    if refused:
        lines.append(f"- {refused} runs were refused by the FMU (beyond the gas laws' range: the message is in the "
                     "table).")
    return lines


def document(results: Mapping[Key, Outcome], seconds: float, surface: str = "") -> str:
    """The page; `surface` says what lies on the roads besides their profile (events, tyres)."""
    lines = ["# Lift-off: when the cargo leaves its cushion", "",
             f"Generated by `cargo xtask liftoff` (studies/liftoff.py, {len(results)} runs on the native run engine, "
             f"about {seconds:.0f} s) from the packed FMU; do not edit by hand.", "",
             "VehicleCargo in its nonlinear mode (`modelType = nonlinear`, `integrator = adaptive`, rtol = 1e-6; "
             "docs/model.md, \"Large motion\") on the road crate's ISO 8608 roads (the road of `cargo xtask "
             f"simulate` and RoadProfile: class B, C, D geometric means, seed {SEED}, left and right tracks "
             f"independent, rear wheels one wheelbase behind), {DURATION:g} s after {WARMUP:g} s, "
             f"{H * 1e3:g} ms communication steps, `P10 = P10_static` for each load (the truck at its design "
             "height). A cushion is *off* while its margin (the least total compression over its four footprint "
             "corners) is below zero: a corner, an edge or the whole layer has left it. A wheel is *off* while "
             "its total load (`wheel_load_*` + `static_wheel_load_*`) is zero. The shares and the longest spells "
             "are of the time after the warm-up; \"first upper lift-off\" is the time from the start of the run "
             "(the truck starts at rest, at equilibrium on the road under it).", "",
             *([surface, ""] if surface else []),
             "The gas warms up over a run in this mode (docs/model.md): over a minute on the rougher roads "
             "the rear rises by millimetres, which changes the margins slowly; the table is for a truck "
             "started at its design height.", ""]
    lines += table(results)
    lines += ["", "Findings, read off the table:", ""]
    lines += findings(results)
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m studies.liftoff", description=__doc__.split("\n\n")[0])
    parser.add_argument("--docs", default=str(ROOT / "docs"), help="where liftoff.md goes")
    parser.add_argument("--fmu", default=os.environ.get("VEHICLECARGO_FMU", str(ROOT / "target" / "fmu"
                                                                                 / "VehicleCargo.fmu")))
    parser.add_argument("--jobs", type=int, default=None, help="engine processes (default: every core)")
    parser.add_argument("--event", action="append", default=[], type=event_option,
                        metavar="KIND:POSITION:LENGTH:HEIGHT[:TRACKS]",
                        help="an event on every road (repeatable), as RoadProfile's: bump, pothole, step or block")
    parser.add_argument("--enveloping", default="none", type=enveloping_option,
                        help="none (the road under a point of each wheel) or tandem-cam[:A:B:C:SPACING]")
    args = parser.parse_args(argv)
    began = time.perf_counter()
    fmu = Fmu(args.fmu)
    try:
        keys = [(c, s, m) for c in CLASSES for s in SPEEDS for m in LOADS]
        results = study(fmu, keys, args.jobs, events=args.event, enveloping=args.enveloping)
    finally:
        fmu.close()
    events = "; ".join(f"{k} at {p:g} m, {l:g} m long, {z:g} m high, {t} tracks" for k, p, l, z, t in args.event)
    surface = " ".join(([f"Events on every road: {events}."] if events else [])
                       + ([f"Tyres: `{args.enveloping}` (docs/model.md, \"Tyres that envelop\")."]
                          if args.enveloping != "none" else []))
    text = document(results, time.perf_counter() - began, surface)
    path = pathlib.Path(args.docs) / "liftoff.md"
    path.write_text(text)
    print(text)
    print(f"wrote {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
