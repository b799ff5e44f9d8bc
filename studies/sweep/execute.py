"""Running a plan: serially in this process, on one native engine per core of this machine, or
on an existing Dask cluster.

On this machine (no scheduler) a pool of threads of this process each hands its runs to an
engine process of its own, started by its first run and kept to the end: the workers start
once, and nothing but the runs is paid for (a LocalCluster's processes took seconds to start and
to register the FMU). A run whose engine crashed is a row with its error (the thread's next run
starts a new engine). On a cluster every run is one task (`runner.run_task`), submitted with
`retries=` so that a task whose attempt raised runs again; a task whose worker died (a crash,
the OOM killer, a lost machine) is
rescheduled by the scheduler on another worker anyway (up to distributed's
`scheduler.allowed-failures`, 3 by default). At most a window of tasks is in flight, the longest
runs first, so that a sweep of any size keeps the scheduler light and the workers busy to the end.
Rows are written as part files every `batch` rows or `flush_seconds`, and once more when the
sweep ends or is interrupted; then the parts are consolidated into results.parquet.
"""
import concurrent.futures
import math
import os
import pathlib
import shutil
import sys
import tempfile
import time
import zipfile

from ..engine import program as engine_program
from .runner import FmuPlugin, Runners, execute_run, plugin_name, run_task
from .store import Store, group_columns

HERE = pathlib.Path(__file__).resolve().parent
CODE_PLUGIN = "sweep-code"
DEFAULT_RETRIES = 2


class Progress:
    """Runs done / total, the rate and the time left: one line redrawn on a terminal, else a
    line every `every` seconds. The time left is estimated from FMU steps, not runs, since the
    longest runs go first."""

    def __init__(self, runs, out, enabled=True, every=10.0):
        self.total = len(runs)
        self.steps_total = sum(r["steps"] for r in runs) or 1
        self.out, self.enabled, self.every = out, enabled, every
        self.tty = enabled and hasattr(out, "isatty") and out.isatty()
        self.began = time.perf_counter()
        self.last = self.began
        self.done = self.failed = self.steps = 0

    def line(self):
        elapsed = time.perf_counter() - self.began
        rate = self.done / elapsed if elapsed > 0 else 0.0
        step_rate = self.steps / elapsed if elapsed > 0 else 0.0
        left = (self.steps_total - self.steps) / step_rate if step_rate > 0 else float("nan")
        width = 24
        filled = int(width * self.done / self.total) if self.total else width
        failed = f", {self.failed} failed" if self.failed else ""
        return (f"sweep: [{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} runs{failed}, "
                f"{rate:.2f} runs/s, {_duration(elapsed)} elapsed, {_duration(left)} left")

    def update(self, spec, failed=False):
        self.done += 1
        self.steps += spec["steps"]
        self.failed += bool(failed)
        if not self.enabled:
            return
        now = time.perf_counter()
        if self.tty:
            print("\r" + self.line(), end="", file=self.out, flush=True)
        elif now - self.last >= self.every or self.done == self.total:
            print(self.line(), file=self.out, flush=True)
            self.last = now

    def close(self):
        if self.tty:
            print(file=self.out, flush=True)


def _duration(seconds):
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


def error_row(spec, message):
    r = spec["road"]
    row = {"run_id": spec["run_id"], "case": spec["case"], "sample": spec["sample"], "road_class": r["class"],
           "road_speed": r["speed"], "road_length": r["length"], "seed": r["seed"], "error": message}
    row.update(spec["params"])
    return row


def code_archive(directory):
    """A zip of the studies package (the sweep and the engine's client), for workers that do
    not have them."""
    package = HERE.parent
    path = pathlib.Path(directory) / "vehiclecargo_studies.zip"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(package.rglob("*.py")):
            z.write(f, f"studies/{f.relative_to(package)}")
    return path


