"""From the FMU runs to the numbers the claims are judged on: peaks, E, RMS, Kair fits, modes."""
import math
from typing import Any

import numpy as np
import scipy.signal

from .. import reference_model as rm
from . import jobs
from .config import CONFIGS, E_PAIRS, RFS
from .fmu import OUTPUTS, STATIC


PEAK_BAND = (0.5, 20.0)       # Hz: where the PSD peaks are looked for
PEAK_PROMINENCE = 0.05        # of the curve's maximum in that band
LAYERS = ("floor", "cargo1", "cargo2")
AXES = ("z", "pitch", "roll")
NINE = tuple(f"{layer}_acc_{axis}" for layer in LAYERS for axis in AXES)
CARGO = tuple(n for n in NINE if n.startswith("cargo"))
MODELS = ("linear", "nonlinear")     # modelType, both run with the adaptive integrator (claim S2)
LAYER_NAMES = {"floor": "floor", "cargo1": "lower cargo", "cargo2": "upper cargo"}
AXIS_NAMES = {"z": "vertical", "pitch": "pitch", "roll": "roll"}


def describe(output):
    layer, _, axis = output.split("_")
    return f"{LAYER_NAMES[layer]} {AXIS_NAMES[axis]}"


def build_jobs(settings):
    """Every FMU run of the study as a pool job, the long ones first."""
    out = []
    for name in settings.random_configs:
        for seed in settings.seeds:
            out.append({"kind": "road", "key": ("road", name, seed), "args": (settings, CONFIGS[name], seed)})
    for model in MODELS:
        for rtol in (settings.tolerance_reference,) + tuple(settings.tolerances):
            out.append({"kind": "tolerance", "key": ("tolerance", model, rtol), "args": (settings, model, rtol)})
    for step in settings.rk4_steps:
        out.append({"kind": "rk4", "key": ("rk4", step), "args": (settings, step)})
    freqs = np.geomspace(0.1, 20.0, settings.kair_points)
    for rf in RFS:
        out.append({"kind": "kair", "key": ("kair", rf), "args": (settings, rf, freqs)})
    for name in settings.pulse_configs:
        out.append({"kind": "pulse", "key": ("pulse", name), "args": (settings, CONFIGS[name])})
    return out


# --- peaks ------------------------------------------------------------------------------------

def find_peaks(f, psd, band=PEAK_BAND, prominence=PEAK_PROMINENCE):
    """Peaks of a PSD curve, lowest frequency first: [(f, value)].

    A peak is a local maximum of the linear PSD in `band` whose prominence is at least
    `prominence` times the curve's maximum there, so that the comb ripple of the wheelbase
    filter and shoulders of a few percent do not count. The first and second peak of the paper
    are the first two of this list.
    """
    inside = (f >= band[0]) & (f <= band[1])
    fb, pb = f[inside], psd[inside]
    idx, _ = scipy.signal.find_peaks(pb, prominence=prominence * pb.max())
    return [(float(fb[i]), float(pb[i])) for i in idx]


def counterpart(f, psd, f0, window=1.25):
    """The same peak in another curve: its highest local maximum within f0/window .. f0*window
    (any prominence), as (f, value, True); without a local maximum there, the curve's largest
    value in that window, as (f, value, False): the peak is gone, this is what is left of it."""
    inside = np.flatnonzero((f >= f0 / window) & (f <= f0 * window))
    idx, _ = scipy.signal.find_peaks(psd)
    idx = [i for i in idx if inside[0] <= i <= inside[-1]]
    if not idx:
        best = inside[np.argmax(psd[inside])]
        return (float(f[best]), float(psd[best]), False)
    best = max(idx, key=lambda i: psd[i])
    return (float(f[best]), float(psd[best]), True)


