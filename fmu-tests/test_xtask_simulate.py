"""`cargo xtask simulate` as a user runs it, on the packed FMU (`--fmu`, nothing is built): its
CSVs (a row of names, a row of units), parameters from the command line checked by the FMU
itself, the chosen columns and decimation, and `--spectral`'s table against the time domain's.
"""
import subprocess

import numpy as np
import pytest

from conftest import read_table, xtask


def simulate(fmu_path, out, *args):
    done = subprocess.run(xtask() + ["simulate", "--fmu", fmu_path, "--out", str(out), *args],
                          capture_output=True, text=True, timeout=600)
    return done.returncode, done.stdout, done.stderr


def simulated(fmu_path, out, *args):
    code, stdout, stderr = simulate(fmu_path, out, *args)
    assert code == 0, stdout + stderr
    return stdout


def rms_row(stdout, name):
    """The RMS table's row for `name`: its unit, then its numbers (the RMS per suspension, then E)."""
    row = next(line.split() for line in stdout.splitlines() if line.startswith(name + " "))
    return row[1], [float(x) for x in row[2:]]


def test_csv_columns_say_their_units_and_the_table_shows_g(fmu_path, tmp_path):
    stdout = simulated(fmu_path, tmp_path, "--stop-time", "3", "--suspension", "air")
    table, units = read_table(tmp_path / "air.csv")
    assert list(table)[:6] == ["time", "q1", "q2", "q3", "q4", "floor_acc_z"]
    assert units["time"] == "s" and units["q1"] == "m"
    assert units["floor_acc_z"] == "m/s2" and units["floor_acc_pitch"] == "rad/s2"
    assert units["seat_acc_z_Wk"] == "m/s2"
    assert len(table["time"]) == 1201
    kept = table["time"] >= 1.0
    for name, g in [("floor_acc_z", True), ("floor_acc_pitch", False), ("seat_acc_z_Wk", True)]:
        unit, (shown,) = rms_row(stdout, name)
        rms = np.sqrt(np.mean(table[name][kept] ** 2))
        assert unit == ("g" if g else "rad/s2")
        assert shown == pytest.approx(rms / 9.80665 if g else rms, rel=1e-5, abs=1e-6), name


def test_set_any_parameter(fmu_path, tmp_path):
    """The issue's case: a heavier cargo on a softer cushion runs, and changes the cargo's motion."""
    default = simulated(fmu_path, tmp_path / "default", "--stop-time", "5")
    heavy = simulated(fmu_path, tmp_path / "heavy", "--stop-time", "5", "--set", "Mc=5000", "--set", "Kc=2.6e5")
    assert "set: Mc=5000, Kc=260000" in heavy
    for name in ("cargo1_acc_z", "cargo2_acc_z"):
        before, after = rms_row(default, name)[1][:2], rms_row(heavy, name)[1][:2]
        assert all(abs(a / b - 1) > 0.01 for a, b in zip(after, before)), (name, before, after)
    # An enumeration by item name: rk4 is not the exact integrator, but close to it.
    simulated(fmu_path, tmp_path / "rk4", "--stop-time", "5", "--set", "integrator=rk4")
    exact, _ = read_table(tmp_path / "default" / "air.csv")
    runge, _ = read_table(tmp_path / "rk4" / "air.csv")
    for name in ("floor_acc_z", "cargo2_acc_z"):
        assert not np.array_equal(runge[name], exact[name]), name
        np.testing.assert_allclose(runge[name], exact[name], rtol=0, atol=1e-3 * np.max(np.abs(exact[name])))