class _Sink:
    """Collects rows and writes them as part files."""

    def __init__(self, store, batch, flush_seconds, on_row):
        self.store, self.batch, self.flush_seconds, self.on_row = store, batch, flush_seconds, on_row
        self.rows, self.last = [], time.perf_counter()
        self.written = 0
        self.kept = []          # every row of this sweep (for the report)

    def add(self, row):
        psd = row.pop("_psd", None)
        if psd is not None:
            self.store.write_psd(row["run_id"], psd)
        self.rows.append(row)
        self.kept.append(row)
        if len(self.rows) >= self.batch or time.perf_counter() - self.last >= self.flush_seconds:
            self.flush()
        if self.on_row is not None:
            self.on_row(row)

    def flush(self):
        if self.rows:
            self.store.write_part(self.rows)
            self.written += len(self.rows)
            self.rows = []
        self.last = time.perf_counter()


def _local(plan, settings, todo, sink, progress, workers, clock):
    """The runs on `workers` threads of this process (1: serially, in this thread), each with its
    own engine (Runners are per thread). `clock["runs"]` is when the first run was handed out."""
    tmp = tempfile.mkdtemp(prefix="sweep-local-")
    try:
        Runners.extract(plan.fmu_path, tmp, plan.layout)
        runners = Runners(tmp, plan.layout)
        if any(spec.get("fault") for spec in todo):
            raise ValueError("fault injection needs a Dask worker (it kills the process)")
        try:
            clock["runs"] = time.perf_counter()
            if workers == 1:
                for spec in todo:
                    _collect(spec, execute_run(runners, settings, spec), sink, progress)
                return
            with concurrent.futures.ThreadPoolExecutor(workers, thread_name_prefix="sweep") as pool:
                futures = {pool.submit(execute_run, runners, settings, spec): spec for spec in todo}
                try:
                    for done in concurrent.futures.as_completed(futures):
                        _collect(futures[done], done.result(), sink, progress)
                except BaseException:
                    for fut in futures:
                        fut.cancel()
                    raise
        finally:
            runners.close()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _collect(spec, row, sink, progress):
    progress.update(spec, failed=row["error"] is not None)
    sink.add(row)


def _client(scheduler, workers):
    """(client, owned, info)."""
    from distributed import Client
    if isinstance(scheduler, str):
        client = Client(scheduler, timeout="30s")
        owned = True
    else:
        client, owned = scheduler, False
    wanted = workers or 1
    client.wait_for_workers(wanted, timeout=120)
    info = client.scheduler_info()
    threads = sum(w.get("nthreads", 1) for w in info.get("workers", {}).values())
    address = client.scheduler.address if client.scheduler is not None else scheduler
    return client, owned, {"mode": f"cluster {address}", "workers": len(info["workers"]), "threads": threads}


def _dask(plan, settings, todo, sink, progress, scheduler, workers, upload, retries, window, info, clock):
    from distributed import as_completed
    from distributed.diagnostics.plugin import SchedulerUploadFile, UploadFile
    client, owned, got = _client(scheduler, workers)
    info.update(got)
    tmp = tempfile.mkdtemp(prefix="sweep-code-")
    futures = {}
    try:
        if upload:   # the scheduler unpickles the tasks too, so it needs the code as well
            archive = str(code_archive(tmp))
            client.register_plugin(SchedulerUploadFile(archive), name=CODE_PLUGIN)
            client.register_plugin(UploadFile(archive), name=CODE_PLUGIN)
        engine_bytes = pathlib.Path(engine_program()).read_bytes() if upload and settings["driver"] == "native" else None
        client.register_plugin(FmuPlugin(plan.fmu_path.read_bytes(), plan.fmu_sha256, plan.layout, engine_bytes),
                               name=plugin_name(plan.fmu_sha256))
        window = window or max(16, 8 * info.get("threads", info["workers"]))
        clock["runs"] = time.perf_counter()
        pending = iter(todo)
        queue = as_completed()

        def submit_next():
            spec = next(pending, None)
            if spec is None:
                return False
            fut = client.submit(run_task, settings, spec, key=f"sweep-{plan.name}-{spec['run_id']}",
                                retries=retries, pure=False)
            futures[fut.key] = (fut, spec)
            queue.add(fut)
            return True

        for _ in range(window):
            if not submit_next():
                break
        for fut in queue:   # as they finish
            _, spec = futures.pop(fut.key)
            try:
                row = fut.result()
            except Exception as exc:   # noqa: BLE001 - the retries are spent: record it, go on
                row = error_row(spec, f"{type(exc).__name__}: {exc}")
            fut.release()
            progress.update(spec, failed=row["error"] is not None)
            sink.add(row)
            submit_next()
    finally:
        for fut, _ in futures.values():
            fut.cancel()
        try:   # someone else's cluster: leave it as it was
            client.unregister_worker_plugin(plugin_name(plan.fmu_sha256))
        except Exception:   # noqa: BLE001 - the cluster may be going down already
            pass
        if owned:
            client.close()
        shutil.rmtree(tmp, ignore_errors=True)


