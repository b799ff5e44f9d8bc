"""The command line of `python -m studies.sweep` (what `cargo xtask sweep` runs)."""
import argparse
import signal
import sys
import time

from .config import ConfigError, load
from .execute import execute, measure_floor, summary_text, timing_text

EXIT_CONFIG = 2
EXIT_INTERRUPTED = 130


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m studies.sweep", description=(
        "Run the parameter sweep of a TOML config through an FMU: one native engine per core of this "
        "machine, or an existing Dask cluster with --scheduler. Results go to "
        "<target>/sweeps/<name>/results.parquet (see docs/sweeps.md for the config)."))
    parser.add_argument("config", help="the sweep's TOML file (e.g. ../sweeps/paper-fig9.toml)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="submit to this Dask scheduler instead of running on this machine's engines")
    parser.add_argument("--resume", action="store_true", help="keep earlier results of this config and run only "
                        "the runs without one (default: start afresh)")
    parser.add_argument("--workers", type=int, metavar="N", help="engines at once on this machine (default: every "
                        "core); with --scheduler, how many workers to wait for (default 1)")
    parser.add_argument("--serial", action="store_true", help="no Dask: every run in this process, one after "
                        "the other (for timing and debugging)")
    parser.add_argument("--fmu", help="use this FMU (or, for a config with `system`, this SSP) instead of the config's")
    parser.add_argument("--target-dir", help="the cargo target folder (default $CARGO_TARGET_DIR or ../target)")
    parser.add_argument("--check", action="store_true", help="check the config and list the runs; run nothing")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--floor", action="store_true", help="after the runs, measure the native floor of their "
                        "steps now (one engine alone, then one per worker at once) and print the sweep against it")
    parser.add_argument("--build-seconds", type=float, help=argparse.SUPPRESS)   # from `cargo xtask sweep`
    parser.add_argument("--launched", type=float, help=argparse.SUPPRESS)        # its time.time() at our start
    parser.add_argument("--fmpy", action="store_true", help="step the FMU from Python through fmpy's library handle "
                        "instead of the native engine (the cross-check; slower, and without the metrics only the "
                        "engine computes: grms, band_rms, psd, awz, vdv)")
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error("--workers must be at least 1")
    if args.serial and args.scheduler:
        parser.error("--serial and --scheduler exclude each other")
    try:
        plan = load(args.config, fmu=args.fmu, target_dir=args.target_dir)
    except ConfigError as e:
        print(e.report(), file=sys.stderr)
        return EXIT_CONFIG
    if args.fmpy and plan.settings.get("method") == "spectral":
        print(f"sweep: {plan.path.name}: --fmpy steps the FMU in the time domain; this config's method is "
              "\"spectral\"", file=sys.stderr)
        return EXIT_CONFIG
    if args.check:
        cases: dict[str, int] = {}
        for r in plan.runs:
            cases[r["case"]] = cases.get(r["case"], 0) + 1
        steps = sum(r["steps"] for r in plan.runs)
        print(f"sweep: {plan.path.name} is fine: {len(plan.runs)} runs ("
              + ", ".join(f"{c} {n}" for c, n in cases.items()) + f"), {steps:,} FMU steps in all; "
              f"results would go to {plan.out_dir}")
        return 0
    # SIGTERM (a batch system's stop, `kill`) ends the sweep like Ctrl-C: finished runs are kept.
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        report = execute(plan, scheduler=args.scheduler, workers=args.workers, resume=args.resume,
                         serial=args.serial, progress=not args.no_progress,
                         driver="fmpy" if args.fmpy else "native", began=args.launched)
    finally:
        signal.signal(signal.SIGTERM, previous)
    text = summary_text(report, plan)
    if text:
        print(text)
    floor = floor_seconds = None
    if args.floor and report["executed"] and plan.settings.get("method") != "spectral":
        workers = max(1, report["info"].get("threads", report["info"]["workers"]))
        measuring = time.perf_counter()
        floor = measure_floor(plan, dict(plan.settings, driver="fmpy" if args.fmpy else "native"), plan.runs, workers)
        floor_seconds = time.perf_counter() - measuring
    timing = timing_text(report, args.build_seconds, floor, floor_seconds)
    if timing:
        print(timing, file=sys.stderr)
    dropped = f"; {report['dropped']} stored rows of runs no longer in the config left out" if report["dropped"] else ""
    print(f"sweep: {plan.out_dir / 'results.parquet'} ({len(report['table'])} rows), summary.csv beside it{dropped}",
          file=sys.stderr)
    if report["interrupted"]:
        print(f"sweep: interrupted; {report['executed']} runs of this sweep kept: run again with --resume to finish",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    if report["failed"]:
        print(f"sweep: {report['failed']} run(s) failed; their rows carry the error (see the `error` column)",
              file=sys.stderr)
        return 1
    return 0
