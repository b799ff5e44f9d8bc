"""The metrics of one run (on the worker, so only numbers cross the network) and E (at the end).

Column names are `<metric>.<output>` (docs/sweeps.md, "Metrics"): rms, ms, peak, psd_peak<i>_hz
and psd_peak<i>, grms (in g) and band_rms over a band, awz and vdv (ISO 2631-1), lift_off (the
fraction of time below zero), out_of_range (the share of time the FMU's mode does not hold: any
condition, then each; the native engine only), E_rms and E_ms against the baseline run. The native engine
computes them (`native_metrics` only maps its answer to columns);
`run_metrics` computes the ones the fmpy cross-check compares from a time series.
"""
import numpy as np
import scipy.signal

# m/s² per g: the standard gravity (CGPM 1901, exact; the signal crate's STANDARD_GRAVITY).
STANDARD_GRAVITY = 9.80665


def find_peaks(f, psd, band, prominence):
    """Peaks of a PSD curve in `band`, lowest frequency first: [(f, value)].

    A peak is a local maximum whose prominence is at least `prominence` times the curve's
    maximum in the band (the criterion of the paper study, study/analysis.py), so that ripple
    of a few percent does not count. The engine finds them by the same rules (signal::peaks)
    and answers with them instead of the curve; this is the fmpy path's.
    """
    inside = (f >= band[0]) & (f <= band[1])
    fb, pb = f[inside], psd[inside]
    if len(pb) < 3:
        return []
    idx, _ = scipy.signal.find_peaks(pb, prominence=prominence * pb.max())
    return [(float(fb[i]), float(pb[i])) for i in idx]


def engine_request(metrics):
    """What the engine computes for `metrics`: {psd, segment, keep_psd, peaks, bands, comfort} of
    a studies.engine.Case. The curve itself travels only for the `psd` export; `psd_peaks` asks
    the engine for the peaks."""
    spectral = [metrics[k] for k in ("psd_peaks", "grms", "band_rms", "psd") if k in metrics]
    psd = list(dict.fromkeys(o for m in spectral for o in m["outputs"]))
    bands = list(dict.fromkeys(tuple(metrics[k]["band"]) for k in ("grms", "band_rms") if k in metrics))
    comfort = list(dict.fromkeys(metrics.get("awz", []) + metrics.get("vdv", [])))
    peaks = metrics.get("psd_peaks")
    return {"psd": psd, "segment": spectral[0]["nperseg"] if spectral else 4096, "keep_psd": "psd" in metrics,
            "peaks": (*peaks["band"], peaks["prominence"]) if peaks else None, "bands": bands, "comfort": comfort}


def native_metrics(answer, metrics):
    """{column: value} of one run from the engine's answer (studies.engine.Engine.run)."""
    got = answer["outputs"]
    out = {}
    for kind in ("rms", "ms", "peak"):
        for o in metrics.get(kind, []):
            out[f"{kind}.{o}"] = got[o][kind]
    psd = metrics.get("psd_peaks")
    if psd:
        for o in psd["outputs"]:
            _peak_columns(out, o, [tuple(peak) for peak in got[o]["peaks"]], psd["count"])
    for kind, scale in (("grms", 1.0 / STANDARD_GRAVITY), ("band_rms", 1.0)):
        if kind in metrics:
            band = metrics[kind]["band"]
            for o in metrics[kind]["outputs"]:
                value = next(v for lo, hi, v in got[o]["bands"] if [lo, hi] == band)
                out[f"{kind}.{o}"] = value * scale
    for kind in ("awz", "vdv"):
        for o in metrics.get(kind, []):
            out[f"{kind}.{o}"] = got[o][kind]
    for o in metrics.get("lift_off", []):
        out[f"lift_off.{o}"] = got[o]["below_zero"]
    for condition, share in (answer.get("out_of_range") or {}).items():
        out[f"out_of_range.{condition}"] = share
    return out


def psd_table(answer, metrics, units):
    """The `psd` export of one run: {"frequency_Hz": [...], output: density, ...}, accelerations
    (unit m/s2) in g²/Hz, the others in their unit²/Hz; None without a `psd` metric."""
    if "psd" not in metrics:
        return None
    got = answer["outputs"]
    outputs = metrics["psd"]["outputs"]
    table = {"frequency_Hz": got[outputs[0]]["psd"]["frequency_hz"]}
    for o in outputs:
        scale = STANDARD_GRAVITY ** -2 if units.get(o) == "m/s2" else 1.0
        table[o] = [d * scale for d in got[o]["psd"]["density"]]
    return table


def _peak_columns(out, o, peaks, count):
    for i in range(count):
        hz, value = peaks[i] if i < len(peaks) else (float("nan"), float("nan"))
        out[f"psd_peak{i + 1}_hz.{o}"] = hz
        out[f"psd_peak{i + 1}.{o}"] = value


def run_metrics(y, outputs, metrics, step):
    """{column: value} of one run from its time series (the fmpy path): rms, ms, peak, psd_peaks
    and lift_off; y is (samples after the warm-up, len(outputs))."""
    index = {o: i for i, o in enumerate(outputs)}
    out = {}
    ms = np.mean(y * y, axis=0)
    for o in metrics.get("rms", []):
        out[f"rms.{o}"] = float(np.sqrt(ms[index[o]]))
    for o in metrics.get("ms", []):
        out[f"ms.{o}"] = float(ms[index[o]])
    if metrics.get("peak"):
        peak = np.max(np.abs(y), axis=0)
        for o in metrics["peak"]:
            out[f"peak.{o}"] = float(peak[index[o]])
    psd = metrics.get("psd_peaks")
    if psd:
        cols = [index[o] for o in psd["outputs"]]
        f, pxx = scipy.signal.welch(y[:, cols], fs=1.0 / step, nperseg=psd["nperseg"], axis=0)
        for j, o in enumerate(psd["outputs"]):
            _peak_columns(out, o, find_peaks(f, pxx[:, j], psd["band"], psd["prominence"]), psd["count"])
    for o in metrics.get("lift_off", []):
        out[f"lift_off.{o}"] = float(np.mean(y[:, index[o]] < 0.0))
    return out


def add_e(table, runs, e_metric):
    """Adds the E columns to `table` (one row per run, indexed by run_id): NaN for baseline rows
    and for runs whose baseline has no result."""
    import pandas as pd     # not on the workers' import path

    if not e_metric or table.empty:
        return table
    base_of = pd.Series({r["run_id"]: r.get("baseline_id") for r in runs}, dtype=object)
    base_ids = base_of.reindex(table.index)
    for of in e_metric["of"]:
        for o in e_metric["outputs"]:
            col = f"{of}.{o}"
            run = table[col]
            base = table[col].reindex(base_ids.values).to_numpy()
            with np.errstate(divide="ignore", invalid="ignore"):
                table[f"E_{of}.{o}"] = (base - run.to_numpy()) / base
    return table
