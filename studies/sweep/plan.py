"""The plan of a sweep: `load` checks a config (config.py documents the format) and expands it into runs.

load reads the TOML, has the model read (model.py) and every table checked (axes.py,
experiment.py), raising one ConfigError with all the problems before anything runs, then
builds the Plan: one run per case x its axes x the shared axes x the random samples x road
class x speed x length x seed, each with a run_id that hashes everything deciding its numbers
(so a resumed sweep knows what is done) and, with E, the run_id of its baseline run (the run of
the baseline case that shares its road and shared axes: match_key).
"""
import dataclasses
import hashlib
import itertools
import json
import os
import pathlib
import re
import tomllib


from .axes import _parameters
from .experiment import _metrics, _outputs, _road, _system_road
from .model import read_model, sha256_file
from .terms import (METHODS, ROAD_COORDS, TIME_ONLY_METRICS, TOP_KEYS, Calculated, ConfigError, _Checker, _number,
                    _sig)

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent.parent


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
    units: dict = dataclasses.field(default_factory=dict)   # output -> its unit (PSD export in g²/Hz)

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
    for kind in ("grms", "band_rms"):
        cols += [f"{kind}.{o}" for o in metrics.get(kind, {}).get("outputs", [])]
    for kind in ("awz", "vdv", "lift_off"):
        cols += [f"{kind}.{o}" for o in metrics.get(kind, [])]
    if e_metric:
        cols += [f"E_{of}.{o}" for of in e_metric["of"] for o in e_metric["outputs"]]
    return cols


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
    fmu_path, f, system = read_model(data, path, target_dir, fmu, check)
    md = f.md

    experiment = md.defaultExperiment
    default_step = float(experiment.stepSize) if experiment and experiment.stepSize else 0.0025
    step = data.get("step", default_step)
    if not _number(step) or not step > 0:
        check.error("step", f"must be a number > 0 (s), not {step!r}")
        step = default_step
    step = float(step)
    outputs = _outputs(data, f, check)

    shared, samples, draws, cases = _parameters(data, f, check)
    road = _road(data, check)
    if system and road:
        _system_road(road, f, system, check)
    units = {o: f.unit(o) for o in outputs}
    metrics, e_metric = _metrics(data, outputs, list(cases), check, units)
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
    param_columns: dict[str, str] = {}
    for pname in itertools.chain(shared, draws, *[axes for axes in cases.values()]):
        param_columns.setdefault(pname, f.vars[pname].type)
    defaults = {pname: default_of(pname) for pname in param_columns}
    shared_axes = [p for p, vals in shared.items() if len(vals) > 1] + list(draws)

    method = data.get("method", "time")
    if method not in METHODS:
        check.error("method", f"must be one of {', '.join(METHODS)}, not {method!r}")
    spectral = method == "spectral"
    if spectral and system:
        check.error("system", "method = \"spectral\" takes the road crate's stationary random road; a system's road "
                    "FMU is a time series (and may carry discrete obstacles): run it with method = \"time\"")
    for kind in TIME_ONLY_METRICS if spectral else ():
        if kind in metrics:
            check.error(f"metrics.{kind}", "method = \"spectral\" has no time series to take it from (a stationary "
                        "Gaussian response has no peak or fraction of time of its own): run it with method = \"time\"")
    fmu_sha = sha256_file(fmu_path)
    settings = {"fmu_sha256": fmu_sha, "step": step, "warmup": road["warmup"], "outputs": outputs,
                "metrics": metrics, "coherence": road["coherence"],
                "system": dict(system, coherence=road["coherence"]) if system else None}
    if spectral:   # only then: a time-domain sweep's run ids stay those of before
        settings["method"] = method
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
            wheelbase = sum(plain.get(n, default_of(n)) or 0.0 for n in wheelbase_names)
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
    if spectral:
        nonlinear = sorted({r["case"] for r in runs if r["params"].get("modelType") in ("nonlinear", 2)})
        for cname in nonlinear:
            check.error(f"cases.{cname}" if cname in data.get("cases", {}) else "parameters.modelType",
                        f"case {cname!r} runs the nonlinear mode (modelType = nonlinear), which method = \"spectral\" "
                        "cannot do (lift-off and gas laws have no transfer function): run it with method = \"time\"")
    shortest = min(r["steps"] for r in runs) - int(round(road["warmup"] / step))
    if shortest < 2:
        check.error("road", "a run is shorter than two steps after the warm-up")
    for kind in ("psd_peaks", "grms", "band_rms", "psd"):
        if kind in metrics and metrics[kind]["nperseg"] > shortest:
            check.error(f"metrics.{kind}.nperseg", f"{metrics[kind]['nperseg']} samples per Welch segment, but the "
                        f"shortest run has {shortest} after the warm-up")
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
                summary=summary, target_dir=target_dir, units=units,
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
