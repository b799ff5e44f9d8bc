"""The sweep config (TOML), checked against the FMU's modelDescription and expanded into runs.

    name = "paper-fig9"              # results go to <target>/sweeps/<name>/ (default: file stem)
    description = "..."              # optional, copied into sweep.json
    fmu = "VehicleCargo"             # a name: <target>/fmu/<name>.fmu; or a path to a .fmu
                                     # (relative to this file); default $VEHICLECARGO_FMU or
                                     # <target>/fmu/VehicleCargo.fmu
    system = "road_truck"            # instead of fmu: an SSP system of a road FMU driving the
                                     # vehicle FMU (<target>/ssp/<name>.ssp, or a path to a .ssp);
                                     # [road] then sets RoadProfile's road_class, seed, speed,
                                     # wheelbase and lr_correlation, "RoadProfile.X" its other
                                     # parameters, and the SSD's parameter sets are the defaults
    step = 0.0025                    # communication step, s (default: the DefaultExperiment's)
    outputs = ["cargo2_acc_z", ...]  # recorded variables (default: every output)
    summary = ["E_rms.cargo2_acc_z"] # columns printed at the end (default: E, else RMS)

    [road]                           # ISO 8608 road of road.py under the four wheels
    class = "B"                      # a class or a list of classes (an axis)
    speed = 20.0                     # m/s: a value, a list or a range (an axis)
    length = 12000.0                 # m of road after the warm-up (or `duration` in s)
    warmup = 5.0                     # s simulated first and discarded (default 5)
    seeds = [1, 2, 3, 4, 5]          # one road per seed (a list or a range)
    coherence = 0.5                  # optional: left/right correlation, or "isotropic"

    [parameters]                     # axes shared by every case: the full factorial grid
    Mc = [1000.0, 3000.0, 5000.0]    # a list
    Kc = { start = 2e5, stop = 4e5, num = 3 }            # linear range (also `step = ...`)
    RF = { start = 5e5, stop = 8e6, num = 5, scale = "log" }
    P10 = { calculated = "P10_static" }   # copied from a calculated parameter at initialization

    [random]                         # `samples` joint random draws, crossed with the grid
    samples = 8
    seed = 1
    Cc = { uniform = [3000, 4000] }  # also loguniform = [lo, hi], normal = [mean, std],
                                     # choice = [a, b, ...]

    [cases.leaf]                     # named cases, each with its own axes (default: one case)
    rearSuspension = "leaf"
    [cases.air]
    RF = [0.5e6, 2e6, 8e6]

    [metrics]                        # true (every output), a list of outputs, or a table
    rms = true                       # sqrt(mean(y^2)) after the warm-up
    ms = ["cargo2_acc_z"]            # mean(y^2)
    peak = true                      # max |y|
    psd_peaks = { count = 2, band = [0.5, 20.0], nperseg = 4096, prominence = 0.05 }
    E = { baseline = "leaf", of = ["rms", "ms"] }   # (base - run)/base against a case

Runs are every case x its axes x the shared axes x the random samples x road class x speed x
length x seed. A case may not set a parameter that [parameters] varies or [random] draws: a
parameter is either shared by all cases or set per case, so that every run has exactly one
baseline run (same shared values, same road) for E.

Everything is checked before any run starts: unknown keys, parameters the FMU does not have or
cannot take as start values, values outside the modelDescription's min/max, enumeration items,
unknown outputs and metrics, a baseline that is not a case. `load` raises ConfigError with one
message per bad entry, each naming the entry (e.g. `cases.air.RF`).
"""
import dataclasses
import difflib
import hashlib
import itertools
import json
import math
import os
import pathlib
import re
import tomllib
import zlib

import fmpy
import numpy as np

import road as road_module

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent.parent
DEFAULT_FMU_NAME = "VehicleCargo"
DEFAULT_CASE = "default"

TOP_KEYS = {"name", "description", "fmu", "system", "step", "outputs", "summary", "road", "parameters", "random",
            "cases", "metrics"}
ROAD_KEYS = {"class", "speed", "length", "duration", "warmup", "seeds", "coherence"}
RANGE_KEYS = {"start", "stop", "num", "step", "scale"}
DISTRIBUTIONS = ("uniform", "loguniform", "normal", "choice")
RUN_METRICS = ("rms", "ms", "peak", "psd_peaks")
METRICS = RUN_METRICS + ("E",)
PSD_DEFAULTS = {"count": 2, "band": [0.5, 20.0], "nperseg": 4096, "prominence": 0.05}
E_OF = ("rms", "ms")
# Columns of every row besides parameters and metrics (a parameter may not be named like one).
RESERVED = {"run_id", "case", "sample", "road_class", "road_speed", "road_length", "seed", "steps",
            "wall_s", "road_s", "fmu_s", "metrics_s", "worker", "instance_run", "error"}
ROAD_COORDS = ("road_class", "road_speed", "road_length")
VEHICLE_INPUTS = ("q1", "q2", "q3", "q4")
# RoadProfile's variables that the [road] table sets in a system
ROAD_FMU_VARIABLES = ("road_class", "seed", "speed", "wheelbase", "lr_correlation")


