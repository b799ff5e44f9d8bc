"""The reference results every archive carries (FMI-LS-REF: extra/org.fmi-standard.fmi-ls-ref/):
fmpy, given the manifest's experiment and stimuli and nothing else, reproduces each result CSV to
1e-9 of each column's peak; a damaged value is caught; the stimuli are the references they are
said to be (VehicleCargo runs on RoadProfile's road, ValveController on VehicleCargo's sensors).
"""
import zipfile
import xml.etree.ElementTree as ET

import fmpy
import numpy as np
import pytest
from fmpy.util import read_csv

from archives import archive_path, each_archive

FOLDER = "extra/org.fmi-standard.fmi-ls-ref/"
LS = "{http://fmi-standard.org/fmi-ls-manifest}"
TOLERANCE = 1e-9                        # of each column's peak
STIMULI = {"VehicleCargo": True, "RoadProfile": False, "ValveController": True}


def experiment(fmu, tmp_path):
    """The manifest's one experiment of the archive at `fmu`: its times, and its stimuli (None
    when it has none) and references as fmpy reads CSV files."""
    with zipfile.ZipFile(fmu) as archive:
        root = ET.fromstring(archive.read(FOLDER + "fmi-ls-manifest.xml"))
        assert root.tag == "fmiReferences"
        assert root.get(LS + "fmi-ls-name") == "org.fmi-standard.fmi-ls-ref"
        assert root.get(LS + "fmi-ls-version") == "1.0.0-rc.1"
        (element,) = root.findall("Experiment")

        def table(tag):
            found = element.find(tag)
            if found is None:
                return None
            path = tmp_path / found.get("source")
            path.write_bytes(archive.read(FOLDER + found.get("source")))
            return read_csv(path)

        times = {key: float(element.get(key)) for key in ("startTime", "stopTime", "stepSize")}
        return times, table("Stimuli"), table("References")


def deviations(result, reference):
    """{column: worst |result - reference| / peak of the reference column} over the columns whose
    worst deviation exceeds TOLERANCE; a column of zeros allows none at all."""
    assert np.array_equal(result["time"], reference["time"]), "the same output points"
    worst = {}
    for name in reference.dtype.names[1:]:
        peak = np.max(np.abs(reference[name]))
        error = np.max(np.abs(result[name] - reference[name]))
        if error > TOLERANCE * peak:
            worst[name] = error / peak if peak > 0 else np.inf
    return worst


def rerun(fmu, times, stimuli, reference):
    return fmpy.simulate_fmu(fmu, start_time=times["startTime"], stop_time=times["stopTime"],
                             output_interval=times["stepSize"], input=stimuli,
                             output=list(reference.dtype.names[1:]))


@each_archive
def test_fmpy_reproduces_the_reference_results(name, standard, tmp_path):
    fmu = archive_path(name, standard)
    times, stimuli, reference = experiment(fmu, tmp_path)
    assert (stimuli is not None) == STIMULI[name], "stimuli exactly where the FMU has inputs to drive"
    assert times["stopTime"] - times["startTime"] >= 2.0 and len(reference) > 100, "a few seconds"
    for column in reference.dtype.names[1:]:
        assert np.ptp(reference[column]) > 0, f"{column} moves: a constant would check little"
    assert deviations(rerun(fmu, times, stimuli, reference), reference) == {}


@pytest.mark.parametrize("standard", ["2.0", "3.0"])
def test_a_damaged_reference_value_is_caught(standard, tmp_path):
    fmu = archive_path("VehicleCargo", standard)
    times, stimuli, reference = experiment(fmu, tmp_path)
    result = rerun(fmu, times, stimuli, reference)
    assert deviations(result, reference) == {}
    column = reference.dtype.names[1]
    damaged = reference.copy()
    damaged[column][len(damaged) // 2] += 10 * TOLERANCE * np.max(np.abs(reference[column]))
    assert list(deviations(result, damaged)) == [column]


@pytest.mark.parametrize("standard", ["2.0", "3.0"])
def test_the_stimuli_are_the_references_upstream(standard, tmp_path):
    """VehicleCargo's road is RoadProfile's reference q1..q4; ValveController's sensors are
    VehicleCargo's reference outputs of the same names: bit for bit, as the CSVs hold them."""
    tables = {name: experiment(archive_path(name, standard), tmp_path) for name in STIMULI}  # files named by FMU
    for downstream, upstream in (("VehicleCargo", "RoadProfile"), ("ValveController", "VehicleCargo")):
        stimuli, reference = tables[downstream][1], tables[upstream][2]
        for column in stimuli.dtype.names:
            assert np.array_equal(stimuli[column], reference[column]), (downstream, column)