def execute(plan, scheduler=None, workers=None, resume=False, serial=False, progress=True, batch=50,
            flush_seconds=10.0, retries=DEFAULT_RETRIES, window=None, upload=None, faults=None, on_row=None,
            out=None, driver="native", began=None):
    """Runs the plan's runs (those without a result, with `resume`) and consolidates the results.

    scheduler: None for this machine, `workers` engines at once (default: every core); a
    "tcp://host:port" address of an existing scheduler (then `workers` is how many workers to
    wait for, default 1), or a distributed.Client. serial: one engine in this thread. upload:
    send the sweep code to the workers (default: when `scheduler` is an address). faults:
    {run_id: {"kill_once": marker path}}, fault injection for the tests (a cluster only).
    on_row: called with every row as it arrives (the tests interrupt a sweep with it). began:
    the time.time() the sweep's command started this process at (default: now), from which its
    start is counted.

    Returns a dict: table (results.parquet as a DataFrame), executed, skipped, failed, seconds
    (of the runs), interrupted, info (mode and workers), dropped (stale rows left out of
    results), clock (seconds of start, runs and write).
    """
    out = out or sys.stderr
    started = time.perf_counter() - (time.time() - began if began is not None else 0.0)
    store = Store(plan)
    if resume:
        done = store.done_ids()
        todo = [r for r in plan.runs if r["run_id"] not in done]
    else:
        removed = store.clear()
        if removed:
            print(f"sweep: removed {removed} earlier result file(s) of {plan.name} (--resume keeps them)", file=out)
        todo = list(plan.runs)
    skipped = len(plan.runs) - len(todo)
    todo.sort(key=lambda r: -r["steps"])      # longest first: no long run left for the end
    if faults:
        todo = [dict(r, fault=faults[r["run_id"]]) if r["run_id"] in faults else r for r in todo]
    if upload is None:
        upload = isinstance(scheduler, str)
    print(f"sweep: {plan.name}: {len(plan.runs)} runs, {skipped} already done, {len(todo)} to run "
          f"({plan.fmu_path.name}, results in {plan.out_dir})", file=out, flush=True)
    sink = _Sink(store, batch, flush_seconds, on_row)
    bar = Progress(todo, out, enabled=progress)
    interrupted = False
    info = {"mode": "nothing to run", "workers": 0, "driver": driver, "method": plan.settings.get("method", "time")}
    # What the workers need besides the run's identity (none of it changes a run's numbers).
    settings = dict(plan.settings, driver=driver, units=plan.units)
    clock = {"runs": time.perf_counter()}
    try:
        if todo:
            if serial or scheduler is None:
                n = 1 if serial else workers or os.cpu_count() or 1
                info.update({"mode": "serial" if serial else "local engines", "workers": n})
                _local(plan, settings, todo, sink, bar, n, clock)
            else:
                _dask(plan, settings, todo, sink, bar, scheduler, workers, upload, retries, window, info, clock)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
        ran = time.perf_counter()
        sink.flush()
    seconds = ran - clock["runs"]
    table, dropped = store.consolidate()
    failed = sum(1 for r in sink.kept if r.get("error") is not None)
    report = {"table": table, "executed": len(sink.kept), "skipped": skipped, "failed": failed,
              "seconds": seconds, "interrupted": interrupted, "info": info, "dropped": dropped,
              "rows": sink.kept}
    store.write_meta({"last_sweep": {k: v for k, v in report.items() if k not in ("table", "rows")}})
    report["clock"] = {"start": clock["runs"] - started, "runs": seconds, "write": time.perf_counter() - ran}
    return report