class ConfigError(ValueError):
    """A config that cannot run; `messages` holds one line per bad entry."""

    def __init__(self, path, messages):
        self.path = str(path)
        self.messages = list(messages)
        super().__init__(f"{self.path}: " + "; ".join(self.messages))

    def report(self):
        lines = [f"sweep: {self.path} is refused ({len(self.messages)} problem"
                 f"{'s' if len(self.messages) != 1 else ''}); nothing was run:"]
        return "\n".join(lines + [f"  {m}" for m in self.messages])


@dataclasses.dataclass(frozen=True)
class Calculated:
    """A start value copied from a calculated parameter after enterInitializationMode."""
    source: str

    def label(self):
        return f"={self.source}"


@dataclasses.dataclass
class Plan:
    name: str
    description: str
    path: pathlib.Path
    text: str
    fmu_path: pathlib.Path
    fmu_sha256: str
    guid: str
    model_name: str
    settings: dict            # what every task gets (step, outputs, per-run metrics, fmu hash)
    runs: list                # one dict per run (run_id, case, params, calculated, road, sample)
    param_columns: dict       # parameter name -> FMU type, in column order
    defaults: dict            # parameter name -> the FMU's start value (for rows that don't set it)
    shared: list              # coordinates a run and its baseline share (besides the road)
    e_metric: dict | None     # {"baseline": case, "of": [...], "outputs": [...]}
    summary: list             # metric columns printed at the end
    target_dir: pathlib.Path
    case_params: dict         # case -> the parameters it sets (with the shared and drawn ones)
    layout: dict | None = None   # a system: where its vehicle and road FMUs are in the SSP

    @property
    def out_dir(self):
        return self.target_dir / "sweeps" / self.name

    def metric_columns(self):
        return metric_columns(self.settings["metrics"], self.e_metric)


def default_target_dir():
    env = os.environ.get("CARGO_TARGET_DIR")
    return pathlib.Path(env).resolve() if env else REPO / "target"


def metric_columns(metrics, e_metric=None):
    cols = []
    for kind in ("rms", "ms", "peak"):
        cols += [f"{kind}.{o}" for o in metrics.get(kind, [])]
    psd = metrics.get("psd_peaks")
    if psd:
        for i in range(1, psd["count"] + 1):
            for o in psd["outputs"]:
                cols += [f"psd_peak{i}_hz.{o}", f"psd_peak{i}.{o}"]
    if e_metric:
        cols += [f"E_{of}.{o}" for of in e_metric["of"] for o in e_metric["outputs"]]
    return cols


def _sig(x):
    """A generated float rounded to 12 significant digits (0.30000000000000004 -> 0.3)."""
    return float(f"{x:.12g}")


def _number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


class _Checker:
    def __init__(self, path):
        self.path = path
        self.messages = []

    def error(self, where, message):
        self.messages.append(f"{where}: {message}")

    def unknown_keys(self, table, allowed, where):
        for key in table:
            if key not in allowed:
                hint = difflib.get_close_matches(key, sorted(allowed), n=1)
                at = f"{where}.{key}" if where else key
                self.error(at, "unknown entry" + (f" (did you mean {hint[0]!r}?)" if hint else "")
                           + f"; allowed: {', '.join(sorted(allowed))}")

    def raise_if_any(self):
        if self.messages:
            raise ConfigError(self.path, self.messages)


def _values(spec, where, check, allow_calculated=True):
    """The values of one axis spec: a scalar, a list, a range table or {calculated = NAME}."""
    if isinstance(spec, list):
        if not spec:
            check.error(where, "an empty list gives no runs")
        for i, v in enumerate(spec):
            if isinstance(v, (dict, list)):
                check.error(f"{where}[{i}]", "list entries must be plain values")
                return []
        return list(spec)
    if isinstance(spec, dict):
        if "calculated" in spec:
            if not allow_calculated:
                check.error(where, "a calculated value is only for FMU parameters")
                return []
            if set(spec) != {"calculated"} or not isinstance(spec["calculated"], str):
                check.error(where, "write { calculated = \"NAME\" } with the name of a calculated parameter")
                return []
            return [Calculated(spec["calculated"])]
        bad = set(spec) - RANGE_KEYS
        if bad or "start" not in spec or "stop" not in spec or ("num" in spec) == ("step" in spec):
            check.error(where, "a range is { start = A, stop = B, num = N } or { start = A, stop = B, step = S }"
                        " (optionally scale = \"log\" with num)" + (f"; unknown {sorted(bad)}" if bad else ""))
            return []
        start, stop = spec["start"], spec["stop"]
        if not (_number(start) and _number(stop)):
            check.error(where, "range start and stop must be numbers")
            return []
        scale = spec.get("scale", "linear")
        if scale not in ("linear", "log"):
            check.error(f"{where}.scale", f"must be \"linear\" or \"log\", not {scale!r}")
            return []
        if "num" in spec:
            num = spec["num"]
            if not isinstance(num, int) or isinstance(num, bool) or num < 1:
                check.error(f"{where}.num", f"must be a whole number >= 1, not {num!r}")
                return []
            if scale == "log":
                if start <= 0 or stop <= 0:
                    check.error(where, "a log range needs start and stop > 0")
                    return []
                vals = np.geomspace(start, stop, num)
            else:
                vals = np.linspace(start, stop, num)
            out = [_sig(v) for v in vals]
        else:
            step = spec["step"]
            if scale != "linear":
                check.error(f"{where}.scale", "a log range takes num, not step")
                return []
            if not _number(step) or step == 0 or (stop - start) * step < 0:
                check.error(f"{where}.step", f"must be a number that goes from start towards stop, not {step!r}")
                return []
            count = int(math.floor((stop - start) / step + 1e-9)) + 1
            if count > 1_000_000:
                check.error(where, f"{count} values: too many")
                return []
            out = [_sig(start + i * step) for i in range(count)]
        if all(isinstance(x, int) for x in (start, stop, spec.get("step", 1))) and "num" not in spec:
            out = [int(round(v)) for v in out]
        return out
    return [spec]


