"""The worker side: one native run engine (or, to cross-check, one fmpy FMU2Slave) per FMU and
worker thread, reused between runs (fmi2Reset).

`FmuPlugin` (a Dask WorkerPlugin) carries the FMU archive and the engine program themselves, so
a worker on another machine needs no copy of them: at setup it extracts the archive into the
worker's local directory (a worker that joins later or is restarted after a crash gets the
same). A task, `run_task(settings, spec)`, finds the worker's runners and returns one result row.

The native path (the default) hands the whole run to the engine (studies/engine.py): the road of
the Rust road crate, the stepping loop and the metrics run there, and only the answer's numbers
come back. The fmpy path (`--fmpy`) steps the FMU from here with fmpy's own FMU2Slave, as a user of
fmpy would, on the same road (written out by the engine), and computes the metrics with numpy: the
cross-check of the native path against fmpy, row for row (fmu-tests/test_sweep.py).
"""
import os
import pathlib
import shutil
import signal
import socket
import tempfile
import threading
import time
import zipfile
from typing import Any

import fmpy
import numpy as np
from fmpy.fmi2 import FMU2Slave

from ..engine import Case, Engine, EngineError, Road, read_f64
from .metrics import engine_request, native_metrics, psd_table, run_metrics

INPUTS = ("q1", "q2", "q3", "q4")
_PLUGINS: dict[str, Any] = {}          # fmu sha256 -> the FmuPlugin set up in this worker process


class FmuError(RuntimeError):
    """A start value the FMU cannot take, or a call of the fmpy path that the FMU refused."""


def value_of(variable, value):
    """`value` as the Python type of `variable`'s fmi2 type; an Enumeration also by item name."""
    if variable.type == "Enumeration" and isinstance(value, str):
        items = {item.name: int(item.value) for item in variable.declaredType.items}
        if value not in items:
            raise FmuError(f"{variable.name}: no item {value!r} (items: {', '.join(items)})")
        return items[value]
    return {"Real": float, "Integer": int, "Enumeration": int, "Boolean": bool, "String": str}[variable.type](value)


class Runner:
    """fmpy's FMU2Slave of an extracted FMU, run after run (fmi2Reset between runs; a new instance
    when reset fails): the fmpy path's stepping loop."""

    def __init__(self, unzipdir, instance_name="sweep"):
        self.dir, self.name = str(unzipdir), instance_name
        md = fmpy.read_model_description(self.dir)
        self.variables = {v.name: v for v in md.modelVariables}
        self.guid, self.identifier = md.guid, md.coSimulation.modelIdentifier
        self.slave: Any = None         # fmpy's FMU2Slave; None once closed
        self.runs = 0                  # runs on the current instance
        self.busy = threading.Lock()   # held by a run: close() waits for it
        self._instantiate()

    def _instantiate(self):
        self.slave = FMU2Slave(guid=self.guid, unzipDirectory=self.dir, modelIdentifier=self.identifier,
                               instanceName=self.name)
        self.slave.instantiate()
        self.runs = 0

    def close(self):
        """Frees the instance (and unloads the library), after the run in progress if any."""
        with self.busy:
            slave, self.slave = self.slave, None
            if slave is not None:
                slave.freeInstance()

    def _refs(self, names):
        return [self.variables[n].valueReference for n in names]

    def _set(self, values):
        """Each start value with its type's setter."""
        setters = {"Real": "setReal", "Integer": "setInteger", "Enumeration": "setInteger",
                   "Boolean": "setBoolean", "String": "setString"}
        for name, value in values.items():
            v = self.variables[name]
            getattr(self.slave, setters[v.type])([v.valueReference], [value_of(v, value)])

    def simulate(self, params, calculated, u, step, outputs, inputs=INPUTS):
        """(rows, copied, initial): rows[k] = outputs after step k, over which u[k] (the values
        of `inputs`) is held; u[0] is also the input at initialization (so VehicleCargo starts
        at equilibrium for it). copied holds the values that `calculated` ({parameter:
        calculated parameter}) copied at initialization, initial the outputs after it.

        The call sequence is that of fmpy.simulate_fmu and conftest.run_fmu (t summed step by
        step as fmpy sums it), preceded by fmi2Reset from the second run on."""
        with self.busy:
            if self.slave is None:
                raise FmuError("the instance was freed (the sweep's plugin was removed)")
            if self.runs:
                try:
                    self.slave.reset()
                except Exception:      # noqa: BLE001 - fmpy raises a plain Exception on a refused call
                    self.slave.freeInstance()
                    self._instantiate()
            self.runs += 1
            slave, ins, outs = self.slave, self._refs(inputs), self._refs(outputs)
            t, where = 0.0, "in initialization"
            try:
                self._set(params)
                slave.setupExperiment(startTime=0.0)
                slave.enterInitializationMode()
                copied = {}
                for name, source in calculated.items():
                    copied[name] = slave.getReal(self._refs([source]))[0]
                    slave.setReal(self._refs([name]), [copied[name]])
                slave.setReal(ins, [float(x) for x in u[0]])
                slave.exitInitializationMode()
                initial = np.array(slave.getReal(outs))
                rows = np.empty((len(u), len(outputs)))
                for k, held in enumerate(np.asarray(u, float).tolist()):
                    where = f"at t = {t:.6g} s"
                    slave.setReal(ins, held)
                    slave.doStep(t, step)
                    t += step
                    rows[k] = slave.getReal(outs)
                slave.terminate()
            except FmuError:
                raise
            except Exception as error:   # noqa: BLE001 - fmpy raises FMICallException or a plain Exception
                raise FmuError(f"fmpy, {where}: {error}") from None
            return rows, copied, initial


