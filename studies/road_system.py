"""The road_truck system (systems/road_truck, packed as target/ssp/road_truck.ssp): RoadProfile's
q1..q4 drive VehicleCargo's q1..q4. Runs it in fmpy and in libcosim for the tests (test_system.py)
and for `cargo xtask ssp` (`python -m studies.road_system --ssp target/ssp/road_truck.ssp`, from
the workspace root), and the reference each is checked against: the Rust co-simulation master
(`xtask cosim`, xtask/src/cosim.rs) on the same packed FMUs, exchanging as that master does. The
masters' runs and the SSD's parameter sets serve the semi_active system too (loop_system.py).

What each master feeds VehicleCargo (a connection holds its value over a step; both masters step
the two FMUs from the same communication point, Jacobi style):
- fmpy 0.3.32 (`fmpy.ssp.simulation.simulate_ssp`): initializes every FMU with its start values,
  with no data flowing, so VehicleCargo starts at equilibrium for q = 0 and holds q = 0 over the
  first step; over step k >= 1 (from t_k) it holds RoadProfile's q(t_k). It adds up its steps
  of h. Its result row k is labelled t_k but holds the values after step k, at t_k+1. It
  applies no ParameterBindings by itself: `parameter_set()` builds the parameter_set argument
  from the SSD's bindings.
- libcosim (`CosimExecution.from_ssp_file`): passes RoadProfile's initial outputs on during
  initialization, so VehicleCargo starts at equilibrium for q(t_0), and holds q(t_k) over step k.
  It counts whole nanoseconds: fmi2DoStep gets t = ns/1e9 and the step (ns + step_ns)/1e9 -
  ns/1e9 (its to_double_duration), which differs from h by an ulp or so.
`rust_master()` runs the Rust master with either start and clock.
"""
import argparse
import ctypes
import os
import pathlib
import subprocess
import sys
import tempfile
import time
import zipfile

import numpy as np
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd
from fmpy.ssp.simulation import simulate_ssp

from . import engine

ROOT = pathlib.Path(__file__).resolve().parent.parent
TARGET = ROOT / "target"
QS = ("q1", "q2", "q3", "q4")
OUTPUTS = ("floor_acc_z", "floor_acc_pitch", "floor_acc_roll", "cargo1_acc_z", "cargo1_acc_pitch",
           "cargo1_acc_roll", "cargo2_acc_z", "cargo2_acc_pitch", "cargo2_acc_roll", "floor_cargo_acc_z")
RMS_FROM = 1.0          # s: RMS values skip the start (as `cargo xtask simulate` does)


def vehicle_cargo_fmu():
    return str(pathlib.Path(os.environ.get("VEHICLECARGO_FMU", TARGET / "fmu" / "VehicleCargo.fmu")).resolve())


def road_profile_fmu():
    return str(pathlib.Path(os.environ.get("ROADPROFILE_FMU", TARGET / "fmu" / "RoadProfile.fmu")).resolve())


def valve_controller_fmu():
    return str(pathlib.Path(os.environ.get("VALVECONTROLLER_FMU", TARGET / "fmu" / "ValveController.fmu")).resolve())


def ssp_file():
    return str(pathlib.Path(os.environ.get("ROADTRUCK_SSP", TARGET / "ssp" / "road_truck.ssp")).resolve())


# The packed FMU of each component name the systems use.
FMUS = {"RoadProfile": road_profile_fmu, "VehicleCargo": vehicle_cargo_fmu, "ValveController": valve_controller_fmu}


# --- the SSD ------------------------------------------------------------------------------------

def bindings(ssp):
    """{component: {name: (type, value)}}: the first parameter set bound to each component."""
    out = {}
    for component in read_ssd(ssp).system.elements:
        values = {}
        for binding in component.parameterBindings[:1]:
            for parameter_set in binding.parameterValues[:1]:
                values = {p.name: (p.type, p.value) for p in parameter_set.parameters}
        out[component.name] = values
    return out


def parameter_set(ssp, overrides=None):
    """The SSD's component bindings as fmpy's simulate_ssp wants them: one ParameterSet with the
    names prefixed by their component. `overrides`: {"VehicleCargo.rearSuspension": 2, ...}."""
    result = ParameterSet(name="paper_case")
    for component, values in bindings(ssp).items():
        for name, (kind, value) in values.items():
            result.parameters.append(Parameter(name=f"{component}.{name}", type=kind, value=value))
    for name, value in (overrides or {}).items():
        result.parameters.append(Parameter(name=name, type="Integer" if isinstance(value, int) else "Real",
                                           value=str(value)))
    return result


