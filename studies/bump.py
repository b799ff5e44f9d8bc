"""The speed-bump study: peak, RMS and VDV of the cargo accelerations while VehicleCargo crosses a
bump at 10, 20 and 30 km/h with air and with leaf rear suspension. `cargo xtask bump` runs it
(`python -m studies.bump --docs docs`, from the workspace root) and writes docs/bump.md and
docs/figures/bump_time_series.png; test_bump_study.py checks its robust findings.

The system is the one of road_truck.ssp: RoadProfile's q1..q4 drive VehicleCargo (both FMUs as
packed, with the SSP's parameter sets). The native run engine (studies/engine.py, `xtask engine
serve`) runs RoadProfile alone with the bump on its road (road_system.road_alone), then starts
the truck at equilibrium on the road under it and steps it with that road sampled at each
communication point and linear in between (`hold linear`: fmi2SetRealInputDerivatives,
VehicleCargo's first-order hold), so a bump crossed in 60 ms is resolved by 1 ms steps, not held
as a staircase.

The bump lies across both wheel tracks on an otherwise random road; the model is linear and the
road adds the bump to the profile, so the response to the bump alone is exactly the run with the
bump minus the run without it (same seed): that is what the study reports, free of the random
road's own vibration. The same crossings in the nonlinear mode (modelType = nonlinear, integrator
= adaptive: tyres and cushions push only, the gas laws of the air springs) stand beside them,
with the air suspension: what the truck does when its wheels and cargo may leave contact.
"""
import argparse
import atexit
import functools
import pathlib
import sys
import time
from typing import Any

import numpy as np

from . import road_system as rs
from .paper.fmu import Fmu

G = 9.81
KMH = 1 / 3.6
SPEEDS_KMH = (10.0, 20.0, 30.0)
SUSPENSIONS = {"air": 1, "leaf": 2}
# Raised cosines across the full width (RoadProfile's bump). Typical sizes: a parking-lot speed
# bump is 7.5-15 cm high and 0.3-0.9 m long; a road hump for 25-30 km/h streets is 7.5-10 cm high
# and about 3.7 m (12 ft) long.
BUMPS: dict[str, dict[str, Any]] = {
    "hump": dict(height=0.075, length=3.7, title="road hump, 7.5 cm high, 3.7 m long"),
    "bump": dict(height=0.075, length=0.5, title="speed bump, 7.5 cm high, 0.5 m long"),
}
# A bump's "kind" is the road's event kind (bump, the raised cosine, unless it says otherwise;
# block, with vertical edges: RoadProfile's event kinds 1 and 4) and its "enveloping" the tyres'
# (none, point tyres, unless it says otherwise; tandem-cam, the tandem elliptical cam of
# docs/model.md "Tyres that envelop"). With the cam the road's response to the bump alone is no
# longer exact superposition: the cam envelops the bump and the roughness together.
EVENT_KIND, ENVELOPING = "bump", "none"
# RoadProfile's items of those words: its event1_kind and its enveloping.
KINDS = {"bump": 1, "block": 4}
ENVELOPINGS = {"none": 1, "tandem-cam": 2}
# The block the study crosses unless told otherwise (HEIGHT:LENGTH, m), with point tyres and with
# the cam: where the tyre's enveloping matters most.
DEFAULT_BLOCK = "0.12:0.3"


def blocks(text: str) -> dict[str, dict[str, Any]]:
    """A block of `text` = HEIGHT:LENGTH (m) with vertical edges, as crossed with point tyres and
    with the tandem elliptical cam."""
    height, length = map(float, text.split(":"))
    title = f"block, {100 * height:g} cm high, {length:g} m long, vertical edges"
    return {f"block {text}": dict(kind="block", height=height, length=length, title=title + ", point tyres"),
            f"block {text} cam": dict(kind="block", height=height, length=length, enveloping="tandem-cam",
                                      title=title + ", tyres enveloping it (tandem cam)")}