@pytest.mark.parametrize("setting, says", [
    ("Mc=-1", "Mc = -1 is outside its range [1, 20000]"),
    ("Mc=nan", "Mc = NaN is not a finite number"),
    ("integrator=4", "integrator = 4 is outside its items (exact = 1, rk4 = 2, adaptive = 3)"),
    ("Bogus=1", "VehicleCargo has no parameter \"Bogus\""),
    ("P10_static=1", "calculated"),
])
def test_set_refuses_with_the_fmus_message(fmu_path, tmp_path, setting, says):
    code, stdout, stderr = simulate(fmu_path, tmp_path, "--stop-time", "2", "--set", setting)
    assert code != 0
    assert f"--set {setting.split('=')[0]}" in stderr and says in stderr, stderr
    assert not (tmp_path / "air.csv").exists()


def test_columns_and_decimation(fmu_path, tmp_path):
    simulated(fmu_path, tmp_path / "all", "--stop-time", "2", "--suspension", "leaf")
    simulated(fmu_path, tmp_path / "some", "--stop-time", "2", "--suspension", "leaf",
              "--columns", "h_rl,cargo2_acc_z,body_z", "--decimate", "4")
    every, _ = read_table(tmp_path / "all" / "leaf.csv")
    some, units = read_table(tmp_path / "some" / "leaf.csv")
    assert list(some) == ["time", "q1", "q2", "q3", "q4", "h_rl", "cargo2_acc_z", "body_z"]
    assert units["h_rl"] == "m" and units["body_z"] == "m"
    assert len(some["time"]) == 201                     # 800 steps: points 0, 4, ..., 800
    np.testing.assert_array_equal(some["time"], every["time"][::4])
    np.testing.assert_array_equal(some["cargo2_acc_z"], every["cargo2_acc_z"][::4])
    assert np.max(np.abs(some["h_rl"])) > 1e-4


def band_power(f, density, lo, hi):
    """The trapezoid integral over [lo, hi], the density interpolated linearly at the edges."""
    grid = np.concatenate([[lo], f[(f > lo) & (f < hi)], [hi]])
    return np.trapezoid(np.interp(grid, f, density), grid)


def table_rows(stdout, name):
    """Every table row for `name` (the RMS table's first, then the PSD table's)."""
    return [line.split() for line in stdout.splitlines() if line.split()[:1] == [name]
            and line.split()[1] in ("g", "rad/s2")]