def peak_changes(base_peaks, f, psd):
    """For the first and second peak of the baseline curve, the same peak in the other curve."""
    out: dict[str, Any] = {}
    for i, o in enumerate(OUTPUTS):
        out[o] = []
        for order in (0, 1):
            if len(base_peaks[o]) > order:
                b = base_peaks[o][order]
                out[o].append({"base": b, "other": counterpart(f, psd[:, i], b[0])})
    return out


# --- the reference model (frequency domain, independent of the FMU) ---------------------------

def reference_params(start, p10_static):
    p = {k: v for k, v in start.items()}
    if p.get("P10") == STATIC:
        p["P10"] = p10_static
    return rm.params(**p)


def reference_psd(params, f, settings):
    """The paper's Laplace approach: H(jw) of reference_model times the road PSD, with the
    cross-spectrum of front and delayed rear wheel of each track, left and right independent."""
    H = rm.freq_response(rm.build(params), 2 * np.pi * f)
    return jobs.road_psd(H, f, settings)


# --- Kair -------------------------------------------------------------------------------------

def fit_kair(freq, kair):
    """Least-squares (b, a, tau) of K(jw) = (a*jw*tau + b)/(jw*tau + 1), from K*(jw*tau + 1) =
    a*tau*jw + b, linear in (b, a*tau, tau); weighted by 1/|K|. Returns low and high plateau and tau."""
    w = 2 * np.pi * np.asarray(freq)
    design = np.column_stack([np.ones_like(w), 1j * w, -1j * w * kair]) / np.abs(kair)[:, None]
    rhs = kair / np.abs(kair)
    stacked = np.vstack([design.real, design.imag])
    (b, atau, tau), *_ = np.linalg.lstsq(stacked, np.concatenate([rhs.real, rhs.imag]), rcond=None)
    return {"low": float(b), "high": float(atau / tau), "tau": float(tau)}


def kair_summary(run, rf):
    p = rm.params(RF=rf, **{k: run["params"][k] for k in ("A0", "P10", "PA", "alpha")})
    consts = rm.air_constants(p)
    closed = rm.air_spring_stiffness_closed_form(p, 2 * np.pi * run["freq"])
    fit = fit_kair(run["freq"], run["kair"])
    transition = math.sqrt(fit["low"] / fit["high"]) / (2 * math.pi * fit["tau"])
    a, b = consts["KV1"] + consts["KA"], consts["KV12"] + consts["KA"]
    closed_transition = math.sqrt(b / a) / (2 * math.pi * consts["tau"])
    peak_phase = math.degrees(math.atan(math.sqrt(a / b)) - math.atan(math.sqrt(b / a)))
    fit_a, fit_b = fit["high"], fit["low"]
    measured_peak_phase = math.degrees(math.atan(math.sqrt(fit_a / fit_b)) - math.atan(math.sqrt(fit_b / fit_a)))
    return {
        "freq": run["freq"], "measured": run["kair"], "closed_form": closed,
        "max_rel_error": float(np.max(np.abs(run["kair"] / closed - 1))),
        "fit": fit, "transition_hz": transition, "closed_transition_hz": closed_transition,
        "peak_phase_deg": measured_peak_phase, "closed_peak_phase_deg": peak_phase,
        "constants": {k: float(v) for k, v in consts.items()},
        "magnitude_increasing": bool(np.all(np.diff(np.abs(run["kair"])) > 0)),
    }


# --- modes of the reference model (for the explanations) -------------------------------------

GROUPS = {"front wheels": (0, 1), "rear wheels": (2, 3), "seat": (4,), "body z": (5,),
          "body pitch": (6,), "body roll": (7,), "cargo1 z": (8,), "cargo1 pitch": (9,),
          "cargo1 roll": (10,), "cargo2 z": (11,), "cargo2 pitch": (12,), "cargo2 roll": (13,)}