def road_case(settings, spec):
    """The run's road: the road crate's, with the [road] table's class, seed, speed, coherence
    and the run's wheelbase."""
    r = spec["road"]
    coherence = settings["coherence"]
    return Road(r["class"], int(r["seed"]), float(r["speed"]),
                coherence if isinstance(coherence, str) else float(coherence or 0.0),
                float(r["wheelbase"]))


def typed_starts(variables, params):
    """(kind, name, value) start values for the engine, typed by the modelDescription."""
    starts: list[tuple[str, str, Any]] = []
    for name, value in params.items():
        v = variables[name]
        if v.type == "String":
            raise FmuError(f"{name}: the engine sets no String start values")
        kind = "integer" if v.type == "Enumeration" else v.type.lower()
        starts.append((kind, name, value_of(v, value)))
    return starts


def road_fmu_inputs(runners, n, step, start, outputs):
    """A file of the (n, 4) road of a road FMU (RoadProfile of an SSP system), run by its own
    engine: its outputs at t_0 .. t_n-1, each held over the vehicle's step k as libcosim holds a
    connection. `start` is a tuple of (name, value) start values, `outputs` the road outputs in
    the vehicle's input order. One file per road and worker thread (runs on one road differ only
    in parameters)."""
    key = ("road-fmu", n, step, start, outputs)
    path = runners.cached_inputs.get(key)
    if path is None:
        path = runners.scratch(f"road-fmu-{len(runners.cached_inputs)}.f64")
        series = path + ".series"
        case = Case(id="road", step=step, steps=n - 1, outputs=list(outputs), inputs=None,
                    starts=typed_starts(runners.variables("road"), dict(start)), write_series=series)
        answer = runners.engine("road").run(case)
        u = np.vstack([np.asarray(answer["initial"])[None, :], read_f64(series, len(outputs))])
        u.astype("<f8").tofile(path)
        runners.cached_inputs[key] = path
    return path


def crate_road_inputs(runners, settings, spec, n, step):
    """(n, 4) inputs of the road crate's road for the fmpy path, as the engine holds them (it
    writes them out while running the first case on that road)."""
    road = road_case(settings, spec)
    key = ("crate", road, n, step)
    if key not in runners.cached_inputs:
        path = runners.scratch(f"road-{len(runners.cached_inputs)}.f64")
        runners.engine("vehicle").run(Case(id="road", step=step, steps=n, outputs=[settings["outputs"][0]],
                                           inputs=road, write_inputs=path))
        u = read_f64(path, 4)
        u.setflags(write=False)
        runners.cached_inputs[key] = u
    return runners.cached_inputs[key]


def road_fmu_start(system, spec):
    """The road FMU's start values for a run: the system's bindings, then the [road] table's
    class, seed, speed, wheelbase and coherence, then the run's prefixed parameters."""
    road, r = system["road"], spec["road"]
    start = dict(road["start"])
    start.update({"road_class": "ABCDEFGH".index(r["class"]) + 1, "seed": r["seed"], "speed": r["speed"],
                  "wheelbase": r["wheelbase"], "lr_correlation": float(system["coherence"] or 0.0)})
    prefix = road["name"] + "."
    start.update({k[len(prefix):]: v for k, v in spec["params"].items() if k.startswith(prefix)})
    return tuple(sorted(start.items()))


def vehicle_params(settings, spec):
    """The vehicle's start values: a system's bindings first, then the run's own parameters."""
    system = settings.get("system")
    if not system:
        return spec["params"]
    params = dict(system["vehicle"]["start"])
    params.update({k: v for k, v in spec["params"].items() if "." not in k})
    return params


