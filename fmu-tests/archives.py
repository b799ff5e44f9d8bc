"""The six archives `cargo xtask fmu` packs, each FMU in FMI 2.0 and FMI 3.0, found where
`cargo xtask test` says (VEHICLECARGO_FMU, ROADPROFILE_FMI3_FMU, ...: xtask/src/python.rs), else
in target/fmu/ and target/fmu/fmi3/."""
import os

import pytest

from conftest import DEFAULT_FMU, packed

FMUS = ("VehicleCargo", "RoadProfile", "ValveController")
STANDARDS = ("2.0", "3.0")
ARCHIVES = [(name, standard) for name in FMUS for standard in STANDARDS]
IDS = [f"{name}-fmi{standard[0]}" for name, standard in ARCHIVES]


def archive_path(name, standard):
    variable = name.upper() + ("_FMU" if standard == "2.0" else "_FMI3_FMU")
    folder = DEFAULT_FMU.parent if standard == "2.0" else DEFAULT_FMU.parent / "fmi3"
    return packed(os.environ.get(variable, folder / f"{name}.fmu"), variable)


def each_archive(test):
    """`test(name, standard)` for each of the six archives."""
    return pytest.mark.parametrize(("name", "standard"), ARCHIVES, ids=IDS)(test)
