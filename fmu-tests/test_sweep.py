"""Parameter sweeps on Dask (python -m studies.sweep, cargo xtask sweep): the same numbers on a
LocalCluster as run by run by the harness runner, the native engine and the fmpy path row for
row, the engine-only metrics (grms, band_rms, psd, awz, vdv, lift_off) against their
definitions, a killed worker's runs rerun, --resume after a graceful and after a hard
interruption, an existing cluster reached by its address, and bad configs refused before any
run.

One LocalCluster of two single-threaded worker processes serves the module (the machine has two
cores); every sweep here is a few hundred milliseconds of FMU time.
"""
import json
import os
import pathlib
import subprocess
import sys
import textwrap
import time

import fmpy
import numpy as np
import pandas as pd
import pytest

from studies import sweep
from studies.engine import ENGINE_ENV, Case, Engine, Road, read_f64
from studies.sweep.main import main as sweep_main
from studies.sweep.metrics import STANDARD_GRAVITY, find_peaks, run_metrics

HERE = pathlib.Path(__file__).resolve().parent
OUTPUTS = ["floor_acc_z", "cargo1_acc_z", "cargo2_acc_z", "cargo2_acc_pitch"]

TINY = """
name = "{name}"
fmu = "{fmu}"
outputs = {outputs}
[road]
class = "B"
speed = [15.0, 20.0]
duration = 2.0
warmup = 0.5
seeds = [3, 4]
[parameters]
Mc = [1000.0, 5000.0]
[cases.leaf]
rearSuspension = "leaf"
[cases.air]
RF = [0.5e6, 8e6]
P10 = {{ calculated = "P10_static" }}
[metrics]
rms = true
peak = true
psd_peaks = {{ count = 2, nperseg = 128 }}
E = {{ baseline = "leaf", of = ["rms", "ms"] }}
"""


def write_config(directory, fmu_path, name="tiny", text=TINY, **extra):
    path = pathlib.Path(directory) / f"{name}.toml"
    path.write_text(text.format(name=name, fmu=fmu_path, outputs=json.dumps(OUTPUTS), **extra))
    return path


def crate_road(fmu_path, directory, r, n, h):
    """(n, 4): the road crate's road of the run's road table, as the engine holds it."""
    unzipped = pathlib.Path(directory) / "unzipped"
    if not unzipped.exists():
        fmpy.extract(str(fmu_path), str(unzipped))
    path = pathlib.Path(directory) / "road.f64"
    engine = Engine(unzipped)
    try:
        engine.run(Case(id="road", step=h, steps=n, outputs=["floor_acc_z"], write_inputs=str(path),
                        inputs=Road(r["class"], r["seed"], r["speed"], 0.0, r["wheelbase"])))
    finally:
        engine.close()
    return read_f64(path, 4)


@pytest.mark.parametrize("spectral", [False, True])
def test_the_engines_psd_peaks_are_scipys_on_its_own_curve(fmu_path, tmp_path, spectral):
    """The engine answers `psd_peaks` with the peaks (signal::peaks) instead of the curve: asked
    for both, its peaks are exactly scipy's find_peaks on the curve it sends, in the time domain
    (Welch) and in the spectral engine (the exact PSD on its grid), and at least one is found."""
    unzipped = tmp_path / "unzipped"
    fmpy.extract(str(fmu_path), str(unzipped))
    engine = Engine(unzipped)
    outputs = ["floor_acc_z", "cargo2_acc_z", "cargo2_acc_pitch"]
    try:
        answer = engine.run(Case(id="peaks", step=0.0025, steps=24000, skip=400, outputs=outputs,
                                 inputs=Road("C", 3, 20.0, 0.0), psd=outputs, segment=1024, keep_psd=True,
                                 peaks=(0.5, 30.0, 0.05), spectral=spectral))
    finally:
        engine.close()
    for o in outputs:
        got = answer["outputs"][o]
        curve = got["psd"]
        expected = find_peaks(np.asarray(curve["frequency_hz"]), np.asarray(curve["density"]), (0.5, 30.0), 0.05)
        assert [tuple(p) for p in got["peaks"]] == expected, o
        assert expected, f"{o}: no peak to compare"


