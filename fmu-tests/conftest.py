"""Fixtures shared by the FMU tests: where the FMU is, and a step-by-step runner for it.

The runner drives fmpy's FMU2Slave by hand (not simulate_fmu) so that a test knows exactly which
input value is held over which step, and can read locals as well as outputs.
"""
import os
import pathlib
import shutil
import subprocess
import sysconfig
import tempfile

from ctypes import byref

import fmpy
import fmpy.logging
import numpy as np
import pytest
from fmpy.fmi1 import printLogMessage
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

import interfaces
from studies import reference_model as rm

DEFAULT_FMU = pathlib.Path(__file__).resolve().parent.parent / "target" / "fmu" / "VehicleCargo.fmu"
DEFAULT_FMI3_FMU = DEFAULT_FMU.parent / "fmi3" / "VehicleCargo.fmu"
INPUTS = ("q1", "q2", "q3", "q4")
RECORDED = rm.OUTPUT_NAMES + rm.PRESSURE_NAMES + rm.H_NAMES + rm.DOF_NAMES + rm.VEL_NAMES


# fmpy's native logger proxy (which formats the FMU's messages for Python) forwards every proxied
# callback set, fmpy's default one included, to ONE Python logger: the one last given to
# addLoggerProxy. A logger of a test, a driver or a sweep runner is freed with it; a message
# logged through any proxied callbacks afterwards (a warning of a run with fmpy's default
# callbacks) would call freed memory. So every logger given to the proxy is kept for the
# process (fmpy.logging.addLoggerProxy is wrapped before any module of the harness imports it),
# and after every test the proxy is pointed back at fmpy's own printer.
_KEPT = []
_add_logger_proxy = fmpy.logging.addLoggerProxy


def _add_logger_proxy_kept(callbacks):
    _KEPT.append(callbacks)           # byref(...) holds the structure, which holds its logger
    _add_logger_proxy(callbacks)


fmpy.logging.addLoggerProxy = _add_logger_proxy_kept
_PRINT = fmi2CallbackLoggerTYPE(printLogMessage)


def restore_default_logger():
    """Points fmpy's logger proxy back at fmpy's printLogMessage."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _PRINT
    fmpy.logging.addLoggerProxy(byref(callbacks))


@pytest.fixture(autouse=True)
def default_logger_after_each_test():
    yield
    restore_default_logger()


def packed(path, variable):
    """`path` as a string, or the test fails with how to make it (or where else to look)."""
    path = pathlib.Path(path).resolve()
    if not path.is_file():
        pytest.fail(f"{path} missing: `cargo xtask fmu` packs it (or set {variable})", pytrace=False)
    return str(path)


def fmutool_check(fmu, cwd, version="2.0"):
    """fmu-manipulation-toolbox's `fmutool -check` on `fmu` (an FMI `version` archive): it exits
    0, reports no ERROR, and both of its passes ran (an empty output would pass the first two)."""
    fmutool = pathlib.Path(sysconfig.get_path("scripts")) / "fmutool"
    assert fmutool.is_file(), f"{fmutool} missing: fmu-tests/requirements.txt installs fmu-manipulation-toolbox"
    done = subprocess.run([str(fmutool), "-input", fmu, "-check"], capture_output=True, text=True,
                          cwd=cwd, timeout=300)
    output = done.stdout + done.stderr
    print(output)
    assert done.returncode == 0, f"fmutool exited {done.returncode} (7: errors found):\n{output}"
    assert "ERROR" not in output, output
    assert f"compliant with FMI-{version}" in output and "No semantic error" in output, output


def xtask():
    """The xtask program: `cargo xtask test` says where it is (XTASK); else `cargo xtask`."""
    program = os.environ.get("XTASK")
    return [program] if program else ["cargo", "xtask"]


def read_table(path):
    """A CSV written by xtask (simulate, semi-active): {name: column}, {name: unit} from its row
    of names and its row of units."""
    with open(path) as f:
        names = f.readline().strip().split(",")
        units = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=2, ndmin=2)
    assert data.shape[1] == len(names) == len(units)
    return {n: data[:, i] for i, n in enumerate(names)}, dict(zip(names, units))


@pytest.fixture(scope="session")
def fmu_path():
    return packed(os.environ.get("VEHICLECARGO_FMU", DEFAULT_FMU), "VEHICLECARGO_FMU")


@pytest.fixture(scope="session")
def fmi3_fmu_path():
    """The FMI 3.0 archive of the same binary (`cargo xtask fmu` packs it beside the FMI 2.0 one)."""
    return packed(os.environ.get("VEHICLECARGO_FMI3_FMU", DEFAULT_FMI3_FMU), "VEHICLECARGO_FMI3_FMU")


@pytest.fixture(scope="session")
def model_description(fmu_path):
    return fmpy.read_model_description(fmu_path)


def _extracted(path, prefix):
    """`path` extracted once per session (fmpy would extract it again for every run)."""
    d = tempfile.mkdtemp(prefix=prefix)
    fmpy.extract(path, d)
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def unzipdir(fmu_path):
    yield from _extracted(fmu_path, "vehiclecargo-")


@pytest.fixture(scope="session")
def fmi3_model_description(fmi3_fmu_path):
    return fmpy.read_model_description(fmi3_fmu_path)


@pytest.fixture(scope="session")
def fmi3_unzipdir(fmi3_fmu_path):
    yield from _extracted(fmi3_fmu_path, "vehiclecargo-fmi3-")


@pytest.fixture
def interface():
    """The interface of `open_fmu`'s and driver.make_driver's instances where a test does not
    parametrize it (interfaces.each_interface)."""
    return interfaces.FMI2_CS


@pytest.fixture
def archive(interface, request):
    """The packed FMU of `interface`'s standard."""
    return request.getfixturevalue("fmu_path" if interface.standard == "2.0" else "fmi3_fmu_path")