def default_experiment(ssp):
    """(stop time, step) from the SSD: DefaultExperiment's stopTime and the OSP baseStepSize."""
    from lxml import etree
    with zipfile.ZipFile(ssp) as archive:
        root = etree.fromstring(archive.read("SystemStructure.ssd"))
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
    stop = float(root.find("ssd:DefaultExperiment", ns).get("stopTime"))
    step = next(float(e.get("baseStepSize")) for e in root.iter() if e.tag.endswith("FixedStepAlgorithm"))
    return stop, step


def typed(kind, value):
    if kind == "Boolean":
        return value in ("true", "1")
    return int(value) if kind in ("Integer", "Enumeration") else float(value)


def starts(ssp, component, overrides=None):
    """{name: value}: `component`'s start values from the SSD's parameter set and `overrides`."""
    values = {name: typed(kind, value) for name, (kind, value) in bindings(ssp)[component].items()}
    values.update({k.split(".", 1)[1]: v for k, v in (overrides or {}).items() if k.startswith(component + ".")})
    return values


def typed_starts(ssp, component, overrides=None):
    """starts() as the Rust host sets them: [(real|integer|boolean, name, value)], typed as the
    SSD binds them (an override of a name it does not bind, by its Python type, as
    parameter_set() types it for fmpy)."""
    bound = bindings(ssp)[component]
    kinds = {"Real": "real", "Integer": "integer", "Enumeration": "integer", "Boolean": "boolean"}

    def kind(name, value):
        if name in bound:
            return kinds[bound[name][0]]
        return "boolean" if isinstance(value, bool) else "integer" if isinstance(value, int) else "real"
    return [(kind(name, value), name, value) for name, value in starts(ssp, component, overrides).items()]


# --- fmpy ---------------------------------------------------------------------------------------

def run_fmpy(ssp, n, h, overrides=None):
    """n steps of h in fmpy's simulate_ssp. {"t": t_1..t_n, "<Component>.<connector>": values
    after each step}."""
    # simulate_ssp steps while its accumulated time is below stop_time: half a step short of n·h
    # gives exactly n steps.
    result = simulate_ssp(ssp, stop_time=(n - 0.5) * h, step_size=h, parameter_set=parameter_set(ssp, overrides))
    assert len(result) == n, (len(result), n)
    out = {name: np.asarray(result[name], float) for name in result.dtype.names if name != "time"}
    out["t"] = np.asarray(result["time"], float) + h
    return out


# --- libcosim -----------------------------------------------------------------------------------

def libtbb_loads():
    try:
        ctypes.CDLL("libtbb.so.12")
        return True
    except OSError:
        return False


def ensure_libtbb():
    """libcosimpy links Debian's libtbb12; installs it when missing (as root), else says how."""
    if libtbb_loads():
        return
    if os.geteuid() != 0:
        raise RuntimeError("libcosimpy needs libtbb.so.12 (Debian package libtbb12): "
                           "apt-get install -y libtbb12, as root")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    install = ["apt-get", "install", "-y", "--no-install-recommends", "libtbb12"]
    if subprocess.run(install, capture_output=True, env=env, timeout=600).returncode != 0:
        subprocess.run(["apt-get", "update"], capture_output=True, env=env, timeout=600)
        subprocess.run(install, capture_output=True, env=env, timeout=600, check=True)
    if not libtbb_loads():
        raise RuntimeError("libtbb12 was installed but libtbb.so.12 still does not load")


def libcosim():
    ensure_libtbb()
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.ERROR)     # not its warning that it ignores enumerations
    return CosimExecution, CosimObserver, CosimLocalSlave


def _record(execution, n, names):
    """Steps n times; {"t", "<Component>.<variable>"} after each step (Reals only)."""
    _, CosimObserver, _ = libcosim()
    observer = CosimObserver.create_last_value()
    assert execution.add_observer(observer)
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    refs = {c: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for c, i in index.items()}
    wanted = {c: [v for v in vs if v in refs[c]] for c, vs in names.items()}
    rows, times = [], []
    for k in range(n):
        assert execution.step(), f"libcosim step {k} failed"
        times.append(execution.status().current_time * 1e-9)
        rows.append({c: observer.last_real_values(index[c], [refs[c][v] for v in vs]) for c, vs in wanted.items()})
    out = {"t": np.array(times)}
    for c, vs in wanted.items():
        for i, v in enumerate(vs):
            out[f"{c}.{v}"] = np.array([row[c][i] for row in rows])
    return out