# --- what is printed at the end -----------------------------------------------------------------

def timing_text(report, build_seconds=None, floor=None, floor_seconds=None):
    """The summary's timing lines: the runs, what the time inside them went to, the throughput
    (against the native floor, when measured) and where the command's wall time went (the
    floor's measurement, `floor_seconds`, apart: the command is compared without it)."""
    rows = [r for r in report["rows"] if r.get("wall_s") is not None]
    info = report["info"]
    lines = []
    if report["executed"]:
        rate = report["executed"] / report["seconds"] if report["seconds"] > 0 else float("nan")
        lines.append(f"sweep: {report['executed']} runs in {report['seconds']:.1f} s ({rate:.2f} runs/s, "
                     f"{info['mode']}, {info['workers']} worker{'s' if info['workers'] != 1 else ''})"
                     + (f", {report['failed']} failed" if report["failed"] else ""))
    if rows and info.get("method") == "spectral":
        engine = sum(r["engine_s"] or 0.0 for r in rows)
        lines.append(f"sweep: spectral, no time steps: {1e3 * engine / len(rows):.2f} ms a run in the engine "
                     "(a linearization's transfers are computed once per engine and reused by its other runs)")
    elif rows:
        total = sum(r["wall_s"] for r in rows)
        parts = {k: sum(r[k] for r in rows) for k in ("road_s", "fmu_s", "metrics_s")}
        steps = sum(r["steps"] for r in rows)
        lines.append(f"sweep: time in the runs {total:.1f} s: FMU {100 * parts['fmu_s'] / total:.0f} % "
                     f"({1e6 * parts['fmu_s'] / steps:.2f} us per step), road {100 * parts['road_s'] / total:.0f} %, "
                     f"metrics {100 * parts['metrics_s'] / total:.0f} %")
    command = sum(report["clock"].values()) + (build_seconds or 0.0)
    if info.get("method") != "spectral":
        lines += throughput_lines(report, floor, command if build_seconds is not None else None)
    lines.append(clock_text(report, build_seconds, floor_seconds))
    return "\n".join(lines)


def clock_text(report, build_seconds=None, floor_seconds=None):
    """Where the command's wall time went: the build (by `cargo xtask sweep`, when it says),
    the start (this process, the config's check, extracting the FMU), the runs, the writing and
    the floor's measurement (with --floor)."""
    c = report["clock"]
    parts = ([("build", build_seconds)] if build_seconds is not None else []) + \
        [("start", c["start"]), ("runs", c["runs"]), ("write", c["write"])] + \
        ([("floor", floor_seconds)] if floor_seconds is not None else [])
    total = sum(v for _, v in parts)
    return f"sweep: wall time {total:.1f} s: " + ", ".join(f"{k} {v:.1f} s" for k, v in parts)