def assert_metrics_close(got, expected, where):
    """The engine's reductions against numpy's of the same rows: sums in another order (a few
    ulps), Welch by another FFT (a few ulps of the largest density), peaks and frequencies exact."""
    for col, value in expected.items():
        if np.isnan(value):
            assert np.isnan(got[col]), (where, col)
        elif col.startswith("peak.") or "_hz." in col:
            assert got[col] == value, (where, col, got[col], value)
        else:
            assert np.isclose(got[col], value, rtol=1e-9, atol=0.0), (where, col, got[col], value)


def metric_cols(table):
    return [c for c in table.columns if c.split(".")[0] in ("rms", "ms", "peak") or c.startswith(("psd_", "E_"))]


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def tiny(fmu_path, tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    return write_config(d, fmu_path), d / "target"


@pytest.fixture(scope="module")
def serial_table(tiny):
    config, target = tiny
    plan = sweep.load(config, target_dir=target / "serial")
    report = sweep.execute(plan, serial=True, progress=False)
    assert report["executed"] == len(plan.runs) == 24 and report["failed"] == 0
    return report["table"].set_index("run_id")


def test_cluster_gives_the_numbers_of_the_harness_runner(client, tiny, serial_table, run_fmu, fmu_path, tmp_path):
    """Two workers, each reusing its engine's instance with fmi2Reset, against fresh instances
    driven by conftest.run_fmu (fmpy's own setReal/doStep/getReal) on the same road, run by run:
    the same rows (the reductions to a few ulps)."""
    config, target = tiny
    plan = sweep.load(config, target_dir=target / "cluster")
    report = sweep.execute(plan, scheduler=client, progress=False)
    table = report["table"].set_index("run_id")
    assert report["executed"] == 24 and report["failed"] == 0 and len(table) == 24
    assert table["instance_run"].max() > 1, "no instance ran twice: fmi2Reset was never used"
    assert table["worker"].nunique() == 2
    cols = metric_cols(table)
    pd.testing.assert_frame_equal(table.loc[serial_table.index, cols], serial_table[cols])

    h, warm = plan.settings["step"], int(round(0.5 / plan.settings["step"]))
    for spec in plan.runs:
        r = spec["road"]
        start = dict(spec["params"])
        if spec["calculated"]:
            static = run_fmu(start, np.zeros((1, 4)), h, read=["P10_static"])["P10_static"][0]
            start["P10"] = static
            assert table.loc[spec["run_id"], "P10"] == static
        u = crate_road(fmu_path, tmp_path, r, spec["steps"], h)
        y = run_fmu(start, u, h, read=OUTPUTS)
        expected = run_metrics(np.column_stack([y[o][1:] for o in OUTPUTS])[warm:], OUTPUTS,
                               plan.settings["metrics"], h)
        got = table.loc[spec["run_id"]]
        assert_metrics_close(got, expected, (spec["case"], spec["params"]))
        if spec["case"] == "air":
            base = table.loc[spec["baseline_id"]]
            assert base["case"] == "leaf" and base["Mc"] == got["Mc"] and base["seed"] == got["seed"]
            for o in OUTPUTS:
                assert got[f"E_rms.{o}"] == (base[f"rms.{o}"] - got[f"rms.{o}"]) / base[f"rms.{o}"]
                assert np.isclose(got[f"E_ms.{o}"], 1 - (got[f"rms.{o}"] / base[f"rms.{o}"]) ** 2, rtol=1e-12)
    summary = pd.read_csv(plan.out_dir / "summary.csv")
    assert len(summary) == 24 // 2 and (summary["seeds"] == 2).all()


def test_the_fmpy_path_gives_the_native_rows(tiny, serial_table):
    """--fmpy steps the FMU from Python (fmpy's FMU2Slave) on the road the engine writes out:
    every row the native engine's, the reductions to a few ulps."""
    config, target = tiny
    plan = sweep.load(config, target_dir=target / "fmpy")
    report = sweep.execute(plan, serial=True, progress=False, driver="fmpy")
    table = report["table"].set_index("run_id")
    assert report["failed"] == 0 and report["info"]["driver"] == "fmpy" and len(table) == len(serial_table)
    for run_id, native in serial_table.iterrows():
        assert_metrics_close(table.loc[run_id], native[metric_cols(serial_table)].to_dict(), run_id)
    assert (table["P10"].dropna() == serial_table["P10"].dropna()).all()



def test_an_isotropic_road(fmu_path, tmp_path):
    """coherence = "isotropic" (docs/sweeps.md): the engine's isotropic road, the same rows by
    the native engine and by the fmpy path, and another road than the independent tracks'."""
    rows = {}
    for name, extra in [("isotropic", 'coherence = "isotropic"\n'), ("independent", "")]:
        text = TINY.replace("seeds = [3, 4]\n", "seeds = [3]\n" + extra)
        plan = sweep.load(write_config(tmp_path, fmu_path, name=name, text=text), target_dir=tmp_path / name)
        assert plan.settings["coherence"] == ("isotropic" if extra else None)
        for driver in ("native", "fmpy"):
            report = sweep.execute(plan, serial=True, progress=False, **({"driver": "fmpy"} if driver == "fmpy" else {}))
            assert report["failed"] == 0, report["table"]["error"].tolist()
            rows[name, driver] = report["table"].set_index("run_id")
    native, fmpy_rows = rows["isotropic", "native"], rows["isotropic", "fmpy"]
    for run_id, row in native.iterrows():
        assert_metrics_close(fmpy_rows.loc[run_id], row[metric_cols(native)].to_dict(), run_id)
    order = ["case", "Mc", "RF", "road_speed"]
    cols = metric_cols(native)
    isotropic, independent = (rows[name, "native"].sort_values(order) for name in ("isotropic", "independent"))
    assert not np.allclose(isotropic[cols].to_numpy(float), independent[cols].to_numpy(float))


SPECTRAL = """
name = "spectral"
fmu = "{fmu}"
outputs = ["floor_acc_z", "cargo2_acc_z", "floor_acc_pitch", "seat_acc_z_Wk", "cushion1_margin", "cushion2_margin"]
[road]
class = ["B", "E"]
speed = 20.0
duration = 6.0
warmup = 0.5
seeds = [1]
[metrics]
rms = ["floor_acc_z", "seat_acc_z_Wk"]
grms = {{ outputs = ["floor_acc_z", "cargo2_acc_z"], band = [1.0, 100.0], nperseg = 512 }}
band_rms = {{ outputs = ["floor_acc_pitch"], band = [0.5, 20.0], nperseg = 512 }}
psd = {{ outputs = ["floor_acc_z", "floor_acc_pitch"], nperseg = 512 }}
awz = true
vdv = true
lift_off = true
"""


def test_spectral_comfort_and_lift_off_metrics(fmu_path, tmp_path):
    """grms is the band RMS in g of the PSD the run exports (its integral over the band), band_rms
    the same in the output's unit, awz of the Wk-weighted seat acceleration is its RMS, VDV lies
    between its fourth-power bound and the RMS one, lift_off is a fraction, above zero only on a
    road rough enough to lift the cargo."""
    config = tmp_path / "spectral.toml"
    config.write_text(SPECTRAL.format(fmu=fmu_path))
    plan = sweep.load(config, target_dir=tmp_path / "target")
    report = sweep.execute(plan, serial=True, progress=False)
    table = report["table"].set_index("road_class")
    assert report["failed"] == 0, table["error"].tolist()
    for run_id, row in report["table"].set_index("run_id").iterrows():
        psd = pd.read_csv(plan.out_dir / "psd" / f"{run_id}.csv")
        assert list(psd.columns) == ["frequency_Hz", "floor_acc_z", "floor_acc_pitch"]
        f = psd["frequency_Hz"].to_numpy()
        inside = (f >= 1.0) & (f <= 100.0)
        grms = np.sqrt(np.trapezoid(psd["floor_acc_z"].to_numpy()[inside], f[inside]))   # g²/Hz
        assert np.isclose(row["grms.floor_acc_z"], grms, rtol=0.02), (row["grms.floor_acc_z"], grms)
        assert 0.0 < row["grms.floor_acc_z"] < row["rms.floor_acc_z"] / STANDARD_GRAVITY
        band = (f >= 0.5) & (f <= 20.0)
        pitch = np.sqrt(np.trapezoid(psd["floor_acc_pitch"].to_numpy()[band], f[band]))   # (rad/s²)²/Hz
        assert np.isclose(row["band_rms.floor_acc_pitch"], pitch, rtol=0.02)
        awz, vdv = row["awz.seat_acc_z_Wk"], row["vdv.seat_acc_z_Wk"]
        assert np.isclose(awz, row["rms.seat_acc_z_Wk"], rtol=1e-9)
        duration = 6.0
        assert awz * duration ** 0.25 <= vdv * (1 + 1e-9)       # VDV⁴/T = mean y⁴ >= (mean y²)²
        for o in ("cushion1_margin", "cushion2_margin"):
            assert 0.0 <= row[f"lift_off.{o}"] <= 1.0
    assert table.loc["B", "lift_off.cushion2_margin"] == 0.0
    assert table.loc["E", "grms.cargo2_acc_z"] > 3 * table.loc["B", "grms.cargo2_acc_z"]


def test_method_spectral_runs_every_case_without_steps(fmu_path, tmp_path, serial_table):
    """method = "spectral" (docs/sweeps.md): every run by the spectral engine, whose figures are
    the stationary response's: the same for every seed, and scaled as a linear model's must be by
    the road's amplitude (class D's elevation is 4 times class B's: every RMS 4 times, E the
    same); P10 is copied from P10_static as in the time domain."""
    text = (TINY.replace('name = "{name}"\n', 'name = "{name}"\nmethod = "spectral"\n')
            .replace('class = "B"', 'class = ["B", "D"]').replace("peak = true\n", ""))
    plan = sweep.load(write_config(tmp_path, fmu_path, name="by_spectrum", text=text), target_dir=tmp_path / "target")
    report = sweep.execute(plan, serial=True, progress=False)
    table = report["table"]
    assert report["failed"] == 0 and len(table) == 48, table["error"].tolist()
    assert report["info"]["method"] == "spectral"
    rms = [c for c in table.columns if c.startswith("rms.")]
    e = [c for c in table.columns if c.startswith("E_")]
    assert rms and e
    order = ["case", "Mc", "RF", "road_speed", "road_class", "seed"]
    table = table.sort_values(order, na_position="first").reset_index(drop=True)
    three, four = table[table["seed"] == 3].reset_index(drop=True), table[table["seed"] == 4].reset_index(drop=True)
    pd.testing.assert_frame_equal(three[rms + e], four[rms + e])
    b, d = table[table["road_class"] == "B"].reset_index(drop=True), table[table["road_class"] == "D"].reset_index(drop=True)
    np.testing.assert_allclose(d[rms].to_numpy(float), 4 * b[rms].to_numpy(float), rtol=1e-12)
    np.testing.assert_allclose(d[e].to_numpy(float), b[e].to_numpy(float), rtol=1e-9, atol=1e-9)
    stepped = serial_table[serial_table["case"] == "air"].groupby("Mc")["P10"].first()
    for mc, p10 in table[table["case"] == "air"].groupby("Mc")["P10"].first().items():
        assert p10 == stepped[mc], (mc, p10, stepped[mc])


def test_a_killed_workers_run_is_rerun(client, tiny, serial_table, tmp_path):
    """A task kills its own worker process (SIGKILL) on its first attempt, mid-sweep: the
    scheduler reruns it (and whatever else that worker held) on a live worker; nothing is lost."""
    config, target = tiny
    plan = sweep.load(config, target_dir=target / "killed")
    marker = tmp_path / "killed.pid"
    victim = plan.runs[5]["run_id"]
    report = sweep.execute(plan, scheduler=client, progress=False, faults={victim: {"kill_once": str(marker)}})
    assert marker.exists(), "the fault was not injected"
    table = report["table"].set_index("run_id")
    assert report["failed"] == 0 and len(table) == 24 and table["error"].isna().all()
    killed_pid = marker.read_text()
    assert not table.loc[victim, "worker"].endswith(f":{killed_pid}"), "the run's row came from the dead process"
    cols = metric_cols(table)
    pd.testing.assert_frame_equal(table.loc[serial_table.index, cols], serial_table[cols])
    client.wait_for_workers(2, timeout=60)      # the nanny restarted the worker for the next test


def test_resume_skips_the_runs_of_an_interrupted_sweep(tiny, serial_table):
    config, target = tiny
    plan = sweep.load(config, target_dir=target / "resume")

    def interrupt_after_five(row, seen=[]):
        seen.append(row)
        if len(seen) == 5:
            raise KeyboardInterrupt

    first = sweep.execute(plan, serial=True, progress=False, on_row=interrupt_after_five)
    assert first["interrupted"] and first["executed"] == 5
    kept = pd.read_parquet(plan.out_dir / "results.parquet")
    assert len(kept) == 5

    again = sweep.execute(plan, serial=True, progress=False, resume=True)
    assert again["skipped"] == 5 and again["executed"] == 19 and not again["interrupted"]
    table = again["table"].set_index("run_id")
    assert len(table) == 24
    pd.testing.assert_series_equal(table.loc[kept["run_id"], "wall_s"], kept.set_index("run_id")["wall_s"])
    cols = metric_cols(table)
    pd.testing.assert_frame_equal(table.loc[serial_table.index, cols], serial_table[cols])

    nothing = sweep.execute(plan, serial=True, progress=False, resume=True)
    assert nothing["executed"] == 0 and nothing["skipped"] == 24 and len(nothing["table"]) == 24
    fresh = sweep.execute(plan, serial=True, progress=False)          # without --resume: afresh
    assert fresh["executed"] == 24 and fresh["skipped"] == 0


def test_resume_after_a_hard_kill_keeps_the_written_parts(tiny):
    """The sweep process dies without cleaning up (os._exit after the 5th row, batches of 2):
    the part files written so far are what --resume finds."""
    config, target = tiny
    out = target / "hard"
    script = textwrap.dedent(f"""
        import os
        from studies import sweep
        plan = sweep.load({str(config)!r}, target_dir={str(out)!r})
        rows = []
        def die(row):
            rows.append(row)
            if len(rows) == 5:
                os._exit(9)
        sweep.execute(plan, serial=True, progress=False, batch=2, on_row=die)
    """)
    done = subprocess.run([sys.executable, "-c", script], cwd=HERE.parent, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 9, done.stderr
    plan = sweep.load(config, target_dir=out)
    assert not (plan.out_dir / "results.parquet").exists()
    assert len(list((plan.out_dir / "parts").glob("part-*.parquet"))) == 2
    again = sweep.execute(plan, serial=True, progress=False, resume=True)
    assert again["skipped"] == 4 and again["executed"] == 20 and len(again["table"]) == 24
    assert not (plan.out_dir / "parts").exists()


@pytest.fixture
def dask_cluster(tmp_path):
    """`dask scheduler` and one `dask worker` as a user would start them, on the loopback, in
    a folder where neither the sweep package nor the FMU nor the engine can be found."""
    place = tmp_path / "elsewhere"
    place.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", ENGINE_ENV)}
    info = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(info)], cwd=place, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        procs.append(subprocess.Popen([sys.executable, "-m", "dask", "worker", address, "--host", "127.0.0.1",
                                       "--no-nanny", "--nthreads", "1", "--no-dashboard",
                                       "--local-directory", str(place)],
                                      cwd=place, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_an_existing_cluster_by_its_address(dask_cluster, tiny, serial_table, capsys):
    """`python -m studies.sweep CONFIG --scheduler tcp://...` (its main, in this process): the sweep
    ships its code, the FMU and the engine to a scheduler and a worker that have none of them."""
    config, target = tiny
    out = target / "remote"
    assert sweep_main([str(config), "--scheduler", dask_cluster, "--target-dir", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr()
    assert "| case | Mc | RF | P10 | road_speed | road_length | seeds |" in printed.out
    assert f"cluster {dask_cluster}, 1 worker" in printed.err
    table = pd.read_parquet(out / "sweeps" / "tiny" / "results.parquet").set_index("run_id")
    cols = metric_cols(table)
    pd.testing.assert_frame_equal(table.loc[serial_table.index, cols], serial_table[cols])


SYSTEM = """
name = "system"
system = "{ssp}"
outputs = {outputs}
[road]
class = ["B", "C"]
speed = 20.0
duration = 2.0
warmup = 0.5
seeds = [1, 2]
coherence = 0.3
[cases.leaf]
rearSuspension = "leaf"
[cases.air]
RF = 8e6
[metrics]
rms = true
E = {{ baseline = "leaf" }}
"""


def test_a_system_with_roadprofile(client, fmu_path, tmp_path, run_fmu):
    """system = road_truck.ssp: RoadProfile (from the SSP) makes the road, VehicleCargo (from
    the SSP) runs on it, as libcosim holds the connection: q(t_k) over step k. On the cluster and
    serially the same, and the same as road_system's RoadProfile alone feeding conftest.run_fmu."""
    from studies import road_system
    ssp = pathlib.Path(road_system.ssp_file())
    if not ssp.is_file():
        pytest.fail(f"{ssp} missing: `cargo xtask fmu` packs it", pytrace=False)
    config = tmp_path / "system.toml"
    config.write_text(SYSTEM.format(ssp=ssp, outputs=json.dumps(OUTPUTS)))
    plan = sweep.load(config, target_dir=tmp_path / "target")
    assert plan.layout == {"vehicle": "resources/VehicleCargo.fmu", "road": "resources/RoadProfile.fmu"}
    cluster = sweep.execute(plan, scheduler=client, progress=False)["table"].set_index("run_id")
    serial = sweep.execute(plan, serial=True, progress=False)["table"].set_index("run_id")
    cols = metric_cols(serial)
    assert serial["error"].isna().all() and len(serial) == 8
    pd.testing.assert_frame_equal(cluster.loc[serial.index, cols], serial[cols])
    h = plan.settings["step"]
    n = int(round(2.5 / h))
    for spec in plan.runs[:: 3]:
        r = spec["road"]
        overrides = {"RoadProfile.seed": r["seed"], "RoadProfile.road_class": "ABCDEFGH".index(r["class"]) + 1,
                     "RoadProfile.lr_correlation": 0.3}
        q = road_system.road_alone(str(ssp), n - 1, h, overrides)
        start = road_system.starts(str(ssp), "VehicleCargo")
        start.update(spec["params"])
        y = run_fmu(start, q, h, read=OUTPUTS)
        expected = run_metrics(np.column_stack([y[o][1:] for o in OUTPUTS])[int(round(0.5 / h)):], OUTPUTS,
                               plan.settings["metrics"], h)
        assert_metrics_close(serial.loc[spec["run_id"]], expected, (spec["case"], r))
    assert serial.loc[serial["road_class"] == "C", "rms.cargo2_acc_z"].mean() > \
        1.5 * serial.loc[serial["road_class"] == "B", "rms.cargo2_acc_z"].mean()



def test_a_system_refuses_an_isotropic_road(tmp_path):
    """RoadProfile has no isotropic tracks (docs/model.md): a system sweep asking for them is
    refused, naming the entry."""
    from studies import road_system
    config = tmp_path / "system.toml"
    text = SYSTEM.format(ssp=road_system.ssp_file(), outputs=json.dumps(OUTPUTS))
    config.write_text(text.replace("coherence = 0.3", 'coherence = "isotropic"'))
    with pytest.raises(sweep.ConfigError) as refused:
        sweep.load(config, target_dir=tmp_path / "target")
    assert any(m.startswith("road.coherence: ") and "'isotropic'" in m for m in refused.value.messages), \
        refused.value.messages


BAD = [
    ("[parameters]\nMcc = [1000.0]", "parameters.Mcc: the FMU has no parameter 'Mcc' (did you mean 'Mc'?)"),
    ("[parameters]\nMc = [1000.0, 50000.0]", "parameters.Mc[1]: 50000 is above the maximum 20000"),
    ("[parameters]\nRF = { start = 0.0, stop = 1e6, num = 3 }", "parameters.RF[0]: 0 is below the minimum 1e4"),
    ("[parameters]\nrearSuspension = \"coil\"", "parameters.rearSuspension: 'coil' is not an item of rearSuspension"),
    ("[parameters]\nfloor_acc_z = 1.0", "parameters.floor_acc_z: floor_acc_z is output"),
    ("[random]\nsamples = 3\nseed = 1\nKc = { uniform = [2e9, 3e9] }", "random.Kc (sample"),
    ("[metrics]\nrmss = true", "metrics.rmss: unknown metric (did you mean 'rms'?)"),
    ("[metrics]\npsd_peaks = { nperseg = 1000 }", "metrics.psd_peaks.nperseg: must be a power of two"),
    ("[metrics]\ngrms = [\"cargo2_acc_pitch\"]", "metrics.grms: cargo2_acc_pitch is not an acceleration"),
    ("[metrics]\nE = { baseline = \"coil\" }", "metrics.E.baseline: 'coil' is not a case"),
    ("[metrics]\nrms = [\"cargo3_acc_z\"]", "metrics.rms: 'cargo3_acc_z' is not among the recorded outputs"),
    ("[roads]\nclass = \"B\"", "roads: unknown entry (did you mean 'road'?)"),
    ("method = \"fft\"", "method: must be one of time, spectral, not 'fft'"),
    ("method = \"spectral\"\n[cases.heavy]\nmodelType = \"nonlinear\"\nintegrator = \"adaptive\"",
     "cases.heavy: case 'heavy' runs the nonlinear mode"),
    ("method = \"spectral\"\n[metrics]\npeak = true", "metrics.peak: method = \"spectral\" has no time series"),
]


@pytest.mark.parametrize("extra, message", BAD, ids=[m.split(":")[0] for _, m in BAD])
def test_a_bad_config_is_refused_naming_the_entry(fmu_path, tmp_path, extra, message):
    text = f'fmu = "{fmu_path}"\n{extra}\n[road]\nlength = 10.0\nseeds = [1]\n'
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(sweep.ConfigError) as refused:
        sweep.load(path, target_dir=tmp_path / "target")
    assert any(m.startswith(message) for m in refused.value.messages), refused.value.messages


def test_the_command_line_refuses_before_starting_anything(fmu_path, tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(f'fmu = "{fmu_path}"\n[cases.air]\nMc = 1e6\n[road]\nlength = 10.0\nseeds = [1]\n'
                    '[metrics]\npeaks = true\n')
    assert sweep_main([str(path), "--target-dir", str(tmp_path / "target")]) == 2
    printed = capsys.readouterr()
    assert "cases.air.Mc: 1e+06 is above the maximum 20000" in printed.err
    assert "metrics.peaks: unknown metric (did you mean 'peak'?)" in printed.err
    assert "nothing was run" in printed.err and printed.out == ""
    assert not (tmp_path / "target").exists()


def test_the_example_configs_are_valid(fmu_path):
    """sweeps/*.toml check out against the packed FMU (and say how many runs they make)."""
    examples = sorted((HERE.parent / "sweeps").glob("*.toml"))
    assert examples
    from studies import road_system
    ssp = road_system.ssp_file()
    counts = {p.stem: len(sweep.load(p, fmu=ssp if "system =" in p.read_text() else fmu_path).runs)
              for p in examples}
    assert counts["paper-fig9"] == 20 and counts["grid-speed-class-load-rf"] == 540
    assert counts["grid-speed-class-load-rf-spectral"] == 540