class _Fmu:
    """What the checks need from the modelDescription."""

    def __init__(self, md):
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.road_prefix = None

    def settable(self, name):
        v = self.vars.get(name)
        return v is not None and v.causality == "parameter" and v.variability != "constant"

    def add(self, prefix, md):
        """Adds another FMU's variables as prefix.name (a system's road component)."""
        self.vars.update({f"{prefix}.{v.name}": v for v in md.modelVariables})

    def suggestions(self, name, pool):
        hint = difflib.get_close_matches(name, pool, n=2)
        return f" (did you mean {' or '.join(map(repr, hint))}?)" if hint else ""

    def parameter_names(self):
        return [n for n, v in self.vars.items() if v.causality == "parameter"]

    def enum_items(self, v):
        return {i.name: int(i.value) for i in v.declaredType.items}

    def convert(self, name, value, where, check):
        """The value as the table keeps it (float, int, bool, str or the item name of an
        enumeration), or None after an error."""
        v = self.vars[name]
        if isinstance(value, Calculated):
            src = self.vars.get(value.source)
            if src is None or src.causality != "calculatedParameter":
                calc = [n for n, x in self.vars.items() if x.causality == "calculatedParameter"]
                check.error(where, f"{value.source!r} is not a calculated parameter of the FMU"
                            + self.suggestions(value.source, calc))
                return None
            if src.type != v.type:
                check.error(where, f"{value.source} is {src.type}, {name} is {v.type}")
                return None
            return value
        if v.type == "Enumeration":
            items = self.enum_items(v)
            if isinstance(value, str) and value in items:
                return value
            if isinstance(value, int) and not isinstance(value, bool) and value in items.values():
                return next(k for k, i in items.items() if i == value)
            check.error(where, f"{value!r} is not an item of {name} ({v.declaredType.name}: "
                        + ", ".join(f"{k} = {i}" for k, i in items.items()) + ")")
            return None
        if v.type == "Boolean":
            if isinstance(value, bool):
                return value
            check.error(where, f"{name} is Boolean, not {value!r}")
            return None
        if v.type == "String":
            if isinstance(value, str):
                return value
            check.error(where, f"{name} is a String, not {value!r}")
            return None
        if not _number(value):
            check.error(where, f"{name} is {v.type}, not {value!r}")
            return None
        if v.type == "Integer":
            if float(value) != int(value):
                check.error(where, f"{name} is Integer, not {value!r}")
                return None
            value = int(value)
        else:
            value = float(value)
            if not math.isfinite(value):
                check.error(where, f"{value!r} is not finite")
                return None
        lo, hi = v.min, v.max
        if lo is not None and value < float(lo):
            check.error(where, f"{value:g} is below the minimum {lo} that the FMU declares for {name}")
            return None
        if hi is not None and value > float(hi):
            check.error(where, f"{value:g} is above the maximum {hi} that the FMU declares for {name}")
            return None
        return value

    def default(self, name):
        v = self.vars[name]
        if v.start is None:
            return None
        if v.type == "Enumeration":
            items = self.enum_items(v)
            return next((k for k, i in items.items() if i == int(v.start)), int(v.start))
        if v.type == "Real":
            return float(v.start)
        if v.type == "Integer":
            return int(v.start)
        if v.type == "Boolean":
            return str(v.start).lower() in ("true", "1")
        return v.start


def resolve_fmu(data, config_path, target_dir, override=None):
    if override:
        return pathlib.Path(override).resolve()
    value = data.get("fmu")
    if value is None:
        env = os.environ.get("VEHICLECARGO_FMU")
        return pathlib.Path(env).resolve() if env else target_dir / "fmu" / f"{DEFAULT_FMU_NAME}.fmu"
    if not isinstance(value, str) or not value:
        return None
    if "/" not in value and "\\" not in value and not value.endswith(".fmu"):
        return target_dir / "fmu" / f"{value}.fmu"
    p = pathlib.Path(value)
    return (p if p.is_absolute() else config_path.parent / p).resolve()


def resolve_system(value, config_path, target_dir):
    if not isinstance(value, str) or not value:
        return None
    if "/" not in value and "\\" not in value and not value.endswith(".ssp"):
        return target_dir / "ssp" / f"{value}.ssp"
    p = pathlib.Path(value)
    return (p if p.is_absolute() else config_path.parent / p).resolve()


