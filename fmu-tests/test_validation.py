"""The package and its modelDescription.xml against docs/interface.md (static: the binary is not run)."""
import xml.etree.ElementTree as ET
import zipfile

import pytest
from fmpy.validation import validate_fmu

from studies import reference_model as rm

OUTPUT_UNITS = dict(zip(rm.OUTPUT_NAMES, ["m/s2", "rad/s2", "rad/s2"] * 3 + ["m/s2"]))
PARAMETER_UNITS = {
    "RF": "Pa.s/kg", "P10": "Pa", "Kc": "N/m3", "Cc": "N.s/m3", "Mc": "kg",
    "cargo_length": "m", "cargo_width": "m", "cargo_height": "m", "L9": "m",
    **{n: "kg" for n in ("Mb", "Ms", "Mfl", "Mfr", "Mrl", "Mrr")},
    "Ib_pitch": "kg.m2", "Ib_roll": "kg.m2", "Ks": "N/m", "Cs": "N.s/m",
    **{"K" + c: "N/m" for c in rm.CORNERS}, **{"C" + c: "N.s/m" for c in rm.CORNERS},
    **{"Kt" + c: "N/m" for c in rm.CORNERS}, **{"Ct" + c: "N.s/m" for c in rm.CORNERS},
    **{f"L{i}": "m" for i in range(1, 7)},
    "A0": "m2", "gamma": "1", "nu": "m2", "alpha": "m", "V10": "m3", "V20": "m3",
    "R": "J/(kg.K)", "T0": "K", "PA": "Pa", "rk4_step": "s", "cargo_split": "1", "rtol": "1",
}
ENUMERATIONS = {"rearSuspension": ("SuspensionType", {"air": 1, "leaf": 2}),
                "integrator": ("Integrator", {"exact": 1, "rk4": 2, "adaptive": 3}),
                "levelling": ("Levelling", {"off": 1, "on": 2}),
                "modelType": ("ModelType", {"linear": 1, "nonlinear": 2})}
CALCULATED = {"P10_static": "Pa", "P10_used": "Pa", "Ic_pitch": "kg.m2", "Ic_roll": "kg.m2",
              "Ic2_pitch": "kg.m2", "Ic2_roll": "kg.m2"}
FORMER_LOCAL_UNITS = {**{n: "Pa" for n in rm.PRESSURE_NAMES}, **{n: "m" for n in rm.H_NAMES}}
LOCAL_UNITS = {**{n: ("rad" if n.endswith(("pitch", "roll")) else "m") for n in rm.DOF_NAMES},
               **{n: ("rad/s" if "pitch" in n or "roll" in n else "m/s") for n in rm.VEL_NAMES}}
CAPABILITIES = dict(
    canHandleVariableCommunicationStepSize=True, canInterpolateInputs=True,
    maxOutputDerivativeOrder=1, canGetAndSetFMUstate=True, canSerializeFMUstate=True,
    providesDirectionalDerivative=True, canBeInstantiatedOnlyOncePerProcess=False,
    canNotUseMemoryManagementFunctions=True, canRunAsynchronuously=False, needsExecutionTool=False)


def test_validate_fmu_finds_no_problems(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_archive_layout(fmu_path, model_description):
    names = set(zipfile.ZipFile(fmu_path).namelist())
    assert {"modelDescription.xml", "binaries/linux64/VehicleCargo.so",
            "documentation/index.html", "documentation/model_side.svg",
            "documentation/model_rear.svg"} <= names
    page = zipfile.ZipFile(fmu_path).read("documentation/index.html").decode()
    assert 'src="model_side.svg"' in page and 'src="model_rear.svg"' in page
    assert model_description.fmiVersion == "2.0"
    assert model_description.coSimulation.modelIdentifier == "VehicleCargo"
    assert model_description.modelExchange.modelIdentifier == "VehicleCargo"
    assert model_description.guid and "@" not in model_description.guid


def test_capabilities(model_description):
    cs = model_description.coSimulation
    for flag, value in CAPABILITIES.items():
        assert getattr(cs, flag) == value, flag


def test_default_experiment(model_description):
    de = model_description.defaultExperiment
    assert (float(de.startTime), float(de.stopTime), float(de.stepSize)) == (0.0, 10.0, 0.0025)


def check(v, causality, variability, unit):
    assert (v.causality, v.variability) == (causality, variability), v.name
    assert v.unit == unit, v.name
    assert v.description, v.name


def test_inputs_and_outputs(variables):
    for name in ("q1", "q2", "q3", "q4"):
        check(variables[name], "input", "continuous", "m")
        assert float(variables[name].start) == 0.0
    for name, unit in OUTPUT_UNITS.items():
        check(variables[name], "output", "continuous", unit)


def test_parameters_and_their_defaults(variables):
    """Every parameter of docs/interface.md, with the paper's default that the reference also uses."""
    for name, unit in PARAMETER_UNITS.items():
        check(variables[name], "parameter", "tunable" if name == "RF" else "fixed", unit)
        assert float(variables[name].start) == pytest.approx(rm.DEFAULTS[name], rel=1e-12), name
    for name, (type_name, items) in ENUMERATIONS.items():
        v = variables[name]
        check(v, "parameter", "fixed", None)
        assert v.type == "Enumeration" and v.declaredType.name == type_name
        assert {i.name: int(i.value) for i in v.declaredType.items} == items
        assert int(v.start) == items[rm.DEFAULTS[name]]
    for name, unit in CALCULATED.items():
        check(variables[name], "calculatedParameter", "fixed", unit)


def test_locals(variables):
    for name, unit in LOCAL_UNITS.items():
        check(variables[name], "local", "continuous", unit)


def test_former_locals_are_outputs(variables):
    """The chamber pressures and suspension compressions are ports now (outputs), same names."""
    for name, unit in FORMER_LOCAL_UNITS.items():
        check(variables[name], "output", "continuous", unit)


def test_only_the_wheel_loads_depend_directly_on_inputs(fmu_path):
    """docs/interface.md: wheel_load_i depends directly on q_i and q_i_vel, out_of_range on every
    road input (its tyre condition reads the wheel loads), every other output on no input; every
    output lists the states it depends on (an absent attribute would mean "on everything")."""
    root = ET.fromstring(zipfile.ZipFile(fmu_path).read("modelDescription.xml"))
    variables = root.findall("./ModelVariables/ScalarVariable")
    names = [v.get("name") for v in variables]
    inputs = {i + 1 for i, v in enumerate(variables) if v.get("causality") == "input"}
    for unknown in root.findall("./ModelStructure/Outputs/Unknown"):
        name = names[int(unknown.get("index")) - 1]
        corner = name.removeprefix("wheel_load_")
        assert unknown.get("dependencies") is not None, name
        declared = [int(i) for i in unknown.get("dependencies").split()]
        q = "q" + str("fl fr rl rr".split().index(corner) + 1) if corner != name else None
        expected = [names.index(q) + 1, names.index(q + "_vel") + 1] if q else []
        if name == "out_of_range":
            expected = sorted(names.index(f"q{k}{rate}") + 1 for k in range(1, 5) for rate in ("", "_vel"))
        assert [i for i in declared if i in inputs] == expected, name
        assert any(i not in inputs for i in declared), f"{name} depends on no state"
