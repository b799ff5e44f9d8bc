"""The SSP systems that `cargo xtask fmu` packs (target/ssp/road_truck.ssp, semi_active.ssp), checked
against the SSP 1.0 schemas as pyssp-standard carries them: the SystemStructure.ssd and every
parameter set (.ssv) in the archive. The masters that read them (fmpy, libcosim) are lenient in
different ways, so the standard's own schema is the judge; a damaged copy shows it judges.
"""
import pathlib
import zipfile

import pytest
from pyssp_standard.ssd import SSD
from pyssp_standard.ssv import SSV
from xmlschema import XMLSchemaValidationError

from studies import loop_system as ls
from studies import road_system as rs
from conftest import packed

SYSTEMS = {"road_truck": (rs.ssp_file, "ROADTRUCK_SSP"), "semi_active": (ls.ssp_file, "SEMIACTIVE_SSP")}


@pytest.fixture(scope="module", params=sorted(SYSTEMS))
def unpacked(request, tmp_path_factory):
    """The archive's files in a directory of their own, and the list of its .ssv files."""
    file, variable = SYSTEMS[request.param]
    directory = tmp_path_factory.mktemp(request.param)
    with zipfile.ZipFile(packed(file(), variable)) as archive:
        archive.extractall(directory)
    ssvs = sorted(directory.glob("resources/*.ssv"))
    assert ssvs, f"{request.param}: no parameter set in the archive"
    return directory, ssvs


def test_the_system_structure_follows_the_ssp_schema(unpacked):
    directory, _ = unpacked
    ssd = SSD(directory / "SystemStructure.ssd")
    assert ssd.version == "1.0"
    ssd.__check_compliance__()


def test_every_parameter_set_follows_the_ssp_schema(unpacked):
    _, ssvs = unpacked
    for ssv in ssvs:
        SSV(ssv).__check_compliance__()


def test_a_system_structure_the_schema_forbids_is_refused(unpacked):
    """Connectors after the connections: the schema's sequence puts them before."""
    directory, _ = unpacked
    text = (directory / "SystemStructure.ssd").read_text(encoding="utf-8")
    assert text.count("</ssd:Connections>") == 1
    damaged = directory / "damaged.ssd"
    damaged.write_text(text.replace("</ssd:Connections>", "</ssd:Connections><ssd:Connectors/>"), encoding="utf-8")
    with pytest.raises(XMLSchemaValidationError):
        SSD(damaged).__check_compliance__()