def execute_run(runners, settings, spec):
    """One run: its road, the FMU, the metrics; returns the result row (a flat dict). `runners`
    are the Runners of this thread; settings["driver"] is "native" (default) or "fmpy"."""
    began = time.perf_counter()
    r = spec["road"]
    step, warmup = settings["step"], settings["warmup"]
    system = settings.get("system")
    n = int(round((warmup + r["duration"]) / step))
    skip = int(round(warmup / step))
    native = settings.get("driver", "native") == "native"
    error = inputs = None
    try:
        if system:
            inputs = road_fmu_inputs(runners, n, step, road_fmu_start(system, spec), tuple(system["road"]["outputs"]))
            if not native:
                inputs = read_f64(inputs, 4)
        elif native:
            inputs = road_case(settings, spec)
        else:
            inputs = crate_road_inputs(runners, settings, spec, n, step)
    except (FmuError, EngineError) as e:
        error = f"road: {e}"
    road_done = time.perf_counter()
    row = {"run_id": spec["run_id"], "case": spec["case"], "sample": spec["sample"],
           "road_class": r["class"], "road_speed": r["speed"], "road_length": r["length"], "seed": r["seed"]}
    row.update(spec["params"])
    params = vehicle_params(settings, spec)
    metrics = None
    instance_run = engine_s = None
    # What the engine spent of its call on the road and on the metrics (it makes and reduces
    # both itself): counted there, not as FMU time.
    engine_road = engine_metrics = 0.0
    if error is None:
        try:
            if native:
                case = Case(id=spec["run_id"], step=step, steps=n, outputs=settings["outputs"], inputs=inputs,
                            skip=skip, starts=typed_starts(runners.variables("vehicle"), params),
                            copies=list(spec["calculated"].items()), spectral=settings.get("method") == "spectral",
                            **engine_request(settings["metrics"]))
                answer = runners.engine("vehicle").run(case)
                row.update(answer["copied"])
                instance_run, engine_s = answer["instance_run"], answer["seconds"]
                engine_road, engine_metrics = answer["road_seconds"], answer["metrics_seconds"]
            else:
                runner = runners.vehicle()
                y, copied, _ = runner.simulate(params, spec["calculated"], inputs, step, settings["outputs"])
                row.update(copied)
                instance_run = runner.runs
        except (FmuError, EngineError) as e:
            error = str(e)
    fmu_done = time.perf_counter()
    if error is None:
        if native:
            metrics = native_metrics(answer, settings["metrics"])
            psd = psd_table(answer, settings["metrics"], settings.get("units", {}))
            if psd is not None:
                row["_psd"] = psd
        else:
            metrics = run_metrics(y[skip:], settings["outputs"], settings["metrics"], step)
        row.update(metrics)
    done = time.perf_counter()
    row.update({"steps": n, "wall_s": done - began, "road_s": road_done - began + engine_road,
                "fmu_s": fmu_done - road_done - engine_road - engine_metrics,
                "metrics_s": done - fmu_done + engine_metrics, "engine_s": engine_s,
                "worker": f"{socket.gethostname()}:{os.getpid()}", "instance_run": instance_run, "error": error})
    return row


class Runners:
    """Per thread, for each FMU of an extracted archive (a .fmu, or an SSP's vehicle and road
    FMUs): a native engine and an fmpy Runner, each created by the thread's first use; and the
    road inputs this thread wrote or read (`cached_inputs`)."""

    def __init__(self, folder, layout=None, engine=None):
        self.folder = pathlib.Path(folder)
        self.layout = layout
        self.engine_program = engine
        self.lock = threading.Lock()
        self.by_thread = {}
        self.md_variables = {}
        self.local = threading.local()

    @staticmethod
    def extract(archive, folder, layout=None):
        """Extracts a .fmu (layout None) or an SSP and its FMUs into folder/vehicle, folder/road."""
        folder = pathlib.Path(folder)
        if layout is None:
            fmpy.extract(str(archive), str(folder / "vehicle"))
            return
        with zipfile.ZipFile(archive) as z:
            for kind in ("vehicle", "road"):
                target = folder / f"{kind}.fmu"
                target.write_bytes(z.read(layout[kind]))
                fmpy.extract(str(target), str(folder / kind))

    @property
    def cached_inputs(self):
        if not hasattr(self.local, "inputs"):
            self.local.inputs = {}
        return self.local.inputs

    def scratch(self, name):
        """A path for this thread's files, in the extracted archive's folder."""
        folder = self.folder / f"scratch-{threading.get_ident()}"
        folder.mkdir(exist_ok=True)
        return str(folder / name)

    def _get(self, kind, make):
        key = (threading.get_ident(), kind)
        with self.lock:
            if key not in self.by_thread:
                self.by_thread[key] = make()
            return self.by_thread[key]

    def variables(self, kind):
        """{name: ScalarVariable} of the FMU `kind` (vehicle or road)."""
        with self.lock:
            if kind not in self.md_variables:
                md = fmpy.read_model_description(str(self.folder / kind))
                self.md_variables[kind] = {v.name: v for v in md.modelVariables}
            return self.md_variables[kind]

    def engine(self, kind):
        """This thread's native engine of the FMU `kind` ("vehicle" or, in a system, "road")."""
        self._check(kind)
        return self._get(("engine", kind), lambda: Engine(self.folder / kind, self.engine_program))

    def vehicle(self):
        """This thread's fmpy Runner of the vehicle FMU."""
        return self._get("vehicle", lambda: Runner(self.folder / "vehicle",
                                                   instance_name=f"sweep-vehicle-{os.getpid()}-{len(self.by_thread)}"))

    def _check(self, kind):
        if kind == "road" and self.layout is None:
            raise RuntimeError("this archive is a single FMU: it has no road FMU")

    def close(self):
        with self.lock:
            for runner in self.by_thread.values():
                runner.close()
            self.by_thread.clear()