def _system(ssp_path, check):
    """(vehicle md, road md, info) of an SSP of two components: a road FMU whose outputs drive
    the vehicle FMU's inputs q1..q4 (no feedback), such as systems/road_truck."""
    import io
    import zipfile

    from fmpy.ssp.ssd import read_ssd

    import road_system     # the SSD's parameter bindings, as `cargo xtask ssp` reads them

    try:
        ssd = read_ssd(str(ssp_path))
    except Exception as e:   # noqa: BLE001 - any reason the archive is unusable
        check.error("system", f"{ssp_path} is not a readable SSP: {e}")
        return None
    elements = {e.name: e for e in ssd.system.elements}
    connections = ssd.system.connections
    ends = {c.endElement for c in connections}
    starts = {c.startElement for c in connections}
    if len(elements) != 2 or len(ends) != 1 or len(starts) != 1 or ends == starts:
        check.error("system", f"{ssp_path.name}: the sweep runs a system of two components, a road whose outputs "
                    f"drive the vehicle's inputs; this one has {', '.join(elements)}")
        return None
    vehicle, road = ends.pop(), starts.pop()
    fed = {c.endConnector: c.startConnector for c in connections}
    if set(fed) != set(VEHICLE_INPUTS):
        check.error("system", f"{vehicle}'s connected inputs are {sorted(fed)}, not {list(VEHICLE_INPUTS)}")
        return None
    with zipfile.ZipFile(ssp_path) as z:
        mds = {name: fmpy.read_model_description(io.BytesIO(z.read(elements[name].source)))
               for name in (vehicle, road)}
    road_vars = {v.name for v in mds[road].modelVariables}
    missing = [n for n in ROAD_FMU_VARIABLES if n not in road_vars]
    if missing:
        check.error("system", f"the road component {road} lacks {missing}: the [road] table sets RoadProfile's "
                    f"{', '.join(ROAD_FMU_VARIABLES)}")
        return None
    bound = road_system.bindings(str(ssp_path))
    start = {c: {n: road_system.typed(kind, value) for n, (kind, value) in bound.get(c, {}).items()}
             for c in (vehicle, road)}
    info = {"vehicle": {"name": vehicle, "fmu": elements[vehicle].source, "start": start[vehicle]},
            "road": {"name": road, "fmu": elements[road].source, "start": start[road],
                     "outputs": [fed[q] for q in VEHICLE_INPUTS]}}
    return mds[vehicle], mds[road], info


def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _road(data, check):
    road = data.get("road")
    if road is None:
        check.error("road", "missing: a sweep needs a [road] table (class, speed, length, seeds)")
        return None
    if not isinstance(road, dict):
        check.error("road", "must be a table")
        return None
    check.unknown_keys(road, ROAD_KEYS, "road")
    out = {}
    classes = _values(road.get("class", "B"), "road.class", check, allow_calculated=False)
    for i, c in enumerate(classes):
        try:
            road_module.gd_n0(c)
        except (ValueError, TypeError) as e:
            check.error("road.class", str(e))
    out["class"] = [str(c).upper() for c in classes]
    speeds = _values(road.get("speed", 20.0), "road.speed", check, allow_calculated=False)
    for s in speeds:
        if not _number(s) or not s > 0:
            check.error("road.speed", f"speeds must be numbers > 0 (m/s), not {s!r}")
    out["speed"] = [float(s) for s in speeds if _number(s)]
    if ("length" in road) == ("duration" in road):
        check.error("road", "give exactly one of length (m of road per run) and duration (s per run)")
        out["length"] = []
    key = "length" if "length" in road else "duration"
    lengths = _values(road.get(key, 1.0), f"road.{key}", check, allow_calculated=False)
    for x in lengths:
        if not _number(x) or not x > 0:
            check.error(f"road.{key}", f"must be a number > 0, not {x!r}")
    out["length_key"] = key
    out["length"] = [float(x) for x in lengths if _number(x)]
    warmup = road.get("warmup", 5.0)
    if not _number(warmup) or warmup < 0:
        check.error("road.warmup", f"must be a number >= 0 (s), not {warmup!r}")
        warmup = 0.0
    out["warmup"] = float(warmup)
    if "seeds" not in road:
        check.error("road.seeds", "missing: one road per seed, e.g. seeds = [1, 2, 3, 4, 5]")
    seeds = _values(road.get("seeds", [0]), "road.seeds", check, allow_calculated=False)
    seeds = [int(s) if isinstance(s, float) and s.is_integer() else s for s in seeds]
    for s in seeds:
        if not isinstance(s, int) or isinstance(s, bool) or s < 0:
            check.error("road.seeds", f"seeds must be whole numbers >= 0, not {s!r}")
    out["seeds"] = [s for s in seeds if isinstance(s, int)]
    if len(set(out["seeds"])) != len(out["seeds"]):
        check.error("road.seeds", "a seed is listed twice")
    coherence = road.get("coherence")
    if coherence is not None and coherence != "isotropic" and not (_number(coherence) and 0 <= coherence <= 1):
        check.error("road.coherence", f"must be a number in [0, 1] or \"isotropic\", not {coherence!r}")
    out["coherence"] = coherence
    return out