DEFAULT_BLOCK_TITLES = [spec["title"] for spec in blocks(DEFAULT_BLOCK).values()]
POSITION = 5.0          # m: where the bump starts, ahead of the front axle's start
AFTER = 4.0             # s simulated after the rear wheels leave the bump
WINDOW = 5.0            # s: RMS window, from 0.5 s before the front wheels reach the bump
H = 0.001               # s communication step
SIGNALS = ("cargo2_acc_z", "cargo1_acc_z", "floor_cargo_acc_z", "floor_acc_z", "cargo2_acc_pitch",
           "cargo1_acc_pitch")
LOCALS = ("wheel_fl_z", "wheel_rl_z")
# What the nonlinear mode adds: the contacts.
CONTACTS = ("cushion1_margin", "cushion2_margin", "wheel_load_fl", "wheel_load_fr", "wheel_load_rl", "wheel_load_rr",
            "static_wheel_load_fl", "static_wheel_load_fr", "static_wheel_load_rl", "static_wheel_load_rr")
NONLINEAR = {"VehicleCargo.modelType": 2, "VehicleCargo.integrator": 3}
@functools.cache
def truck(path: str) -> Fmu:
    """The packed VehicleCargo at `path`, extracted once, on one engine per thread."""
    fmu = Fmu(path)
    atexit.register(fmu.close)
    return fmu


def crossing(ssp, speed_kmh, suspension, bump, h=H, with_bump=True, nonlinear=False):
    """One run over the bump (or, with_bump=False, the same road without it): {"t", signal:
    values at t_0..t_n, "q1", "q3"}; with nonlinear, in the nonlinear mode and with CONTACTS."""
    v = speed_kmh * KMH
    wheelbase = rs.typed(*rs.bindings(ssp)["RoadProfile"]["wheelbase"])
    duration = (POSITION + bump["length"] + wheelbase) / v + AFTER
    n = int(np.ceil(duration / h))
    road = {"RoadProfile.speed": float(v), "RoadProfile.enveloping": ENVELOPINGS[bump.get("enveloping", ENVELOPING)]}
    if with_bump:
        road.update({"RoadProfile.event1_kind": KINDS[bump.get("kind", EVENT_KIND)], "RoadProfile.event1_position": POSITION,
                     "RoadProfile.event1_length": bump["length"], "RoadProfile.event1_height": bump["height"],
                     "RoadProfile.event1_tracks": 0})
    q = rs.road_alone(ssp, n, h, overrides=road)
    mode = {"VehicleCargo.rearSuspension": suspension, **(NONLINEAR if nonlinear else {})}
    names = SIGNALS + LOCALS + (CONTACTS if nonlinear else ())
    data = truck(rs.vehicle_cargo_fmu()).trace(rs.starts(ssp, "VehicleCargo", mode), q, h, names)
    out: dict[str, Any] = {name: data[:, i] for i, name in enumerate(names)}
    out.update(t=h * np.arange(n + 1), q1=q[:, 0], q3=q[:, 2], v=v, wheelbase=wheelbase)
    return out


PARAMS = ("Mb", "Ms", "Mc", "Mfl", "Mrl", "L1", "L2", "L6", "L9", "Ktfl", "Ktrl", "Ctfl", "Ctrl")


def static_tyre_loads(p):
    """Static load on one front and one rear tyre, N (docs/model.md's static rear load, split in two)."""
    sprung = p["Mb"] + p["Ms"] + p["Mc"]
    rear = G * (p["Mb"] * p["L1"] + p["Ms"] * (p["L1"] - p["L6"]) + p["Mc"] * (p["L1"] + p["L9"])) / (p["L1"] + p["L2"])
    front = G * sprung - rear
    return front / 2 + G * p["Mfl"], rear / 2 + G * p["Mrl"]