RECORD = {"RoadProfile": QS + ("distance",), "VehicleCargo": QS + OUTPUTS}


def run_libcosim_ssp(ssp, n, h=None, record=RECORD):
    """n steps of the SSP in libcosim (its step: the SSD's OSP annotation, or h), recording the
    variables of `record` ({component: names}, one entry per component)."""
    CosimExecution, _, _ = libcosim()
    execution = (CosimExecution.from_ssp_file(ssp) if h is None
                 else CosimExecution.from_ssp_file(ssp, step_size=round(h * 1e9)))
    assert execution.num_slaves() == len(record)
    return _record(execution, n, record)


def run_libcosim_connected(ssp, n, h, record=RECORD):
    """The same system assembled in code: the SSD's components added as slaves from the packed
    FMUs (FMUS), the SSD's parameter sets as initial values (those libcosim can set: no
    Enumeration), and each of the SSD's connections made with connect_real_variables."""
    CosimExecution, _, CosimLocalSlave = libcosim()
    execution = CosimExecution.from_step_size(step_size=round(h * 1e9))
    ssd = read_ssd(ssp)
    index = {c.name: execution.add_local_slave(CosimLocalSlave(fmu_path=FMUS[c.name](), instance_name=c.name))
             for c in ssd.system.elements}
    refs = {c: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for c, i in index.items()}
    for component, values in bindings(ssp).items():
        for name, (kind, value) in values.items():
            if name not in refs[component]:
                continue                      # an Enumeration, which libcosim does not know
            setter = execution.integer_initial_value if kind == "Integer" else execution.real_initial_value
            assert setter(index[component], refs[component][name], typed(kind, value)), name
    for c in ssd.system.connections:
        # Unlike the other calls, this one returns libcosim's status code: 0 for success.
        status = execution.connect_real_variables(index[c.startElement], refs[c.startElement][c.startConnector],
                                                  index[c.endElement], refs[c.endElement][c.endConnector])
        assert status == 0, (c.startConnector, status)
    return _record(execution, n, record)


# --- the Rust master: the reference -------------------------------------------------------------

def _word(kind, value):
    return ("true" if value else "false") if kind == "boolean" else str(int(value)) if kind == "integer" \
        else repr(float(value))


def rust_master(ssp, n, h, master, overrides=None, record=OUTPUTS):
    """n steps of h of the SSD's components (RoadProfile, VehicleCargo and, in semi_active,
    ValveController, the packed FMUs of FMUS) in the Rust master (`xtask cosim`, the program of
    $VEHICLECARGO_ENGINE), each set up from the SSD's parameter sets and `overrides`, exchanging
    with the start and the clock of `master` ("fmpy" or "libcosim", the module's docstring).
    {"t": t_1..t_n, "VehicleCargo.<record>", "ValveController.valve_rl", ...: values after each
    step, "RoadProfile.q1".. "q4": the road after each step, "held": the road VehicleCargo held
    over each step, and with ValveController "held_valves": the valves it held}."""
    components = [c.name for c in read_ssd(ssp).system.elements]
    controller = "ValveController" in components
    with tempfile.TemporaryDirectory(prefix="rust-master-") as folder:
        trace = pathlib.Path(folder) / "trace.csv"
        command = [engine.program(), "cosim", "--master", master, "--step", repr(float(h)), "--steps", str(n),
                   "--out", str(trace), "--record", ",".join(record),
                   "--truck", vehicle_cargo_fmu(), "--road", road_profile_fmu()]
        if controller:
            command += ["--controller", valve_controller_fmu()]
        for component in components:
            for kind, name, value in typed_starts(ssp, component, overrides):
                command += ["--start", f"{component}.{name}={kind}:{_word(kind, value)}"]
        done = subprocess.run(command, capture_output=True, text=True, timeout=600)
        if done.returncode != 0:
            raise RuntimeError(f"xtask cosim failed ({done.returncode}): {done.stderr.strip()}")
        lines = trace.read_text().splitlines()
    # A row of names, one of units; then row k is at t_k: the outputs there and what VehicleCargo
    # holds from there.
    columns = dict(zip(lines[0].split(","), np.array([[float(x) for x in line.split(",")] for line in lines[2:]]).T))
    out = {"t": columns["time"][1:], "held": np.column_stack([columns[q] for q in QS])[:-1]}
    out.update({f"VehicleCargo.{name}": columns[name][1:] for name in record})
    out.update({f"RoadProfile.{q}": columns[q][1:] for q in QS})
    if controller:
        valves = ("valve_rl", "valve_rr")
        out.update({f"ValveController.{v}": columns[v][1:] for v in valves})
        out["held_valves"] = np.column_stack([columns[v] for v in valves])[:-1]
    return out