def measure_floor(plan, settings, todo, workers, repeats=3):
    """The native floor of the sweep's steps, measured now: µs a step of its longest run in one
    engine alone (the best of `repeats`, the road already generated), then in `workers` engines
    at once. Returns (alone, together) or None when there is nothing to time."""
    from ..engine import Case, Engine
    from .runner import road_case
    if not todo or settings.get("system") or settings["driver"] != "native":
        return None
    spec = max(todo, key=lambda r: r["steps"])
    tmp = tempfile.mkdtemp(prefix="sweep-floor-")
    engines = []
    try:
        Runners.extract(plan.fmu_path, tmp, plan.layout)
        n = int(round((settings["warmup"] + spec["road"]["duration"]) / settings["step"]))
        case = Case(id="floor", step=settings["step"], steps=n, outputs=settings["outputs"],
                    inputs=road_case(settings, spec))
        engines = [Engine(pathlib.Path(tmp) / "vehicle") for _ in range(workers)]

        def best(engine):
            return min(engine.run(case)["seconds"] for _ in range(repeats + 1)) / n * 1e6

        alone = best(engines[0])
        with concurrent.futures.ThreadPoolExecutor(workers) as pool:
            together = max(pool.map(best, engines))
        return alone, together
    finally:
        for engine in engines:
            engine.close()
        shutil.rmtree(tmp, ignore_errors=True)


def throughput_lines(report, floor=None, command=None):
    """The sweep's FMU steps per second against the native step loop's: the engine's own time
    inside the runs (its stepping loop, the road, the reductions) gives its cost per step. With
    `floor` (measure_floor's), the sweep's runs and its whole command against the native floor:
    its steps at the cost of one engine alone, spread over the workers."""
    rows = [r for r in report["rows"] if r.get("engine_s") is not None and r.get("error") is None]
    if not rows or report["seconds"] <= 0:
        return []
    steps = sum(r["steps"] for r in rows)
    engine = sum(r["engine_s"] for r in rows)
    workers = max(1, report["info"].get("threads", report["info"]["workers"]))
    lines = [f"sweep: {steps:,} FMU steps in {report['seconds']:.1f} s of runs: "
             f"{steps / report['seconds'] / 1e6:.2f} M steps/s; inside the runs the engine took "
             f"{1e6 * engine / steps:.3f} us a step on {workers} worker{'s' if workers != 1 else ''}"]
    if floor is not None:
        alone, together = floor
        native = steps * alone * 1e-6 / workers
        whole = f", the command {command / native:.2f} x" if command else ""
        lines.append(f"sweep: native floor measured now: {alone:.3f} us a step alone, {together:.3f} us with "
                     f"{workers} at once; {native:.1f} s for these steps on {workers}: the runs took "
                     f"{report['seconds'] / native:.2f} x it{whole}")
    return lines


def summary_text(report, plan, limit=60):
    """A markdown table of the config's summary columns: mean ± std over the seeds."""
    table = report["table"]
    if table.empty or not plan.summary:
        return ""
    ok = table[table["error"].isna()]
    cols = [c for c in plan.summary if c in ok]
    if cols and all(c.startswith("E_") for c in cols) and plan.e_metric:
        ok = ok[ok["case"] != plan.e_metric["baseline"]]      # E of the baseline is not defined
    if ok.empty:
        return ""
    keys = [k for k in group_columns(plan) if k in ok and ok[k].nunique(dropna=False) > 1]
    keys = ["case"] + [k for k in keys if k != "case"]
    grouped = ok.groupby(keys, dropna=False, sort=False)
    head = keys + ["seeds"] + [f"{c} [%]" if c.startswith("E_") else c for c in cols]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i, (key, g) in enumerate(grouped):
        if i == limit:
            lines.append(f"(… {grouped.ngroups - limit} more rows in summary.csv)")
            break
        key = dict(zip(keys, key if isinstance(key, tuple) else (key,)))
        sets = plan.case_params.get(g["case"].iloc[0], set())
        cells = ["·" if k in plan.param_columns and k not in sets else f"{v:g}" if isinstance(v, float) else str(v)
                 for k, v in key.items()] + [str(len(g))]
        for c in cols:
            vals = g[c].dropna()
            if vals.empty:
                cells.append("–")
            elif c.startswith("E_"):
                spread = f" ± {100 * vals.std(ddof=1):.1f}" if len(vals) > 1 else ""
                cells.append(f"{100 * vals.mean():+.1f}{spread}")
            else:
                cells.append(f"{vals.mean():.4g}" + (f" ± {vals.std(ddof=1):.2g}" if len(vals) > 1 else ""))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