def modes(params, fmax=12.0):
    """Damped modes below fmax: frequency, damping ratio and kinetic-energy share per group."""
    m = rm.build(params)
    values, vectors = np.linalg.eig(m.A)
    masses = np.diag(m.M)
    out = []
    for lam, vec in zip(values, vectors.T):
        if lam.imag <= 1e-6 or abs(lam) / (2 * np.pi) > fmax:
            continue
        kinetic = masses * np.abs(vec[rm.NZ:2 * rm.NZ]) ** 2
        kinetic = kinetic / kinetic.sum()
        share = {g: float(kinetic[list(i)].sum()) for g, i in GROUPS.items()}
        out.append({"f": float(abs(lam) / (2 * np.pi)), "zeta": float(-lam.real / abs(lam)),
                    "share": dict(sorted(share.items(), key=lambda kv: -kv[1]))})
    return sorted(out, key=lambda mode: mode["f"])


# --- the adaptive integrator's tolerances (claim S2) ------------------------------------------

def tolerance_changes(results):
    """{mode: {rtol: the largest |RMS change| of the nine outputs against the reference rtol}}."""
    return {model: {rtol: max(abs(v) for o, v in change.items() if o in NINE) for rtol, change in t["change"].items()}
            for model, t in results["tolerance"].items()}


# --- everything -------------------------------------------------------------------------------

def stats(values):
    values = np.asarray(values, float)
    return {"mean": float(values.mean()), "std": float(values.std(ddof=1)) if len(values) > 1 else 0.0,
            "per_seed": [float(v) for v in values]}