def road_alone(ssp, n, h, overrides=None):
    """RoadProfile alone in the run engine, set up from the SSD and `overrides`, n steps of h:
    q1..q4 at t_0..t_n, shape (n + 1, 4)."""
    with tempfile.TemporaryDirectory(prefix="road-alone-") as folder:
        with zipfile.ZipFile(road_profile_fmu()) as archive:
            archive.extractall(folder)
        series = os.path.join(folder, "q.f64")
        runner = engine.Engine(folder)
        try:
            answer = runner.run(engine.Case(id="road", step=h, steps=n, outputs=QS, starts=typed_starts(
                ssp, "RoadProfile", overrides), write_series=series))
            return np.vstack([np.asarray(answer["initial"])[None, :], engine.read_f64(series, len(QS))])
        finally:
            runner.close()


def max_difference(run, reference):
    """max |run - reference| over the outputs, and the largest output magnitude."""
    names = [f"VehicleCargo.{o}" for o in OUTPUTS]
    diff = max(np.max(np.abs(run[name] - reference[name])) for name in names)
    scale = max(np.max(np.abs(reference[name])) for name in names)
    return diff, scale


def rms(values, t):
    keep = t > RMS_FROM
    return float(np.sqrt(np.mean(values[keep] ** 2)))


# --- python -m road_system ----------------------------------------------------------------------

def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m studies.road_system", description=__doc__.split("\n\n")[0])
    parser.add_argument("--ssp", default=ssp_file())
    parser.add_argument("--stop-time", type=float)
    parser.add_argument("--step", type=float)
    parser.add_argument("--masters", default="fmpy,libcosim")
    parser.add_argument("--leaf", action="store_true")
    args = parser.parse_args(argv)
    stop, step = default_experiment(args.ssp)
    stop = args.stop_time if args.stop_time is not None else stop
    h = args.step if args.step is not None else step
    n = int(round(stop / h))
    masters = [m for m in args.masters.split(",") if m]
    unknown = set(masters) - {"fmpy", "libcosim"}
    if unknown:
        parser.error(f"unknown masters {sorted(unknown)}")
    print(f"{args.ssp}: {n} steps of {h} s ({n * h:g} s); road and truck: {bindings(args.ssp)}")
    columns, names = {}, []
    for master in masters:
        started = time.perf_counter()
        run = run_fmpy(args.ssp, n, h) if master == "fmpy" else run_libcosim_ssp(args.ssp, n, None if args.step is None else h)
        elapsed = time.perf_counter() - started
        reference = rust_master(args.ssp, n, h, master)
        diff, scale = max_difference(run, reference)
        print(f"{master}: {elapsed:.1f} s; against the Rust master exchanging as it does: "
              f"max |difference| {diff:.1e} (outputs up to {scale:.2f})")
        if diff != 0.0:
            print(f"error: {master} differs from the Rust master", file=sys.stderr)
            return 1
        columns[f"{master} air"] = [rms(run[f"VehicleCargo.{o}"], run["t"]) for o in OUTPUTS]
        names.append(f"{master} air")
    if args.leaf:
        run = run_fmpy(args.ssp, n, h, {"VehicleCargo.rearSuspension": 2})
        columns["fmpy leaf"] = [rms(run[f"VehicleCargo.{o}"], run["t"]) for o in OUTPUTS]
        names.append("fmpy leaf")
    print(f"\nRMS from t = {RMS_FROM:g} s (m/s2, rad/s2):")
    header = f"{'output':<20}" + "".join(f"{name:>15}" for name in names)
    if args.leaf and "fmpy air" in columns:
        header += f"{'E (fmpy)':>10}"
    print(header)
    for i, output in enumerate(OUTPUTS):
        line = f"{output:<20}" + "".join(f"{columns[name][i]:>15.5f}" for name in names)
        if args.leaf and "fmpy air" in columns:
            air, leaf = columns["fmpy air"][i], columns["fmpy leaf"][i]
            line += f"{(leaf - air) / leaf:>+10.3f}"
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