# --- Dask ----------------------------------------------------------------------------------------

def plugin_name(fmu_sha256):
    return f"sweep-fmu-{fmu_sha256[:16]}"


try:
    from distributed import WorkerPlugin
except ImportError:   # the serial mode needs no Dask
    WorkerPlugin = object  # type: ignore[misc,assignment]


class FmuPlugin(WorkerPlugin):
    """Ships the archive (the FMU, or the SSP with its FMUs) to every worker, extracts it once
    there and keeps the Runners per worker thread. `engine_bytes`, the engine program, is
    shipped to workers on other machines; local ones run $VEHICLECARGO_ENGINE."""

    def __init__(self, archive_bytes, sha256, layout=None, engine_bytes=None):
        self.archive_bytes = archive_bytes
        self.sha256 = sha256
        self.layout = layout
        self.engine_bytes = engine_bytes
        self.name = plugin_name(sha256)
        self.dir = None
        self.runners = None

    def __getstate__(self):
        return {"archive_bytes": self.archive_bytes, "sha256": self.sha256, "layout": self.layout,
                "engine_bytes": self.engine_bytes, "name": self.name}

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.dir = self.runners = None

    def setup(self, worker):
        base = getattr(worker, "local_directory", None) or tempfile.gettempdir()
        self.dir = tempfile.mkdtemp(prefix="sweep-fmu-", dir=base)
        archive = pathlib.Path(self.dir) / "archive"
        archive.write_bytes(self.archive_bytes)
        Runners.extract(archive, self.dir, self.layout)
        engine = None
        if self.engine_bytes is not None:
            engine = pathlib.Path(self.dir) / "engine"
            engine.write_bytes(self.engine_bytes)
            engine.chmod(0o755)
        self.runners = Runners(self.dir, self.layout, engine=str(engine) if engine else None)
        _PLUGINS[self.sha256] = self

    def teardown(self, worker):
        """Frees the instances and removes the files, in a thread of its own: a cancelled run may
        still be stepping (Dask cannot stop a running task), and the worker's event loop must not
        wait for it."""
        _PLUGINS.pop(self.sha256, None)
        runners, folder = self.runners, self.dir
        if getattr(getattr(worker, "status", None), "name", "running") != "running":
            folder = None    # the worker is closing: it removes its local directory itself

        def close():
            if runners is not None:
                runners.close()
            if folder:
                shutil.rmtree(folder, ignore_errors=True)

        threading.Thread(target=close, name=f"{self.name}-teardown", daemon=True).start()


def _worker_runners(sha256):
    plugin: Any = _PLUGINS.get(sha256)
    if plugin is None:
        from distributed import get_worker
        plugin = get_worker().plugins.get(plugin_name(sha256))
        if plugin is None:
            raise RuntimeError(f"this worker has no FMU {sha256[:16]}: the sweep's plugin is not registered")
    return plugin.runners


def _kill_once(fault):
    """Fault injection for the tests: the first attempt of this run kills its worker process
    (SIGKILL, as the OOM killer or a lost machine would), leaving its pid in the marker file."""
    marker = pathlib.Path(fault["kill_once"])
    try:
        with open(marker, "x") as f:
            f.write(str(os.getpid()))
    except FileExistsError:
        return
    os.kill(os.getpid(), signal.SIGKILL)


def run_task(settings, spec):
    """The Dask task of one run."""
    if spec.get("fault"):
        _kill_once(spec["fault"])
    return execute_run(_worker_runners(settings["fmu_sha256"]), settings, spec)
