"""Instance life cycle: many load/instantiate/free/unload cycles, reset, concurrent instances.

fmpy's freeInstance also dlcloses the library, so a thread-local destructor or global state in
the binary would crash the host later; these cycles are where that shows.
"""
import threading
from ctypes import c_double

import numpy as np
import pytest

from studies import reference_model as rm
from studies import signals

H = 0.0025
ROAD = signals.mixed_road(np.arange(200) * H)


def rss_kib():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))


def co_simulation_cycle(new_slave, name):
    slave = new_slave(name)
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    slave.terminate()
    slave.freeInstance()


def model_exchange_cycle(new_model, name):
    """The same cycle through Model Exchange: one Euler step by the host."""
    fmu = new_model(name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    nx = 44
    x, dx = (c_double * nx)(), (c_double * nx)()
    fmu.getContinuousStates(x, nx)
    fmu.getDerivatives(dx, nx)
    fmu.setTime(H)
    fmu.setContinuousStates((c_double * nx)(*(a + H * b for a, b in zip(x, dx))), nx)
    fmu.completedIntegratorStep()
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
def test_thousand_instantiate_free_cycles(new_slave, new_model, interface):
    cycle = {"CoSimulation": lambda name: co_simulation_cycle(new_slave, name),
             "ModelExchange": lambda name: model_exchange_cycle(new_model, name)}[interface]
    for i in range(50):                       # warm up allocator and caches
        cycle(f"warmup{i}")
    before = rss_kib()
    for i in range(1000):
        cycle(f"cycle{i}")
    growth = rss_kib() - before
    assert growth < 4 * 1024, f"resident memory grew by {growth} KiB over 1000 cycles"


def test_reset_restarts_the_run(new_slave, variables):
    """fmpy's parameter-sweep pattern: one instance, fmi2Reset between runs."""
    in_refs = [variables[q].valueReference for q in ("q1", "q2", "q3", "q4")]
    out_refs = [variables[n].valueReference for n in rm.OUTPUT_NAMES]
    slave = new_slave()
    slave.instantiate()
    runs = []
    for _ in range(2):
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        rows = []
        for k, u in enumerate(ROAD):
            slave.setReal(in_refs, list(u))
            slave.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
            rows.append(slave.getReal(out_refs))
        runs.append(np.array(rows))
        slave.reset()
    slave.freeInstance()
    assert np.abs(runs[0]).max() > 0
    assert np.array_equal(runs[0], runs[1])


def test_concurrent_instances_in_threads(run_fmu):
    """Independent instances from several threads give exactly the sequential results."""
    starts = [dict(), dict(rearSuspension="leaf"), dict(RF=2e6), dict(Mc=5000.0)]
    sequential = [run_fmu(s, ROAD, H, read=rm.OUTPUT_NAMES) for s in starts]
    results = [None] * len(starts)

    def work(i):
        results[i] = run_fmu(starts[i], ROAD, H, read=rm.OUTPUT_NAMES)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(starts))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for seq, par in zip(sequential, results):
        for name in rm.OUTPUT_NAMES:
            assert np.array_equal(seq[name], par[name]), name
