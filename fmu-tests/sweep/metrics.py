"""The metrics of one run (on the worker, so only numbers cross the network) and E (at the end).

Column names are `<metric>.<output>`: rms (sqrt of the mean square), ms (mean square), peak
(max |y|), psd_peak<i>_hz and psd_peak<i> (frequency and value of the i-th peak of the Welch PSD,
lowest frequency first), E_rms and E_ms against the baseline run (same road, same shared
parameters): (base - run) / base of the RMS, resp. of the mean square, which is
1 - (rms_run / rms_base)^2.
"""
import numpy as np
import scipy.signal


def find_peaks(f, psd, band, prominence):
    """Peaks of a PSD curve in `band`, lowest frequency first: [(f, value)].

    A peak is a local maximum whose prominence is at least `prominence` times the curve's
    maximum in the band (the criterion of the paper study, study/analysis.py), so that ripple
    of a few percent does not count.
    """
    inside = (f >= band[0]) & (f <= band[1])
    fb, pb = f[inside], psd[inside]
    if len(pb) < 3:
        return []
    idx, _ = scipy.signal.find_peaks(pb, prominence=prominence * pb.max())
    return [(float(fb[i]), float(pb[i])) for i in idx]


def run_metrics(y, outputs, metrics, step):
    """{column: value} of one run; y is (samples after the warm-up, len(outputs))."""
    index = {o: i for i, o in enumerate(outputs)}
    out = {}
    ms = None
    if "rms" in metrics or "ms" in metrics:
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
            peaks = find_peaks(f, pxx[:, j], psd["band"], psd["prominence"])
            for i in range(psd["count"]):
                hz, value = peaks[i] if i < len(peaks) else (float("nan"), float("nan"))
                out[f"psd_peak{i + 1}_hz.{o}"] = hz
                out[f"psd_peak{i + 1}.{o}"] = value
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
