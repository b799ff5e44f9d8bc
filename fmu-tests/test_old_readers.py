"""The archives in readers older or other than the harness's fmpy: fmpy 0.3.20 (the one cofmupy
pins, in a venv of its own with cofmupy: requirements-fmpy-0.3.20.txt) reads and simulates each
FMI 3.0 archive as fmpy 0.3.32 does; Ecos's command line (the `ecos` program ecospy's wheel
ships) simulates each of the six archives as fmpy does, to the six decimals of its CSV;
cofmupy's master runs the three FMI 2.0 archives as one system.

Ecos prints `Function "fmi3GetVersion" is not provided by this FMU.` for every FMI 3.0 archive:
it asks the version while it reads the model description, before fmi4c has loaded the binary
(fmi4c's placeholder answers, Ecos falls back to "3.0"), and runs the FMU regardless; any other
function it finds missing fails the test.
"""
import os
import pathlib
import shutil
import subprocess
import sys

import fmpy
import numpy as np
import pytest

from archives import archive_path, each_archive
from conftest import DEFAULT_FMU
from studies import road_system, signals
from test_valve_controller import table as sensor_table

HERE = pathlib.Path(__file__).resolve().parent
REQUIREMENTS = HERE / "requirements-fmpy-0.3.20.txt"
VENV = DEFAULT_FMU.parent.parent / "venv-fmpy-0.3.20"
STOP = 2.0
H = 0.0025
T = np.arange(0, round(STOP / H) + 1) * H


def road_table(t):
    rows = np.zeros(len(t), dtype=[("time", float)] + [(f"q{i}", float) for i in range(1, 5)])
    rows["time"] = t
    for i, column in enumerate(signals.mixed_road(t).T):
        rows[f"q{i + 1}"] = column
    return rows


def speed_table(t):
    rows = np.zeros(len(t), dtype=[("time", float), ("speed", float)])
    rows["time"], rows["speed"] = t, 15.0 + 10.0 * np.sin(t / 0.3)
    return rows


INPUTS = {"VehicleCargo": road_table, "RoadProfile": speed_table, "ValveController": sensor_table}


@pytest.fixture(scope="session")
def old_fmpy():
    """The python of a venv with fmpy 0.3.20 and cofmupy; pip runs when the requirements changed."""
    python, stamp = VENV / "bin" / "python", VENV / ".requirements-stamp"
    wanted = REQUIREMENTS.read_bytes()
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True, timeout=300)
    if not stamp.exists() or stamp.read_bytes() != wanted:
        subprocess.run([str(python), "-m", "pip", "install", "--disable-pip-version-check", "-q", "-r",
                        str(REQUIREMENTS)], check=True, timeout=900)
        stamp.write_bytes(wanted)
    return str(python)