def _outputs(data, fmu, check):
    default = [n for n, v in fmu.vars.items() if v.causality == "output" and "." not in n]
    outputs = data.get("outputs", default)
    if not isinstance(outputs, list) or not outputs or not all(isinstance(o, str) for o in outputs):
        check.error("outputs", "must be a non-empty list of variable names")
        return default
    readable = [n for n, v in fmu.vars.items()
                if v.causality in ("output", "local") and v.type == "Real" and "." not in n]
    for o in outputs:
        if o not in readable:
            check.error("outputs", f"{o!r} is not a Real output or local of the FMU" + fmu.suggestions(o, readable))
    if len(set(outputs)) != len(outputs):
        check.error("outputs", "an output is listed twice")
    return [o for o in outputs if o in readable]


def _metric_outputs(value, where, outputs, check):
    if value is True:
        return list(outputs)
    if isinstance(value, list) and all(isinstance(o, str) for o in value) and value:
        for o in value:
            if o not in outputs:
                check.error(where, f"{o!r} is not among the recorded outputs ({', '.join(outputs)})")
        return [o for o in value if o in outputs]
    check.error(where, f"must be true, a list of outputs or a table of options, not {value!r}")
    return []


def _metrics(data, outputs, cases, check):
    spec = data.get("metrics", {"rms": True})
    if not isinstance(spec, dict):
        check.error("metrics", "must be a table, e.g. [metrics] rms = true")
        return {}, None
    for key in spec:
        if key not in METRICS:
            hint = difflib.get_close_matches(key, METRICS, n=1)
            check.error(f"metrics.{key}", "unknown metric" + (f" (did you mean {hint[0]!r}?)" if hint else "")
                        + f"; known: {', '.join(METRICS)}")
    metrics = {}
    for kind in ("rms", "ms", "peak"):
        value = spec.get(kind, False)
        if value is False:
            continue
        if isinstance(value, dict):
            check.unknown_keys(value, {"outputs"}, f"metrics.{kind}")
            value = value.get("outputs", True)
        metrics[kind] = _metric_outputs(value, f"metrics.{kind}", outputs, check)
    psd = spec.get("psd_peaks", False)
    if psd is not False:
        opts = dict(PSD_DEFAULTS)
        if isinstance(psd, dict):
            check.unknown_keys(psd, set(PSD_DEFAULTS) | {"outputs"}, "metrics.psd_peaks")
            opts.update({k: v for k, v in psd.items() if k in PSD_DEFAULTS})
            psd_outputs = psd.get("outputs", True)
        else:
            psd_outputs = psd
        opts["outputs"] = _metric_outputs(psd_outputs, "metrics.psd_peaks", outputs, check)
        if not isinstance(opts["count"], int) or isinstance(opts["count"], bool) or opts["count"] < 1:
            check.error("metrics.psd_peaks.count", f"must be a whole number >= 1, not {opts['count']!r}")
            opts["count"] = 1
        band = opts["band"]
        if not (isinstance(band, list) and len(band) == 2 and all(map(_number, band)) and 0 <= band[0] < band[1]):
            check.error("metrics.psd_peaks.band", f"must be [low, high] in Hz with 0 <= low < high, not {band!r}")
            opts["band"] = list(PSD_DEFAULTS["band"])
        opts["band"] = [float(b) for b in opts["band"]]
        n = opts["nperseg"]
        if not isinstance(n, int) or isinstance(n, bool) or n < 16:
            check.error("metrics.psd_peaks.nperseg", f"must be a whole number >= 16, not {n!r}")
            opts["nperseg"] = PSD_DEFAULTS["nperseg"]
        p = opts["prominence"]
        if not _number(p) or not 0 <= p < 1:
            check.error("metrics.psd_peaks.prominence",
                        f"must be a fraction in [0, 1) of the band's maximum, not {p!r}")
            opts["prominence"] = PSD_DEFAULTS["prominence"]
        opts["prominence"] = float(opts["prominence"])
        metrics["psd_peaks"] = opts
    e_metric = None
    e = spec.get("E")
    if e is not None:
        if not isinstance(e, dict) or "baseline" not in e:
            check.error("metrics.E", "must be a table with the baseline case: E = { baseline = \"leaf\" }")
        else:
            check.unknown_keys(e, {"baseline", "of", "outputs"}, "metrics.E")
            base = e["baseline"]
            if base not in cases:
                check.error("metrics.E.baseline", f"{base!r} is not a case of this sweep (cases: {', '.join(cases)})")
            elif len(cases) < 2:
                check.error("metrics.E.baseline", "E needs another case than the baseline")
            of = e.get("of", ["rms"])
            of = [of] if isinstance(of, str) else of
            if not isinstance(of, list) or not of or any(x not in E_OF for x in of):
                check.error("metrics.E.of", f"must be \"rms\", \"ms\" or a list of them, not {e.get('of')!r}")
                of = [x for x in of if x in E_OF] if isinstance(of, list) else ["rms"]
            e_outputs = _metric_outputs(e.get("outputs", True), "metrics.E.outputs", outputs, check)
            e_metric = {"baseline": base, "of": of, "outputs": e_outputs}
            for x in of:   # E is made from the per-run RMS or mean square of the same outputs
                have = metrics.setdefault(x, [])
                metrics[x] = have + [o for o in e_outputs if o not in have]
    if not metrics:
        check.error("metrics", "no metric is switched on")
    return metrics, e_metric