def analyse(settings, raw, values):
    """raw: {job key: job result}; values: FMU parameters read per set. Returns (results, arrays):
    the JSON-able numbers and the curves for the figures."""
    res: dict[str, Any] = {"configs": {}, "E": {}, "kair": {}, "rk4": {}, "tolerance": {}, "solution": {}}
    arrays: dict[str, Any] = {"pulse": {}, "welch": {}, "reference": {}, "kair": {}}
    for name in set(settings.pulse_configs) | set(settings.random_configs):
        start = CONFIGS[name]
        entry = {"start": {k: v for k, v in start.items()}, "values": values[name]}
        if name in settings.pulse_configs:
            pulse = raw[("pulse", name)]
            arrays["pulse"][name] = (pulse["f"], pulse["psd"])
            entry["rms_exact"] = dict(zip(OUTPUTS, map(float, np.sqrt(pulse["ms"]))))
            entry["ms_exact"] = dict(zip(OUTPUTS, map(float, pulse["ms"])))
            entry["pulse_tail"] = pulse["tail"]
            entry["peaks"] = {o: find_peaks(pulse["f"], pulse["psd"][:, i]) for i, o in enumerate(OUTPUTS)}
        if name in settings.random_configs:
            runs = [raw[("road", name, s)] for s in settings.seeds]
            ms = np.array([r["ms"] for r in runs])
            entry["time"] = {"rms": {o: stats(np.sqrt(ms[:, i])) for i, o in enumerate(OUTPUTS)},
                             "ms": {o: stats(ms[:, i]) for i, o in enumerate(OUTPUTS)},
                             "rms_pooled": dict(zip(OUTPUTS, map(float, np.sqrt(ms.mean(axis=0)))))}
            arrays["welch"][name] = (runs[0]["welch_f"], np.mean([r["welch"] for r in runs], axis=0))
        res["configs"][name] = entry

    for air, leaf in E_PAIRS.items():
        a, b = res["configs"].get(air), res["configs"].get(leaf)
        if a is None or b is None:
            continue
        e: dict[str, Any] = {"vs": leaf}
        if "time" in a and "time" in b:
            ra = np.array([a["time"]["rms"][o]["per_seed"] for o in OUTPUTS])
            rb = np.array([b["time"]["rms"][o]["per_seed"] for o in OUTPUTS])
            e["rms"] = {o: stats(1 - ra[i] / rb[i]) for i, o in enumerate(OUTPUTS)}
            e["ms"] = {o: stats(1 - (ra[i] / rb[i]) ** 2) for i, o in enumerate(OUTPUTS)}
        if air in arrays["pulse"] and leaf in arrays["pulse"]:
            e["peaks"] = peak_changes(b["peaks"], *arrays["pulse"][air])
        if "rms_exact" in a and "rms_exact" in b:
            e["rms_exact"] = {o: 1 - a["rms_exact"][o] / b["rms_exact"][o] for o in OUTPUTS}
            e["ms_exact"] = {o: 1 - (a["rms_exact"][o] / b["rms_exact"][o]) ** 2 for o in OUTPUTS}
        res["E"][air] = e

    for rf in RFS:
        summary = kair_summary(raw[("kair", rf)], rf)
        arrays["kair"][rf] = (summary.pop("freq"), summary.pop("measured"), summary.pop("closed_form"))
        res["kair"][f"{rf:g}"] = summary

    # RK4 against the exact integrator at the same communication step, and each step against
    # the exact integrator at the finest step (where the input's discretization enters too)
    finest = min(settings.rk4_steps)
    for step in settings.rk4_steps:
        run = raw[("rk4", step)]
        entry = {}
        for case in sorted({c for c, _ in run}):
            exact, rk4 = run[(case, "exact")], run[(case, "rk4")]
            base = raw[("rk4", finest)][(case, "exact")]
            entry[case] = {"rk4_vs_exact": dict(zip(OUTPUTS, map(float, rk4 / exact - 1))),
                           "exact_vs_finest": dict(zip(OUTPUTS, map(float, exact / base - 1))),
                           "rk4_vs_finest": dict(zip(OUTPUTS, map(float, rk4 / base - 1)))}
        res["rk4"][f"{step:g}"] = entry

    # the adaptive integrator at each tolerance against the reference tolerance, per mode
    for model in MODELS:
        base = raw[("tolerance", model, settings.tolerance_reference)]
        res["tolerance"][model] = {
            "rms": dict(zip(OUTPUTS, map(float, base))),
            "change": {f"{rtol:g}": dict(zip(OUTPUTS, map(float, raw[("tolerance", model, rtol)] / base - 1)))
                       for rtol in settings.tolerances}}

    # solution approaches: time domain (FMU runs), the FMU's transfer function, and the
    # reference model's H(jw) (the paper's Laplace approach)
    f_ref = np.linspace(1e-3, 0.5 / settings.step, 20001)   # A is singular at 0 (gas invariant)
    for name in settings.random_configs:
        params = reference_params(CONFIGS[name], values[name]["P10_static"])
        S = reference_psd(params, f_ref, settings)
        rms_ref = np.sqrt(np.trapezoid(S, f_ref, axis=0))
        arrays["reference"][name] = (f_ref, S)
        time_rms = res["configs"][name]["time"]["rms_pooled"]
        pulse_rms = res["configs"][name].get("rms_exact")
        f_w, welch = arrays["welch"][name]
        band = (f_w >= PEAK_BAND[0]) & (f_w <= PEAK_BAND[1])
        S_w = reference_psd(params, f_w[band], settings)
        ratio = welch[band] / S_w
        res["solution"][name] = {
            "rms_reference": dict(zip(OUTPUTS, map(float, rms_ref))),
            "time_vs_reference": {o: time_rms[o] / float(rms_ref[i]) - 1 for i, o in enumerate(OUTPUTS)},
            "pulse_vs_reference": ({o: pulse_rms[o] / float(rms_ref[i]) - 1 for i, o in enumerate(OUTPUTS)}
                                   if pulse_rms else None),
            "welch_ratio_median": {o: float(np.median(ratio[:, i]) - 1) for i, o in enumerate(OUTPUTS)},
            "welch_ratio_p90": {o: float(np.percentile(np.abs(ratio[:, i] - 1), 90)) for i, o in enumerate(OUTPUTS)},
        }

    res["modes"] = {"leaf": modes(rm.params(rearSuspension="leaf")), "air": modes(rm.params())}
    return res, arrays
