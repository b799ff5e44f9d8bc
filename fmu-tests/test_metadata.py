"""What each of the six archives says of itself, as an importer reads it: every Real (Float64)
variable has a declared unit and shows in a display unit its unit declares, every acceleration
in g; the documentation page speaks the archive's own standard; and the generation tool names
no FMI 2.0 generator in an FMI 3.0 archive.
"""
import re
import zipfile

import fmpy

from archives import archive_path, each_archive

G = 9.80665
REALS = ("Real", "Float64")


def page(path):
    with zipfile.ZipFile(path) as z:
        return z.read("documentation/index.html").decode()


@each_archive
def test_every_real_has_a_declared_unit_and_every_acceleration_shows_in_g(name, standard):
    md = fmpy.read_model_description(archive_path(name, standard))
    units = {u.name: {d.name: d for d in u.displayUnits} for u in md.unitDefinitions}
    reals = [v for v in md.modelVariables if v.type in REALS]
    assert reals
    for v in reals:
        assert v.unit in units, f"{v.name}: unit {v.unit!r} not declared"
        if v.displayUnit is not None:
            assert v.displayUnit in units[v.unit], f"{v.name}: {v.displayUnit} is no display unit of {v.unit}"
    accelerations = [v for v in reals if v.unit == "m/s2"]
    assert (len(accelerations) > 0) == (name == "VehicleCargo")
    for v in accelerations:
        assert v.displayUnit == "g", f"{v.name} shows in {v.displayUnit}"
    if accelerations:
        g = units["m/s2"]["g"]
        assert abs(g.factor * G - 1) < 1e-15 and not g.offset
    if standard == "3.0":
        time = next(v for v in md.modelVariables if v.causality == "independent")
        assert (time.name, time.unit) == ("time", "s")


@each_archive
def test_the_display_units_say_what_users_read(name, standard):
    md = fmpy.read_model_description(archive_path(name, standard))
    shown = {v.name: v.displayUnit for v in md.modelVariables if v.type in REALS}
    expected = {
        "VehicleCargo": {"floor_cargo_acc_z": "g", "seat_acc_z_Wk": "g", "p1_rl": "bar", "P10": "bar",
                         "body_pitch": "deg", "cargo2_roll_vel": "deg/s", "T0": "degC", "floor_acc_pitch": None},
        "RoadProfile": {"speed": "km/h", "q1": None},
        "ValveController": {"valve_rl": None},
    }[name]
    assert {n: shown[n] for n in expected} == expected


@each_archive
def test_the_documentation_page_speaks_its_own_standard(name, standard):
    path = archive_path(name, standard)
    md = fmpy.read_model_description(path)
    html = page(path)
    own, other = ("fmi2", "fmi3") if standard == "2.0" else ("fmi3", "fmi2")
    assert f"FMI {standard} Co-Simulation" in html and f"<h2>FMI {standard} interface</h2>" in html
    assert other not in html, re.findall(other + r"\w*", html)
    assert "<!--" not in html
    assert f"{own}DoStep" in html and md.guid in html
    rows = re.findall(r"<tr><td><code>([^<]*)</code></td><td>(\d+)</td>", html)
    assert rows == [(v.name, str(v.valueReference)) for v in md.modelVariables]
    if standard == "3.0":
        time = next(v for v in md.modelVariables if v.causality == "independent")
        assert f"independent Float64 variable <code>time</code> (value reference {time.valueReference}, unit s)" in html
        assert "<td>Float64</td>" in html and "<td>Real</td>" not in html
        indicators = [i.variable for i in md.eventIndicators]
        assert len(indicators) == (20 if name == "VehicleCargo" else 0)
        for v in indicators:
            assert f"<code>{v.name}</code>" in html.split("<h2>Variables</h2>")[0]
    else:
        assert "Time is no variable" in html and "<td>Float64</td>" not in html
        if md.numberOfEventIndicators:
            assert f"Event indicators: {md.numberOfEventIndicators}" in html


@each_archive
def test_the_generation_tool_names_no_generator_of_the_other_standard(name, standard):
    md = fmpy.read_model_description(archive_path(name, standard))
    assert md.generationTool and "fmi2::" not in md.generationTool and "fmi3::" not in md.generationTool