def _random(data, fmu, check):
    table = data.get("random")
    if table is None:
        return 0, {}
    if not isinstance(table, dict):
        check.error("random", "must be a table with samples, seed and distributions")
        return 0, {}
    samples, seed = table.get("samples"), table.get("seed")
    if not isinstance(samples, int) or isinstance(samples, bool) or samples < 1:
        check.error("random.samples", f"must be a whole number >= 1, not {samples!r}")
        samples = 0
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        check.error("random.seed", f"the draws need a seed, a whole number >= 0, not {seed!r}")
        seed = 0
    draws = {}
    for name, dist in table.items():
        if name in ("samples", "seed"):
            continue
        where = f"random.{name}"
        if not isinstance(dist, dict) or len(dist) != 1 or next(iter(dist)) not in DISTRIBUTIONS:
            check.error(where, f"must be one of {{ {' | '.join(d + ' = [...]' for d in DISTRIBUTIONS)} }}")
            continue
        kind, args = next(iter(dist.items()))
        rng = np.random.default_rng([seed, zlib.crc32(name.encode())])
        if kind == "choice":
            if not isinstance(args, list) or not args:
                check.error(f"{where}.choice", "must be a non-empty list of values")
                continue
            values = [args[int(i)] for i in rng.integers(0, len(args), samples)]
        else:
            if not (isinstance(args, list) and len(args) == 2 and all(map(_number, args))):
                check.error(f"{where}.{kind}", "must be two numbers")
                continue
            a, b = map(float, args)
            if kind == "uniform" and not a < b or kind == "loguniform" and not 0 < a < b:
                check.error(f"{where}.{kind}", f"needs low < high{' (both > 0)' if kind == 'loguniform' else ''}")
                continue
            if kind == "normal" and not b > 0:
                check.error(f"{where}.normal", "is [mean, std] with std > 0")
                continue
            raw = {"uniform": lambda: rng.uniform(a, b, samples),
                   "loguniform": lambda: np.exp(rng.uniform(math.log(a), math.log(b), samples)),
                   "normal": lambda: rng.normal(a, b, samples)}[kind]()
            values = [float(x) for x in raw]
        draws[name] = values
    return samples, draws


def _check_parameter(name, where, fmu, check):
    if name in RESERVED:
        check.error(where, f"{name!r} is a column of the results; the FMU's variable cannot be swept")
        return False
    prefix = fmu.road_prefix
    if prefix and name.startswith(prefix) and name[len(prefix):] in ROAD_FMU_VARIABLES:
        check.error(where, f"{name} is set by the [road] table (class, seeds, speed, coherence; wheelbase = L1 + L2)")
        return False
    if not fmu.settable(name):
        v = fmu.vars.get(name)
        if v is None:
            check.error(where, f"the FMU has no parameter {name!r}" + fmu.suggestions(name, fmu.parameter_names()))
        else:
            check.error(where, f"{name} is {v.causality} ({v.variability}): not a start value that a sweep can set")
        return False
    return True


def _axis(name, spec, where, fmu, check):
    raw = _values(spec, where, check, allow_calculated="." not in name)
    converted = []
    for i, value in enumerate(raw):
        at = where if len(raw) == 1 else f"{where}[{i}]"
        c = fmu.convert(name, value, at, check)
        if c is not None:
            converted.append(c)
    if len(set(map(repr, converted))) != len(converted):
        check.error(where, "a value is listed twice")
    return converted


def _require_file(check, key, file, packed_dir, what):
    """Stops at a `key` that names no file (`file` None: it must be `what`) or a missing one;
    for a missing file in `packed_dir`, says what packs it."""
    if file is None:
        check.error(key, f"must be {what}")
        check.raise_if_any()
    if not file.is_file():
        hint = " (`cargo xtask fmu` packs it)" if file.parent == packed_dir else ""
        check.error(key, f"{file} does not exist{hint}")
        check.raise_if_any()


