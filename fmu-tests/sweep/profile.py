"""`python -m sweep.profile CONFIG [--run N] [--repeat R] [--dask]`: where the time of one run goes.

Times the parts of run N of the config (default the first) in this process, best of R:
the road (road.generate), the set-up of a reused instance (fmi2Reset, start values,
initialization), the stepping loop, and the metrics; then splits the loop into what the FMU
computes and what calling it from Python costs, by timing the same loop with three calls that do
no work (fmi2GetReal of zero values) in place of the real ones. For comparison it also times
the loop the way fmpy's own wrappers (FMU2Slave.setReal/doStep/getReal) drive the FMU.
With --dask it also measures what one task costs on a LocalCluster of two workers (no-op tasks).
"""
import argparse
import ctypes
import shutil
import tempfile
import time

import fmpy
import numpy as np

from .config import load
from .runner import INPUTS, Runner, road_inputs
from .metrics import run_metrics


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        fn()
        times.append(time.perf_counter() - began)
    return min(times)


def null_loop(runner, n, nout):
    """The stepping loop's three foreign calls per step, each doing no work in the FMU."""
    vr = (ctypes.c_uint * max(nout, 1))()
    rows = np.empty((n, max(nout, 1)))
    base = ctypes.c_double.from_address(rows.ctypes.data)
    component = ctypes.c_void_p(runner.slave.component)
    zero = ctypes.c_size_t(0)
    get_real, byref = runner._get_real, ctypes.byref
    stride = nout * 8
    for k in range(n):
        if (get_real(component, vr, zero, byref(base, k * stride)) > 1
                or get_real(component, vr, zero, byref(base, k * stride)) > 1):
            raise RuntimeError("fmi2GetReal failed")
        if get_real(component, vr, zero, byref(base, k * stride)) > 1:
            raise RuntimeError("fmi2GetReal failed")


def fmpy_loop(runner, params, u, step, outputs):
    """The loop as conftest.run_fmu writes it, through fmpy's converting wrappers."""
    s = runner.slave
    s.reset()
    for name, value in params.items():
        runner._set(name, value)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    vin = [runner.vr[q] for q in INPUTS]
    vout = [runner.vr[o] for o in outputs]
    s.setReal(vin, list(u[0]))
    s.exitInitializationMode()
    t = 0.0
    for k in range(len(u)):
        s.setReal(vin, list(u[k]))
        s.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        t += step
        s.getReal(vout)
    s.terminate()
    runner.runs += 1


def dask_overhead(tasks=200):
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        client.gather(client.map(abs, range(-20, 0), pure=False))       # warm up
        began = time.perf_counter()
        client.gather(client.map(abs, range(-tasks, 0), pure=False))
        return (time.perf_counter() - began) / tasks


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m sweep.profile", description=__doc__.split("\n\n")[0])
    parser.add_argument("config")
    parser.add_argument("--run", type=int, default=0, help="which run of the config (default 0)")
    parser.add_argument("--repeat", type=int, default=3, help="repetitions, best taken (default 3)")
    parser.add_argument("--fmu", help="use this FMU instead of the config's")
    parser.add_argument("--dask", action="store_true", help="also time a no-op task on a LocalCluster")
    args = parser.parse_args(argv)
    plan = load(args.config, fmu=args.fmu)
    if plan.layout:
        parser.error("profiles a config with an FMU; for a system, profile the same config with fmu = VehicleCargo")
    spec = plan.runs[args.run]
    s, r = plan.settings, spec["road"]
    step, outputs = s["step"], s["outputs"]
    tmp = tempfile.mkdtemp(prefix="sweep-profile-")
    try:
        fmpy.extract(str(plan.fmu_path), tmp)
        runner = Runner(tmp)
        args_road = (s["warmup"] + r["duration"], step, r["speed"], r["class"], r["seed"], r["wheelbase"],
                     s["coherence"])

        def road():
            road_inputs.cache_clear()
            return road_inputs(*args_road)

        t_road = best(road, args.repeat)
        u = road_inputs(*args_road)
        n = len(u)
        runner.simulate(spec["params"], spec["calculated"], u[:1], step, outputs)   # instance used once
        t_setup = best(lambda: runner.simulate(spec["params"], spec["calculated"], u[:1], step, outputs),
                       args.repeat)
        t_run = best(lambda: runner.simulate(spec["params"], spec["calculated"], u, step, outputs), args.repeat)
        t_loop = t_run - t_setup
        runner.simulate(spec["params"], spec["calculated"], u[:1], step, outputs)
        t_null = best(lambda: null_loop(runner, n, len(outputs)), args.repeat)
        y, _, _ = runner.simulate(spec["params"], spec["calculated"], u, step, outputs)
        warm = y[int(round(s["warmup"] / step)):]
        t_metrics = best(lambda: run_metrics(warm, outputs, s["metrics"], step), args.repeat)
        t_fmpy = best(lambda: fmpy_loop(runner, spec["params"], u, step, outputs), 1)
        runner.close()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    total = t_road + t_run + t_metrics
    us = 1e6 / n
    print(f"run {args.run} of {plan.name}: case {spec['case']}, {spec['params']}, class {r['class']} at "
          f"{r['speed']:g} m/s, seed {r['seed']}: {n} steps of {step * 1e3:g} ms, {len(outputs)} outputs")
    print(f"| part | s per run | share | us per step |")
    print(f"|---|---|---|---|")
    rows = [("road (road.generate)", t_road), ("instance set-up (reset, start values, init)", t_setup),
            ("stepping: the FMU's own work", t_loop - t_null),
            ("stepping: Python + ctypes, 3 calls per step", t_null),
            ("metrics (" + ", ".join(s["metrics"]) + ")", t_metrics)]
    for label, t in rows:
        print(f"| {label} | {t:.4f} | {100 * t / total:.1f} % | {t * us:.3f} |")
    print(f"| one run | {total:.4f} | 100 % | {total * us:.3f} |")
    print(f"the same loop through fmpy's FMU2Slave.setReal/doStep/getReal: {t_fmpy:.3f} s "
          f"({t_fmpy * us:.2f} us per step, {t_fmpy / t_loop:.1f} x the sweep's loop)")
    if args.dask:
        per_task = dask_overhead()
        print(f"a no-op Dask task on a LocalCluster of 2 workers: {per_task * 1e3:.2f} ms "
              f"({100 * per_task / total:.2f} % of this run)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