def test_psd_csv_integrates_to_an_independent_welch_estimate(fmu_path, tmp_path):
    """The issue's check: the band power of psd_air.csv against scipy's Welch estimate of air.csv
    (with another segment length, so not the same computation), within 5 %."""
    from scipy import constants, signal
    stdout = simulated(fmu_path, tmp_path, "--suspension", "air", "--road-class", "C", "--speed", "25", "--psd")
    series, units = read_table(tmp_path / "air.csv")
    psd, psd_units = read_table(tmp_path / "psd_air.csv")
    assert list(psd)[0] == "frequency_Hz" and psd_units["frequency_Hz"] == "Hz"
    f = psd["frequency_Hz"]
    kept = series["time"] >= 1.0 - 1e-9
    lo, hi = 1.0, 100.0
    accelerations = [n for n, u in units.items() if u in ("m/s2", "rad/s2")]
    assert list(psd)[1:] == accelerations and len(accelerations) == 12
    for name in accelerations:
        linear = units[name] == "m/s2"
        assert psd_units[name] == ("g2/Hz" if linear else "(rad/s2)2/Hz"), name
        x = series[name][kept] / (constants.g if linear else 1.0)
        fw, pw = signal.welch(x, fs=1 / 0.0025, nperseg=1024)
        ours, theirs = band_power(f, psd[name], lo, hi), band_power(fw, pw, lo, hi)
        assert ours == pytest.approx(theirs, rel=0.05), name
        # The printed RMS over the band is the root of the CSV's band power (the edges interpolated).
        (row,) = table_rows(stdout, name)[1:]
        assert float(row[2]) == pytest.approx(np.sqrt(ours), rel=0.01), name
    # The engineer measured 0.563 Grms on the floor under the cargo, peak near 9.3 Hz.
    grms = np.sqrt(band_power(f, psd["floor_cargo_acc_z"], lo, hi))
    assert 0.5 < grms < 0.63
    assert 8 < f[np.argmax(psd["floor_cargo_acc_z"][1:]) + 1] < 10.5
    assert "floor_cargo_acc_z against the test profile astm-d4169-truck-2" in stdout
    assert "ISO 2631-1 comfort" in stdout and "awz" in stdout and "VDV" in stdout
    assert (tmp_path / "psd.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_spectral_gives_the_time_domains_table_without_steps(fmu_path, tmp_path):
    """`--spectral` prints the RMS table the time domain prints, of the stationary response: each
    RMS within 5 % of a 600 s time-domain run on the same road (whose own estimate scatters by
    about 1.5 %; xtask/tests/spectral.rs checks 2 % on 4000 s), is the root of its PSD CSV's
    integral, and writes no trace; the nonlinear mode is refused, naming the case."""
    args = ["--road-class", "C", "--speed", "25"]
    stepped = simulated(fmu_path, tmp_path / "time", *args, "--stop-time", "600")
    code, stdout, stderr = simulate(fmu_path, tmp_path / "spectral", *args, "--spectral", "--psd")
    assert code == 0, stdout + stderr
    assert "RMS of the stationary response" in stdout and "expected VDV" in stdout
    assert not (tmp_path / "spectral" / "air.csv").exists()
    assert "wall time" in stderr and "build" in stderr and "runs" in stderr
    psd, _ = read_table(tmp_path / "spectral" / "psd_air.csv")
    f = psd["frequency_Hz"]
    for name in list(psd)[1:]:
        unit, (air, leaf, e_rms, _) = rms_row(stdout, name)
        _, (air_t, leaf_t, _, _) = rms_row(stepped, name)
        assert air == pytest.approx(air_t, rel=0.05) and leaf == pytest.approx(leaf_t, rel=0.05), name
        assert e_rms == pytest.approx(100 * (1 - air / leaf), abs=0.02), name
        assert air == pytest.approx(np.sqrt(np.trapezoid(psd[name], f)), rel=1e-3), name
    code, stdout, stderr = simulate(fmu_path, tmp_path / "nonlinear", "--spectral", "--suspension", "air",
                                    "--set", "modelType=nonlinear", "--set", "integrator=adaptive")
    assert code != 0 and "case air" in stdout + stderr and "linear model" in stdout + stderr, stdout + stderr


def test_a_users_profile_is_compared_band_by_band(fmu_path, tmp_path):
    lab = tmp_path / "lab.csv"
    lab.write_text("# a flat lab spectrum, 0.01 g2/Hz from 2 to 32 Hz\nfrequency_Hz,g2_per_Hz\n2,0.01\n32,0.01\n")
    stdout = simulated(fmu_path, tmp_path, "--suspension", "air", "--stop-time", "20", "--profile", str(lab))
    assert f"the test profile {lab}: 0.548 Grms over 2-32 Hz" in stdout   # sqrt(0.01 * 30)
    bands = [line.split() for line in stdout.splitlines() if line[:1].isdigit() and "-" in line.split()[0]]
    assert [b[0] for b in bands] == ["2-4", "4-8", "8-16", "16-32"]
    for band in bands:
        lo, hi = map(float, band[0].split("-"))
        assert float(band[1]) == pytest.approx(np.sqrt(0.01 * (hi - lo)), abs=1e-4)
        ratio, side = float(band[3]), band[4]
        # "+": the band reaches above 20 Hz, the top of the model's range (docs/validity.md).
        assert side == ("above" if ratio > 1 else "below") + ("+" if hi > 20 else ""), band
        assert ratio == pytest.approx(float(band[2]) / float(band[1]), rel=2e-3, abs=1e-3)
    code, _, stderr = simulate(fmu_path, tmp_path, "--profile", str(tmp_path / "missing.csv"))
    assert code != 0 and "neither a built-in profile (astm-d4169-truck-1" in stderr