def response(ssp, speed_kmh, suspension, bump, h=H):
    """The response to the bump alone (superposition) and its metrics."""
    a = crossing(ssp, speed_kmh, suspension, bump, h)
    b = crossing(ssp, speed_kmh, suspension, bump, h, with_bump=False)
    t, v = a["t"], a["v"]
    hit = POSITION / v                                   # front wheels reach the bump
    rear_hit = (POSITION + a["wheelbase"]) / v
    alone = {name: a[name] - b[name] for name in SIGNALS}
    window = (t >= hit - 0.5) & (t < hit - 0.5 + WINDOW)
    metrics: dict[str, Any] = {}
    for name in SIGNALS:
        x = alone[name]
        metrics[name] = dict(peak=float(np.max(np.abs(x))), rms=float(np.sqrt(np.mean(x[window] ** 2))),
                             vdv=float(np.sum(x ** 4 * h) ** 0.25), min=float(np.min(x)))
    # Where the linear model holds: it has neither wheel lift-off nor cargo separation. A wheel
    # leaves the road once the bump unloads its tyre by more than the static load (tyre force
    # change Kt * (dq - dz_wheel); the tyres have no damping by default, Ctfl = Ctrl = 0); an
    # unsecured cargo layer leaves its cushion once its downward acceleration exceeds g. Both scale
    # with the bump's height, so `valid_height` is the highest bump of this shape the model covers.
    mode = {"VehicleCargo.rearSuspension": suspension}
    p = truck(rs.vehicle_cargo_fmu()).values(rs.starts(ssp, "VehicleCargo", mode), PARAMS)
    front, rear = static_tyre_loads(p)
    unload_front = -np.min(p["Ktfl"] * ((a["q1"] - b["q1"]) - (a["wheel_fl_z"] - b["wheel_fl_z"]))) / front
    unload_rear = -np.min(p["Ktrl"] * ((a["q3"] - b["q3"]) - (a["wheel_rl_z"] - b["wheel_rl_z"]))) / rear
    metrics["tyre_unload"] = float(max(unload_front, unload_rear, 0.0))
    metrics["layer_lift"] = float(max(-np.min(alone["cargo1_acc_z"]), -np.min(alone["cargo2_acc_z"]), 0.0) / G)
    worst = max(metrics["tyre_unload"], metrics["layer_lift"])
    metrics["valid_height"] = float(bump["height"] / worst) if worst > 0 else float("inf")
    assert p["Ctfl"] == 0 and p["Ctrl"] == 0, "the tyre load check assumes undamped tyres (the defaults)"
    return dict(t=t - hit, rear=rear_hit - hit, alone=alone, metrics=metrics)


def nonlinear_response(ssp, speed_kmh, bump, h=H):
    """The air-suspended truck over the bump in the nonlinear mode: the upper layer's largest
    rise and fall of acceleration caused by the bump (the run less the run without the bump, no
    longer an exact superposition), its least acceleration (at least −g: nothing pulls it down
    faster), how long each cushion has a corner off and a wheel is in the air."""
    a = crossing(ssp, speed_kmh, SUSPENSIONS["air"], bump, h, nonlinear=True)
    b = crossing(ssp, speed_kmh, SUSPENSIONS["air"], bump, h, with_bump=False, nonlinear=True)
    c2 = a["cargo2_acc_z"] - b["cargo2_acc_z"]
    wheels = lambda run: np.stack([run[f"wheel_load_{c}"] + run[f"static_wheel_load_{c}"]
                                   for c in ("fl", "fr", "rl", "rr")])
    added = lambda off: float(np.sum(off(a)) * h - np.sum(off(b)) * h)      # s the bump adds
    return dict(peak=float(np.max(np.abs(c2))), least=float(np.min(a["cargo2_acc_z"])),
                lower_off=added(lambda run: run["cushion1_margin"] < 0),
                upper_off=added(lambda run: run["cushion2_margin"] < 0),
                wheel_off=added(lambda run: (wheels(run) <= 0).any(axis=0)),
                least_wheel=float(wheels(a).min()))