@pytest.fixture
def open_fmu(request):
    """open(interface, name) -> a new instantiated interfaces.Handle of that interface (from the
    FMI 2.0 or the FMI 3.0 archive); every one opened is freed after the test."""
    opened = []

    def open_(interface, name="harness"):
        if interface.standard == "2.0":
            md, unzipped = request.getfixturevalue("model_description"), request.getfixturevalue("unzipdir")
        else:
            md, unzipped = (request.getfixturevalue("fmi3_model_description"),
                            request.getfixturevalue("fmi3_unzipdir"))
        handle = interface.open(md, unzipped, name)
        opened.append(handle)
        return handle

    yield open_
    for handle in opened:
        handle.free()


@pytest.fixture(scope="session")
def new_slave(model_description, unzipdir):
    """Factory of fresh FMU2Slave objects (each loads the library; freeInstance unloads it)."""
    def make(name="harness"):
        return FMU2Slave(guid=model_description.guid, unzipDirectory=unzipdir,
                         modelIdentifier=model_description.coSimulation.modelIdentifier,
                         instanceName=name)
    return make


@pytest.fixture(scope="session")
def new_model(model_description, unzipdir):
    """Factory of fresh FMU2Model objects: the same archive's Model Exchange interface."""
    def make(name="harness"):
        return FMU2Model(guid=model_description.guid, unzipDirectory=unzipdir,
                         modelIdentifier=model_description.modelExchange.modelIdentifier,
                         instanceName=name)
    return make


@pytest.fixture(scope="session")
def variables(model_description):
    return {v.name: v for v in model_description.modelVariables}


def set_by_name(slave, variables, values):
    """Set values by variable name; enumeration values may be given by item name ('leaf')."""
    for name, value in values.items():
        v = variables[name]
        if v.type == "Enumeration":
            if isinstance(value, str):
                value = next(int(i.value) for i in v.declaredType.items if i.name == value)
            slave.setInteger([v.valueReference], [int(value)])
        elif v.type == "Integer":
            slave.setInteger([v.valueReference], [int(value)])
        elif v.type in ("Boolean", "String"):
            raise TypeError(f"{name}: type {v.type} not used by this harness")
        else:
            slave.setReal([v.valueReference], [float(value)])


class Slave:
    """fmpy's FMU2Slave of the packed FMU `fmu` (extracted into a folder of its own, removed by
    close), initialized at t = 0 with the start values `start` and the inputs `inputs` by name;
    `t` is the communication time, summed as fmpy sums it. For the tests that step a companion
    (RoadProfile) by hand, alone or beside VehicleCargo; `slave` is fmpy's object."""

    def __init__(self, fmu, start=None, inputs=None, name="slave"):
        self.dir = tempfile.mkdtemp(prefix="slave-")
        fmpy.extract(fmu, self.dir)
        md = fmpy.read_model_description(self.dir)
        self.variables = {v.name: v for v in md.modelVariables}
        self.slave = FMU2Slave(guid=md.guid, unzipDirectory=self.dir, modelIdentifier=md.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate()
        self.t = 0.0
        self.set(start or {})
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.set(inputs or {})
        self.slave.exitInitializationMode()

    def refs(self, names):
        return [self.variables[n].valueReference for n in names]

    def set(self, values):
        set_by_name(self.slave, self.variables, values)

    def get(self, names):
        """The values of `names`, each read with its type's getter."""
        integer = ("Integer", "Enumeration")
        return [(self.slave.getInteger if self.variables[n].type in integer else self.slave.getReal)(self.refs([n]))[0]
                for n in names]

    def derivatives(self, names, order=1):
        return self.slave.getRealOutputDerivatives(self.refs(names), [order] * len(names))

    def set_derivatives(self, rates, order=1):
        self.slave.setRealInputDerivatives(self.refs(rates), [order] * len(rates), [float(r) for r in rates.values()])

    def step(self, h):
        self.slave.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def close(self):
        try:
            self.slave.freeInstance()
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)


@pytest.fixture(scope="session")
def run_fmu(new_slave, variables):
    """run(start, u, h, changes=None, read=RECORDED) -> dict name -> array over t_0..t_N, plus 't'.

    start: start values by name (parameters in the reference's naming, e.g. rearSuspension='leaf');
    u: (N, 4) road inputs, u[k] set at t_k and held over step k (u[0] also before
    exitInitializationMode, so the run starts at equilibrium for it); h: step size or N sizes;
    changes: {k: {name: value}} tunable changes applied before step k.
    """
    def run(start, u, h, changes=None, read=RECORDED):
        u = np.asarray(u, float)
        hs = np.broadcast_to(np.asarray(h, float), (len(u),))
        times = np.concatenate([[0.0], np.cumsum(hs)])
        refs = [variables[n].valueReference for n in read]
        in_refs = [variables[n].valueReference for n in INPUTS]
        slave = new_slave()
        slave.instantiate()
        try:
            set_by_name(slave, variables, start)
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
            slave.setReal(in_refs, list(u[0]))
            slave.exitInitializationMode()
            rows = [slave.getReal(refs)]
            for k in range(len(u)):
                set_by_name(slave, variables, (changes or {}).get(k, {}))
                slave.setReal(in_refs, list(u[k]))
                slave.doStep(currentCommunicationPoint=times[k], communicationStepSize=hs[k])
                rows.append(slave.getReal(refs))
            slave.terminate()
        finally:
            slave.freeInstance()
        data = np.array(rows)
        out = {n: data[:, i] for i, n in enumerate(read)}
        out["t"] = times
        return out
    return run