def load(path, fmu=None, target_dir=None):
    """Reads and checks the config at `path`; returns the Plan. `fmu` overrides the config's FMU
    (or its SSP, for a config with `system`), `target_dir` the cargo target folder (default
    $CARGO_TARGET_DIR or <repo>/target)."""
    path = pathlib.Path(path).resolve()
    check = _Checker(path)
    target_dir = pathlib.Path(target_dir).resolve() if target_dir else default_target_dir()
    try:
        text = path.read_text()
    except OSError as e:
        raise ConfigError(path, [f"cannot read the config: {e.strerror}"]) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(path, [f"not valid TOML: {e}"]) from None
    check.unknown_keys(data, TOP_KEYS, "")
    name = data.get("name", path.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", name):
        check.error("name", f"must be letters, digits, '.', '_' or '-' (a folder name), not {name!r}")
        name = "sweep"
    description = data.get("description", "")
    system = None
    if "system" in data:
        if "fmu" in data:
            check.error("system", "give either fmu (one FMU) or system (an SSP), not both")
            check.raise_if_any()
        fmu_path = pathlib.Path(fmu).resolve() if fmu else resolve_system(data["system"], path, target_dir)
        _require_file(check, "system", fmu_path, target_dir / "ssp",
                      "a system name (road_truck) or a path to a .ssp file")
        loaded = _system(fmu_path, check)
        check.raise_if_any()
        md, road_md, system = loaded
    else:
        fmu_path = resolve_fmu(data, path, target_dir, fmu)
        _require_file(check, "fmu", fmu_path, target_dir / "fmu",
                      "an FMU name (VehicleCargo) or a path to a .fmu file")
        try:
            md = fmpy.read_model_description(str(fmu_path))
        except Exception as e:   # noqa: BLE001 - any reason the archive is unusable
            raise ConfigError(path, [f"fmu: {fmu_path} is not a readable FMU: {e}"]) from None
    if md.coSimulation is None:
        check.error("fmu", f"{md.modelName} has no Co-Simulation interface")
        check.raise_if_any()
    f = _Fmu(md)            # the vehicle: outputs, and parameters by their plain names
    if system:
        f.add(system["road"]["name"], road_md)
        f.road_prefix = system["road"]["name"] + "."

    experiment = md.defaultExperiment
    default_step = float(experiment.stepSize) if experiment and experiment.stepSize else 0.0025
    step = data.get("step", default_step)
    if not _number(step) or not step > 0:
        check.error("step", f"must be a number > 0 (s), not {step!r}")
        step = default_step
    step = float(step)
    outputs = _outputs(data, f, check)

    # parameters: shared axes, random draws, cases
    shared_spec = data.get("parameters", {})
    if not isinstance(shared_spec, dict):
        check.error("parameters", "must be a table of parameter = values")
        shared_spec = {}
    shared = {}
    for pname, spec in shared_spec.items():
        where = f"parameters.{pname}"
        if _check_parameter(pname, where, f, check):
            shared[pname] = _axis(pname, spec, where, f, check)
    samples, raw_draws = _random(data, f, check)
    draws = {}
    for pname, values in raw_draws.items():
        where = f"random.{pname}"
        if pname in shared:
            check.error(where, f"{pname} is also in [parameters]: sweep it one way")
            continue
        if _check_parameter(pname, where, f, check):
            conv = [f.convert(pname, v, f"{where} (sample {i})", check) for i, v in enumerate(values)]
            draws[pname] = conv
    cases_spec = data.get("cases", {DEFAULT_CASE: {}})
    if not isinstance(cases_spec, dict) or not cases_spec or not all(isinstance(c, dict) for c in cases_spec.values()):
        check.error("cases", "must be tables [cases.NAME] of parameter = values")
        cases_spec = {DEFAULT_CASE: {}}
    cases = {}
    for cname, table in cases_spec.items():
        if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", cname):
            check.error(f"cases.{cname}", "a case name is letters, digits, '.', '_' or '-'")
        axes = {}
        for pname, spec in table.items():
            where = f"cases.{cname}.{pname}"
            if not _check_parameter(pname, where, f, check):
                continue
            if pname in draws:
                check.error(where, f"{pname} is drawn in [random] for every case; a case cannot set it")
                continue
            if pname in shared and len(shared[pname]) > 1:
                check.error(where, f"{pname} is an axis of [parameters] shared by every case; a case cannot set it")
                continue
            axes[pname] = _axis(pname, spec, where, f, check)
        cases[cname] = axes

    road = _road(data, check)
    if system and road:
        prefix = f.road_prefix
        for c in road["class"]:
            if c in road_module.CLASSES:
                f.convert(prefix + "road_class", road_module.CLASSES.index(c) + 1, "road.class", check)
        for speed in road["speed"]:
            f.convert(prefix + "speed", speed, "road.speed", check)
        for seed in road["seeds"]:
            f.convert(prefix + "seed", seed, "road.seeds", check)
        if isinstance(road["coherence"], str):
            check.error("road.coherence",
                        f"{system['road']['name']} takes a correlation in [0, 1], not {road['coherence']!r}")
    metrics, e_metric = _metrics(data, outputs, list(cases), check)
    check.raise_if_any()

    bound = {}
    if system:
        bound.update(system["vehicle"]["start"])
        bound.update({f.road_prefix + n: v for n, v in system["road"]["start"].items()})

    def default_of(name):
        """What a run that does not set `name` gets: the system's binding, else the start value."""
        if name in bound:
            v = f.vars[name]
            if v.type == "Enumeration":
                return next((i.name for i in v.declaredType.items if int(i.value) == bound[name]), bound[name])
            return bound[name]
        return f.default(name)

    # column order: shared axes, drawn, then the cases' own parameters
    param_columns = {}
    for pname in itertools.chain(shared, draws, *[axes for axes in cases.values()]):
        param_columns.setdefault(pname, f.vars[pname].type)
    defaults = {pname: default_of(pname) for pname in param_columns}
    shared_axes = [p for p, vals in shared.items() if len(vals) > 1] + list(draws)

    fmu_sha = sha256_file(fmu_path)
    settings = {"fmu_sha256": fmu_sha, "step": step, "warmup": road["warmup"], "outputs": outputs,
                "metrics": metrics, "coherence": road["coherence"],
                "system": dict(system, coherence=road["coherence"]) if system else None}
    wheelbase_names = ("L1", "L2")
    runs = []
    sample_ids = list(range(samples)) if samples else [None]
    for cname, axes in cases.items():
        fixed = {p: v[0] for p, v in shared.items() if p not in axes}
        names = [p for p in fixed if len(shared[p]) > 1]
        own = {p: vals for p, vals in axes.items()}
        grid_names = names + list(own)
        grid_values = [shared[p] for p in names] + list(own.values())
        base = {p: v for p, v in fixed.items() if p not in names}
        for rclass, speed, length, sample, combo, seed in itertools.product(
                road["class"], road["speed"], road["length"], sample_ids, itertools.product(*grid_values),
                road["seeds"]):
            params = dict(base)
            params.update(zip(grid_names, combo))
            if sample is not None:
                params.update({p: vals[sample] for p, vals in draws.items()})
            calculated = {p: v.source for p, v in params.items() if isinstance(v, Calculated)}
            plain = {p: v for p, v in params.items() if not isinstance(v, Calculated)}
            wheelbase = sum(plain.get(n, default_of(n)) or 0.0 for n in wheelbase_names) if all(
                n in f.vars for n in wheelbase_names) else road_module.WHEELBASE
            if road["length_key"] == "length":
                duration = length / speed
            else:
                duration, length = length, _sig(length * speed)
            spec = {"case": cname, "params": plain, "calculated": calculated, "sample": sample,
                    "road": {"class": rclass, "speed": speed, "length": length, "seed": seed,
                             "duration": duration, "wheelbase": wheelbase}}
            spec["run_id"] = run_id(spec, settings)
            spec["steps"] = int(round((road["warmup"] + duration) / step))
            runs.append(spec)
    shortest = min(r["steps"] for r in runs) - int(round(road["warmup"] / step))
    if shortest < 2:
        check.error("road", "a run is shorter than two steps after the warm-up")
    psd = metrics.get("psd_peaks")
    if psd and psd["nperseg"] > shortest:
        check.error("metrics.psd_peaks.nperseg", f"{psd['nperseg']} samples per Welch segment, but the shortest "
                    f"run has {shortest} after the warm-up")
    if e_metric:
        _assign_baselines(runs, e_metric["baseline"], shared_axes, check)
    summary = data.get("summary")
    columns = metric_columns(metrics, e_metric)
    if summary is None:
        summary = [c for c in columns if c.startswith("E_rms.")] or [c for c in columns if c.startswith("E_")] \
            or [c for c in columns if c.startswith("rms.")] or columns
        summary = summary[:6]
    elif not isinstance(summary, list) or not all(isinstance(c, str) for c in summary):
        check.error("summary", "must be a list of metric columns")
        summary = []
    else:
        for c in summary:
            if c not in columns:
                check.error("summary", f"{c!r} is not a metric column of this sweep" + f.suggestions(c, columns))
    check.raise_if_any()
    if len({r["run_id"] for r in runs}) != len(runs):
        raise ConfigError(path, ["two runs are the same (a value repeated across cases?)"])
    return Plan(name=name, description=description, path=path, text=text, fmu_path=fmu_path,
                fmu_sha256=fmu_sha, guid=md.guid, model_name=md.modelName, settings=settings, runs=runs,
                param_columns=param_columns, defaults=defaults, shared=shared_axes, e_metric=e_metric,
                summary=summary, target_dir=target_dir,
                case_params={c: set(shared) | set(draws) | set(axes) for c, axes in cases.items()},
                layout={"vehicle": system["vehicle"]["fmu"], "road": system["road"]["fmu"]} if system else None)


def match_key(row, shared):
    """What a run shares with its baseline run: the road and the shared axes."""
    return tuple(row[c] for c in ROAD_COORDS + ("seed", "sample")) + tuple(row[p] for p in shared)


def run_coords(spec):
    r = spec["road"]
    coords = {"road_class": r["class"], "road_speed": r["speed"], "road_length": r["length"], "seed": r["seed"],
              "sample": spec["sample"]}
    coords.update(spec["params"])
    return coords


def _assign_baselines(runs, baseline, shared, check):
    """Gives every run outside the baseline case the run_id of its baseline run."""
    keys = {}
    for r in runs:
        if r["case"] == baseline:
            k = match_key(run_coords(r), shared)
            if k in keys:
                check.error("metrics.E.baseline", f"case {baseline!r} has axes of its own, so a run has several "
                            "baseline runs; give the baseline case single values")
                return
            keys[k] = r["run_id"]
    for r in runs:
        if r["case"] != baseline:
            k = match_key(run_coords(r), shared)
            if k not in keys:
                check.error("metrics.E.baseline", f"run {r['case']} {r['params']} has no baseline run in {baseline!r}")
                return
            r["baseline_id"] = keys[k]


def run_id(spec, settings):
    """A run's identity: everything that decides its numbers (and the case it belongs to)."""
    ident = {"case": spec["case"], "params": spec["params"], "calculated": spec["calculated"],
             "road": spec["road"], "settings": settings}
    text = json.dumps(ident, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]