def both_modes(results, nonlinear, bump, speeds=SPEEDS_KMH):
    lines = ["| speed | upper cargo peak, linear | nonlinear | least upper cargo acceleration, linear | nonlinear | "
             "upper cushion off | lower cushion off | a wheel in the air | least total wheel load |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for s in speeds:
        lin, non = results[(bump, s, "air")], nonlinear[(bump, s)]
        least_linear = lin["metrics"]["cargo2_acc_z"]["min"]
        lines.append(f"| {s:g} km/h | {lin['metrics']['cargo2_acc_z']['peak']:.2f} | {non['peak']:.2f} | "
                     f"{least_linear:.2f} ({-least_linear / G:.2f} g down) | {non['least']:.2f} | "
                     f"{1e3 * non['upper_off']:.0f} ms | {1e3 * non['lower_off']:.0f} ms | "
                     f"{1e3 * non['wheel_off']:.0f} ms | {non['least_wheel']:.0f} N |")
    return "\n".join(lines)


def contact(results, nonlinear):
    """What the two modes say about contact, from the numbers: the linear model's least
    upper-cargo acceleration (bump alone) against −g, the nonlinear one's (absolute) and its least
    total wheel load."""
    faster = [k for k in nonlinear if results[(*k, "air")]["metrics"]["cargo2_acc_z"]["min"] < -G]
    never = all(n["least"] >= -G * (1 + 1e-6) for n in nonlinear.values())
    least_wheel = min(n["least_wheel"] for n in nonlinear.values())
    return (f"In {len(faster)} of these {len(nonlinear)} crossings the linear model pulls the upper layer down faster "
            f"than gravity; the nonlinear one {'never does' if never else 'does too (see the tables)'} "
            f"(least {min(n['least'] for n in nonlinear.values()):.2f} m/s²), and its least total wheel load is "
            f"{least_wheel:.0f} N{' (none goes below zero)' if least_wheel >= 0 else ': below zero'}.\n")


def study(ssp, h=H, bumps=BUMPS, speeds=SPEEDS_KMH):
    return {(b, s, susp): response(ssp, s, code, bumps[b], h)
            for b in bumps for s in speeds for susp, code in SUSPENSIONS.items()}


def figure(results, path, bumps=BUMPS, speeds=SPEEDS_KMH):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(speeds), len(bumps), figsize=(11, 8.5), sharex="col", squeeze=False)
    for col, b in enumerate(bumps):
        for row, s in enumerate(speeds):
            ax = axes[row][col]
            for susp, style in (("leaf", dict(color="tab:red", lw=1.0)), ("air", dict(color="tab:blue", lw=1.2))):
                r = results[(b, s, susp)]
                keep = r["t"] <= r["rear"] + 2.5
                ax.plot(r["t"][keep], r["alone"]["cargo2_acc_z"][keep], label=f"{susp}: upper cargo", **style)
            r = results[(b, s, "air")]
            keep = r["t"] <= r["rear"] + 2.5
            ax.plot(r["t"][keep], r["alone"]["floor_cargo_acc_z"][keep], color="0.6", lw=0.7,
                    label="air: floor under cargo")
            for x in (0.0, r["rear"]):
                ax.axvline(x, color="k", lw=0.6, ls=":")
            ax.set_title(f"{bumps[b]['title']}, {s:g} km/h", fontsize=9)
            ax.set_ylabel("m/s²")
            ax.grid(alpha=0.3)
            if row == 0 and col == 0:
                ax.legend(fontsize=7, loc="upper right")
        axes[-1][col].set_xlabel("time since the front wheels reach the bump, s (dotted: front, rear axle)")
    fig.suptitle("VehicleCargo over a bump (bump alone, by superposition): vertical acceleration", fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def shown_height(height):
    """Past 20 cm the linear model's small-deflection premise goes before its contact premises."""
    return "> 20 cm" if height > 0.2 else f"{100 * height:.1f} cm"


def table(results, bump, speeds=SPEEDS_KMH):
    lines = ["| speed | rear suspension | upper cargo peak | RMS (5 s) | VDV | lower cargo peak | RMS (5 s) | floor under cargo "
             "peak | upper cargo pitch peak | tyre unloading | cargo lift | model valid up to |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for s in speeds:
        for susp in SUSPENSIONS:
            m = results[(bump, s, susp)]["metrics"]
            c2, c1, fl, pitch = m["cargo2_acc_z"], m["cargo1_acc_z"], m["floor_cargo_acc_z"], m["cargo2_acc_pitch"]
            valid = m["valid_height"] >= BUMPS[bump]["height"]
            lines.append(f"| {s:g} km/h | {susp} | {c2['peak']:.2f} | {c2['rms']:.3f} | {c2['vdv']:.2f} | "
                         f"{c1['peak']:.2f} | {c1['rms']:.3f} | {fl['peak']:.2f} | {pitch['peak']:.2f} | "
                         f"{100 * m['tyre_unload']:.0f} % | {m['layer_lift']:.2f} g | "
                         f"{shown_height(m['valid_height'])}{'' if valid else ' (exceeded)'} |")
    return "\n".join(lines)


def change(results, bump, metric, signal="cargo2_acc_z", speeds=SPEEDS_KMH):
    """(air - leaf)/leaf of a metric per speed, in %."""
    return [100 * (results[(bump, s, "air")]["metrics"][signal][metric] /
                   results[(bump, s, "leaf")]["metrics"][signal][metric] - 1) for s in speeds]


def document(results, convergence, elapsed, h, nonlinear=None):
    pct = lambda xs: ", ".join(f"{x:+.0f} %" for x in xs)
    speeds = "/".join(f"{s:g}" for s in SPEEDS_KMH)
    parts = [f"""# VehicleCargo over a speed bump

Generated by `cargo xtask bump` (studies/bump.py, {len(results) * 2 + 2 + len(nonlinear or {}) * 2} runs of {h * 1e3:g} ms
steps on the native run engine, about {elapsed:.0f} s) from the packed FMU; do not edit by hand.

The question: how hard is the cargo shaken when the truck crosses a bump at 10, 20 and 30 km/h, and
does the air rear suspension help? Two bumps, both raised cosines across the full road width
(RoadProfile's `event1_kind = 1`), 5 m ahead of the front axle's start:

- **road hump**, 7.5 cm high and 3.7 m long: the round-top hump of residential streets
  (typically 7.5–10 cm high and about 3.7 m long), meant to be crossed at 25–30 km/h;
- **speed bump**, 7.5 cm high and 0.5 m long: a parking-lot speed bump (typically 7.5–15 cm high
  and 0.3–0.9 m long), the lowest and shortest of them.

Then a **block** with vertical edges (RoadProfile's `event1_kind = 4`), 12 cm high and
0.3 m long (the lift-off studies' block), crossed twice: with point tyres (the road under a point
reaches the wheel as a step) and with tyres that envelop it (`enveloping = tandemCam`, the tandem
elliptical cam of docs/model.md, "Tyres that envelop"). With the cam the bump alone is the
difference of two runs with the cam, which envelops the block and the roughness together.

The case is road_truck.ssp's: the paper's truck (3000 kg of cargo in two layers, P10 = 0.57 MPa,
RF = 0.5e6 Pa·s/kg) on RoadProfile's road (class B, seed 1). The native run engine (`xtask engine
serve`, docs/sweeps.md) runs RoadProfile alone with the bump on its road, then steps VehicleCargo
through its C API on that road: started at equilibrium, with the road linear between the
{h * 1e3:g} ms communication points (`hold linear`: input derivatives). The model is linear and
RoadProfile adds the bump to the road, so the response to the bump alone is exactly the run with
the bump minus the same run without it:
the tables and the figure show that, the bump on an otherwise smooth road. Accelerations are
unweighted (cargo, not people): vertical in m/s², pitch in rad/s². RMS: over 5 s from 0.5 s before
the front wheels reach the bump. VDV: `(∫a⁴dt)^¼` over the run, m/s^1.75.

The linear model (the default mode) knows neither wheel lift-off nor cargo separation (README,
known limits); the nonlinear mode does, and its crossings stand beside the linear ones at the end.
"Tyre unloading" is the largest drop of a tyre's load caused by the bump, as a share of its static
load: at 100 % the wheel leaves the road. "Cargo lift" is the largest downward acceleration of a
cargo layer, in g: past 1 g an unsecured layer leaves its cushion. Both scale with the bump's
height, so "model valid up to" is the highest bump of that shape and speed for which the model's
contact assumptions hold; beyond it (marked "exceeded") the numbers describe a truck whose tyres
and cargo stay in contact, which a real one does not.
"""]
    for b, spec in BUMPS.items():
        parts.append(f"## {spec['title'].capitalize()}\n\n{table(results, b)}\n\n"
                     f"Air against leaf, upper cargo, at {speeds} km/h: peak {pct(change(results, b, 'peak'))}, "
                     f"RMS {pct(change(results, b, 'rms'))}, VDV {pct(change(results, b, 'vdv'))}.\n")
    blocks = [spec["title"] for spec in BUMPS.values() if spec.get("kind", EVENT_KIND) != EVENT_KIND]
    if blocks != DEFAULT_BLOCK_TITLES or any(spec.get("enveloping", ENVELOPING) != ENVELOPING
                                              for spec in BUMPS.values() if spec.get("kind", EVENT_KIND) == EVENT_KIND):
        parts.append("This run was asked for other crossings than the default ones (`--block`, `--enveloping`): "
                     + "; ".join(blocks or ["the same bumps"]) + ". Where the title says so, the tyres are the "
                     "tandem elliptical cam.\n")
    parts.append("![Upper cargo layer and floor under the cargo over the bumps](figures/bump_time_series.png)\n")
    parts.append(findings(results))
    if nonlinear:
        parts.append("""## Both modes side by side (air suspension)

The same crossings in the nonlinear mode (`modelType = nonlinear`, `integrator = adaptive`,
rtol = 1e-6; docs/model.md, "Large motion"): tyres and cushions push only, the air springs follow
their gas laws. Peaks are of the run less the same run without the bump (in this mode no longer an
exact superposition); the least upper-cargo acceleration is absolute (the road's own vibration
included; the linear column is of the bump alone, at rest ≈ 0). The times are those the bump
adds: how long the upper (lower) cushion has at least one corner off, and how long a wheel is in
the air.
""")
        for b, spec in BUMPS.items():
            parts.append(f"### {spec['title'].capitalize()}\n\n{both_modes(results, nonlinear, b)}\n")
        parts.append(contact(results, nonlinear))
    parts.append(f"""## Numerics

The road is the same for any communication step (RoadProfile is a function of distance), and
VehicleCargo's exact integrator is exact for a road linear over each step, so the only
approximation is the linear interpolation of the road between {h * 1e3:g} ms samples. Halving the
step to {h * 500:g} ms changes the peak of the upper cargo acceleration over the speed bump at
30 km/h (the sharpest input) by {convergence['peak']:.1e} relative and its RMS by {convergence['rms']:.1e}.
""")
    return "\n".join(parts)


def valid(results, b, s, susp):
    return results[(b, s, susp)]["metrics"]["valid_height"] >= BUMPS[b]["height"]


def findings(results):
    """The statements the numbers support (test_bump_study.py checks the robust ones)."""
    m = lambda b, s, susp: results[(b, s, susp)]["metrics"]
    peaks = lambda b, susp: " / ".join(f"{m(b, s, susp)['cargo2_acc_z']['peak']:.2f}" for s in SPEEDS_KMH)
    heights = lambda b, susp: " / ".join(f"{100 * m(b, s, susp)['valid_height']:.1f}" for s in SPEEDS_KMH)
    speeds = "/".join(f"{s:g}" for s in SPEEDS_KMH)
    valid_hump = [(s, susp) for s in SPEEDS_KMH for susp in SUSPENSIONS if valid(results, "hump", s, susp)]
    invalid_hump = [f"{s:g} km/h {susp}" for s in SPEEDS_KMH for susp in SUSPENSIONS
                    if not valid(results, "hump", s, susp)]
    air_lower = all(m("hump", s, "air")["cargo2_acc_z"]["peak"] < m("hump", s, "leaf")["cargo2_acc_z"]["peak"]
                    for s in SPEEDS_KMH)
    upper = all(m(b, s, x)["cargo2_acc_z"]["peak"] >= m(b, s, x)["cargo1_acc_z"]["peak"]
                for b in BUMPS for s in SPEEDS_KMH for x in SUSPENSIONS)
    bump_valid = [f"{s:g} km/h {x}" for s in SPEEDS_KMH for x in SUSPENSIONS if valid(results, "bump", s, x)]
    unloading = ", ".join(f"{100 * m('bump', s, 'air')['tyre_unload']:.0f} %" for s in SPEEDS_KMH)
    pct = lambda xs: ", ".join(f"{x:+.0f} %" for x in xs)
    lines = ["## Findings\n"]
    lines.append(f"- Road hump: the upper cargo layer's peak grows with speed, {peaks('hump', 'air')} m/s² with air "
                 f"and {peaks('hump', 'leaf')} m/s² with leaf springs at {speeds} km/h. The model holds for "
                 f"{len(valid_hump)} of the {len(SPEEDS_KMH) * len(SUSPENSIONS)} cases"
                 + (f" (not for {', '.join(invalid_hump)}: the tyres unload completely)." if invalid_hump else ".")
                 + (" The air suspension lowers the peak at every speed, the more the faster the truck goes "
                    f"({pct(change(results, 'hump', 'peak'))}): the hump's slow rise excites the body modes, "
                    "consistent with the air spring being far softer than the leaf spring at low frequency."
                    if air_lower else ""))
    lines.append(f"- Speed bump: {peaks('bump', 'air')} m/s² (air) and {peaks('bump', 'leaf')} m/s² (leaf) at "
                 f"{speeds} km/h, but the linear model holds for "
                 f"{', '.join(bump_valid) if bump_valid else 'none of these cases'}: a 0.5 m bump launches the wheels "
                 f"(the tyre unloading is {unloading} "
                 "with air) and the cargo. It covers a bump of that length only up to "
                 f"{heights('bump', 'air')} cm (air) and {heights('bump', 'leaf')} cm (leaf) at {speeds} km/h. "
                 "For the 7.5 cm bump, the study's answer is that the wheels and an unsecured load leave contact: "
                 "the numbers above describe a truck that keeps contact, not the real one; the nonlinear mode "
                 "(below) lets them leave it.")
    lines.append("- In every case the upper cargo layer peaks at least as high as the lower one." if upper else
                 "- The upper cargo layer does not always peak above the lower one (see the tables).")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m studies.bump", description=__doc__.split("\n\n")[0])
    parser.add_argument("--docs", default=str(rs.ROOT / "docs"), help="where bump.md and figures/ go")
    parser.add_argument("--ssp", default=rs.ssp_file())
    parser.add_argument("--step", type=float, default=H)
    parser.add_argument("--block", action="append", metavar="HEIGHT:LENGTH",
                        help="the blocks of HEIGHT and LENGTH m with vertical edges (the road's block, RoadProfile's "
                             "event kind 4) "
                             "across the road, each crossed with point tyres and with the tandem cam "
                             f"(repeatable; default {DEFAULT_BLOCK})")
    parser.add_argument("--enveloping", choices=("none", "tandemCam", "tandem-cam"), default="none",
                        help="the tyres: the road under a point (none) or the tandem elliptical cam")
    args = parser.parse_args(argv)
    for text in args.block or [DEFAULT_BLOCK]:
        BUMPS.update(blocks(text))
    if args.enveloping != "none":
        for spec in BUMPS.values():
            if spec.get("kind", EVENT_KIND) == EVENT_KIND:
                spec.update(enveloping="tandem-cam", title=spec["title"] + ", tyres enveloping it (tandem cam)")
    started = time.perf_counter()
    results = study(args.ssp, args.step)
    nonlinear = {(b, s): nonlinear_response(args.ssp, s, BUMPS[b], args.step) for b in BUMPS for s in SPEEDS_KMH}
    fine = response(args.ssp, 30.0, 1, BUMPS["bump"], args.step / 2)["metrics"]["cargo2_acc_z"]
    coarse = results[("bump", 30.0, "air")]["metrics"]["cargo2_acc_z"]
    convergence = {k: abs(coarse[k] / fine[k] - 1) for k in ("peak", "rms")}
    elapsed = time.perf_counter() - started
    docs = pathlib.Path(args.docs)
    figure(results, docs / "figures" / "bump_time_series.png")
    (docs / "bump.md").write_text(document(results, convergence, elapsed, args.step, nonlinear))
    for b in BUMPS:
        print(f"{BUMPS[b]['title']}:\n{table(results, b)}\n")
    print(findings(results))
    print(f"wrote {docs / 'bump.md'} and {docs / 'figures' / 'bump_time_series.png'} ({elapsed:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