def simulate(python, fmu, name, tmp_path):
    """simulate_archive.py of `fmu` under `python`, with `name`'s input table: (fmpy version, result)."""
    table, out = tmp_path / f"{name}-input.npy", tmp_path / f"{name}-{abs(hash(python))}.npy"
    np.save(table, INPUTS[name](T))
    done = subprocess.run([python, str(HERE / "simulate_archive.py"), fmu, str(table), str(STOP), str(out)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout.strip().splitlines()[-1], np.load(out)


@pytest.mark.parametrize("name", ("VehicleCargo", "RoadProfile", "ValveController"))
def test_fmpy_0_3_20_reads_and_simulates_the_fmi3_archive_as_fmpy_0_3_32(name, old_fmpy, tmp_path):
    fmu = archive_path(name, "3.0")
    old_version, old = simulate(old_fmpy, fmu, name, tmp_path)
    new_version, new = simulate(sys.executable, fmu, name, tmp_path)
    assert (old_version, new_version) == ("0.3.20", fmpy.__version__)
    assert old.dtype.names == new.dtype.names and len(old) == len(T)
    for n in new.dtype.names:
        peak = np.max(np.abs(new[n]))
        # The valves are inputs held at their start; the end stops act in the nonlinear mode only.
        assert peak > 0 or n in ("valve_rl", "valve_rr") or n.startswith("stop_force_"), \
            f"{n} stayed zero: the input did not reach it"
        assert np.max(np.abs(old[n] - new[n])) <= 1e-12 * max(peak, 1e-300), n


@pytest.fixture(scope="session")
def ecos_cli(tmp_path_factory):
    """ecospy's `ecos` program (its wheel ships it without the executable bit), with proxyfmu."""
    road_system.ensure_libtbb()          # Ecos links Debian's libtbb12, as libcosim does
    import ecospy
    shipped = pathlib.Path(ecospy.__file__).parent / "binaries"
    folder = tmp_path_factory.mktemp("ecos")
    for program in ("ecos", "proxyfmu"):
        shutil.copy(shipped / program, folder / program)
        os.chmod(folder / program, 0o755)
    return folder / "ecos"


def ecos_csv(path):
    """Ecos's CSV: {variable name: column} and the times."""
    with open(path) as f:
        header = [h.strip() for h in f.readline().split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    names = [h.removeprefix("instance::").removesuffix("[REAL]") for h in header]
    return {n: data[:, i] for i, n in enumerate(names)}


@each_archive
def test_ecos_command_line_simulates_each_archive_as_fmpy(name, standard, ecos_cli, tmp_path):
    fmu = archive_path(name, standard)
    done = subprocess.run([str(ecos_cli), "simulate", "--path", fmu, "--stepSize", str(H), "--stopTime", "1",
                           "--noParallel"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    output = done.stdout + done.stderr
    assert done.returncode == 0, output
    missing = [line for line in output.splitlines() if "is not provided" in line]
    assert all('"fmi3GetVersion"' in line for line in missing), missing
    csv = ecos_csv(tmp_path / f"{name}.csv")
    expected = fmpy.simulate_fmu(fmu, stop_time=1.0, step_size=H, output_interval=H)
    rows = np.searchsorted(expected["time"], csv["time"] - 1e-9)
    assert len(rows) > 300 and np.allclose(expected["time"][rows], csv["time"])
    for n in expected.dtype.names[1:]:
        assert np.all(np.isfinite(csv[n])), n
        # Ecos writes six decimals.
        assert np.max(np.abs(csv[n] - expected[n][rows])) <= 5e-7 + 1e-9 * np.max(np.abs(expected[n])), n


def test_cofmupy_runs_the_three_fmi2_archives_as_one_system(old_fmpy, tmp_path):
    """cofmupy 1.0.0 (FMI 2.0 Co-Simulation through fmpy 0.3.20) loads the three archives, wires
    them as the semi-active system and steps it 2 s: every series finite, the road exactly
    RoadProfile's own run in fmpy (cofmupy records the values after each step at the step's
    start time), the truck shaken by it and the valves within their range. Its Jacobi master's
    own conventions (what it sets before initialization and each step) are not ours to check."""
    out = tmp_path / "cofmupy.npz"
    steps = round(STOP / H)
    archives = [str(archive_path(name, "2.0")) for name in ("RoadProfile", "VehicleCargo", "ValveController")]
    done = subprocess.run([old_fmpy, str(HERE / "cofmupy_system.py"), *archives, str(steps), str(out)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    got = dict(np.load(out))
    assert len(got["time"]) == steps and all(np.isfinite(v).all() for v in got.values())
    road = fmpy.simulate_fmu(str(archive_path("RoadProfile", "2.0")), stop_time=STOP, output_interval=H,
                             start_values={"speed": 20.0}, output=["q1", "q2", "q3", "q4"])
    for q in ("q1", "q2", "q3", "q4"):
        assert np.array_equal(got[f"road.{q}"], road[q][1:]), q
    assert np.max(np.abs(got["truck.cargo2_acc_z"])) > 1.0, "the road did not shake the truck"
    for valve in ("valve.valve_rl", "valve.valve_rr"):
        assert ((got[valve] >= 0.0) & (got[valve] <= 1.0)).all(), valve
