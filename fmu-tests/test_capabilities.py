"""The capability flags of modelDescription.xml, exercised through fmpy on each interface that
has them (interfaces.py: FMI 2.0 and FMI 3.0, Co-Simulation and Model Exchange; a Model
Exchange step is the host's RK4 over the FMU's derivatives, the inputs held).

canGetAndSetFMUstate / canSerializeFMUstate: a saved or serialized state continues bit for bit,
in the same instance, another instance and another process; damaged or foreign blobs are refused.
providesDirectionalDerivative(s): against finite differences before and during the run.
canInterpolateInputs: fmi2SetRealInputDerivatives is an exact first-order hold.
maxOutputDerivativeOrder = 1: against Richardson-extrapolated differences.
canHandleVariableCommunicationStepSize: any partition of a held input gives the same states.

| test                                                   | fmi2-cs | fmi2-me | fmi3-cs | fmi3-me |
| ------------------------------------------------------ | ------- | ------- | ------- | ------- |
| a step of each interface against FMI 2.0 CS's exact one | x       | x       | x       | x       |
| FMU state: round trip, leaving the error state, into a  | x       | x       | x       | x       |
| second instance, other configurations, saved before the |         |         |         |         |
| run, another process, damaged blobs, exact buffer size  |         |         |         |         |
| directional derivatives: initialization mode, during    | x       | x       | x       | x       |
| the run, bad knowns and unknowns                        |         |         |         |         |
| directional derivatives of the state derivatives (1)    |         | x       |         | x       |
| first-order hold, input derivative order and target (2) | x       |         |         |         |
| output derivatives and their order (3)                  | x       |         | x       |         |
| any partition of a held input (4)                       | x       |         | x       |         |

(1) only Model Exchange's host sets the continuous states. (2) Input derivatives are FMI 2.0
Co-Simulation's: FMI 3.0 has none, Model Exchange's host sets the inputs where it evaluates.
(3) Output derivatives are Co-Simulation's (fmi2GetRealOutputDerivatives,
fmi3GetOutputDerivatives). (4) canHandleVariableCommunicationStepSize is Co-Simulation's; a
Model Exchange step is the host's integrator.

Where an FMU state carries an input derivative or the FMU reports its time, the state tests
check those too on the interfaces that have them (interfaces.INPUT_DERIVATIVES, REPORTS_TIME).
"""
import math
import struct
from ctypes import create_string_buffer
import pathlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import scipy.linalg
from fmpy.fmi1 import FMICallException

from studies import reference_model as rm
from studies import signals
from conftest import RECORDED
from driver import Driver, H, assert_close, assert_identical, make_driver  # noqa: F401 (fixture)
from interfaces import (CO_SIMULATION, ERROR, FMI2_CS, INPUT_DERIVATIVES, MODEL_EXCHANGE, REPORTS_TIME,
                        each_interface)

OUTPUTS = rm.OUTPUT_NAMES
ROAD = signals.mixed_road(np.arange(200) * H)
ONLY_FMI2_CS = ((FMI2_CS,), "input derivatives are FMI 2.0 Co-Simulation's (FMI 3.0 has none; "
                "Model Exchange's host sets the inputs where it evaluates)")
OUTPUT_DERIVATIVES = (CO_SIMULATION, "output derivatives are Co-Simulation's")


def tune(d):
    """What a saved state must carry besides states and time: RF changed mid-run, and (where
    there are input derivatives) one pending for the next step."""
    d.fmu.set_real([d.vr["RF"]], [2e6])
    if d.fmu.interface in INPUT_DERIVATIVES:
        d.fmu.set_input_derivatives([d.vr["q2"]], [1], [0.4])


def tuned_run(make_driver, name):
    """A driver 40 steps into ROAD and tuned."""
    d = make_driver(name)
    d.initialize(ROAD[0])
    d.run(ROAD[:40])
    tune(d)
    return d


def undisturbed(make_driver, n, start=None):
    """The first n steps over ROAD of an instance nothing else is done to: the yardstick."""
    ref = make_driver("reference")
    ref.initialize(ROAD[0], start=start)
    return ref.run(ROAD[:n])


@pytest.fixture
def expected(make_driver):
    """Steps 40..120 of the tuned run, in an instance that never saves or restores a state."""
    return tuned_run(make_driver, "reference").run(ROAD[40:120])


# --- the steps of the four interfaces ---------------------------------------------------------

# Of each recorded variable's peak: Co-Simulation is the same exact step behind both standards;
# Model Exchange's RK4 in sub-steps of ME_SUBSTEP measured 3.1e-9.
FOLLOWS_EXACT_STEP = {"fmi2-cs": 0.0, "fmi3-cs": 0.0, "fmi2-me": 1e-8, "fmi3-me": 1e-8}


@each_interface()
def test_a_step_of_each_interface_follows_the_exact_co_simulation_step(make_driver, open_fmu, interface):
    """The yardstick of the tests below, which compare each interface with itself: its steps are
    the FMU's exact ones (Co-Simulation) or the host's RK4 over the FMU's derivatives (Model
    Exchange, in sub-steps of interfaces.ME_SUBSTEP)."""
    exact = Driver(open_fmu(FMI2_CS, "exact"))
    exact.initialize(ROAD[0])
    expected = exact.run(ROAD)
    d = make_driver("stepped")
    d.initialize(ROAD[0])
    assert_close(d.run(ROAD), expected, RECORDED, FOLLOWS_EXACT_STEP[interface.id],
                 f"{interface} against FMI 2.0 Co-Simulation's exact step")
    assert np.max(np.abs(expected[:, :len(OUTPUTS)])) > 0.1


# --- FMU state ----------------------------------------------------------------------------------

@each_interface()
def test_fmu_state_round_trip_continues_bit_identically(make_driver, expected, interface):
    d = tuned_run(make_driver, "round trip")
    state, saved_at = d.fmu.get_state(), d.t
    assert_identical(d.run(ROAD[40:120]), expected, "the run after getting the FMU state")
    # Move everything the state holds away from it: inputs, the tunable RF, time.
    d.set_inputs([0.05] * 4)
    d.fmu.set_real([d.vr["RF"]], [8e6])
    d.fmu.set_state(state)
    assert d.fmu.get_real(d.in_refs) == list(ROAD[39]), "inputs not restored"
    assert d.fmu.get_real([d.vr["RF"]]) == [2e6], "RF not restored"
    if interface in REPORTS_TIME:
        assert d.fmu.reported_time() == pytest.approx(40 * H, abs=1e-12)
    d.t = saved_at
    # The first step after restoring uses the pending input derivative: a lost one shows here.
    assert_identical(d.run(ROAD[40:120]), expected, "the run after setting the FMU state")
    d.fmu.free_state(state)


@each_interface()
def test_set_fmu_state_leaves_the_error_state(make_driver):
    expected = undisturbed(make_driver, 40)
    d = make_driver("errors")
    d.initialize(ROAD[0])
    d.run(ROAD[:20])
    good = d.fmu.get_state()
    with pytest.raises(FMICallException) as error:
        d.fmu.set_real([d.vr["q1"]], [math.nan])
    assert error.value.status == ERROR
    assert d.errors("q1 = NaN"), d.log
    with pytest.raises(FMICallException):
        d.fmu.advance(d.t, H)
    d.fmu.set_state(good)
    assert_identical(d.run(ROAD[20:40]), expected[20:], "the run after leaving the error state")
    d.fmu.free_state(good)


def serialized_tuned_state(make_driver):
    d = tuned_run(make_driver, "source")
    state = d.fmu.get_state()
    blob = d.fmu.serialize(state)
    d.fmu.free_state(state)
    return blob, d.t


def restore(d, blob, t):
    state = d.fmu.deserialize(blob)
    d.fmu.set_state(state)
    d.fmu.free_state(state)
    d.t = t


@each_interface()
def test_serialized_state_continues_in_a_second_instance(make_driver, expected):
    blob, t = serialized_tuned_state(make_driver)
    fresh = make_driver("fresh")                     # only instantiated
    restore(fresh, blob, t)
    again = fresh.fmu.get_state()
    assert fresh.fmu.serialize(again) == blob, "the restored state serializes differently"
    fresh.fmu.free_state(again)
    assert_identical(fresh.run(ROAD[40:120]), expected, "continued in a fresh instance")

    leaf = make_driver("leaf")                       # running, another state layout and road
    leaf.initialize([0.01, 0, 0, 0], start=dict(rearSuspension="leaf", Mc=5000.0))
    leaf.run(ROAD[:5] * 2)
    restore(leaf, blob, t)
    assert leaf.fmu.get_enum([leaf.vr["rearSuspension"]]) == [1]
    assert_identical(leaf.run(ROAD[40:120]), expected, "continued in a running leaf instance")


@each_interface()
@pytest.mark.parametrize("start", [dict(integrator="rk4", rk4_step=0.001), dict(rearSuspension="leaf", Kc=5e5)],
                         ids=["rk4", "leaf"])
def test_serialized_states_of_other_configurations_continue_identically(make_driver, start):
    ref = make_driver("reference")
    ref.initialize(ROAD[0], start=start)
    ref.run(ROAD[:30])
    expected = ref.run(ROAD[30:80])
    source = make_driver("source")
    source.initialize(ROAD[0], start=start)
    source.run(ROAD[:30])
    state = source.fmu.get_state()
    blob = source.fmu.serialize(state)
    source.fmu.free_state(state)
    target = make_driver("target")
    target.initialize(ROAD[5])                       # running with defaults
    restore(target, blob, source.t)
    assert_identical(target.run(ROAD[30:80]), expected, f"continued {start}")


@each_interface()
def test_states_saved_before_the_run_continue_identically(make_driver):
    start = dict(Mc=4500.0, RF=1e6)
    expected = undisturbed(make_driver, 40, start)

    source = make_driver("source")
    source.set(start)
    instantiated = source.fmu.get_state()           # parameters set, not yet set up
    source.fmu.enter_initialization(0.0)
    source.set_inputs(ROAD[0])
    initializing = source.fmu.get_state()           # parameters and inputs, before the equilibrium
    blobs = [source.fmu.serialize(s) for s in (instantiated, initializing)]
    source.fmu.exit_initialization()
    source.run(ROAD[:10])

    # Back to initialization mode in the same instance, and in another one.
    source.fmu.set_state(initializing)
    source.t = 0.0
    source.fmu.exit_initialization()
    assert_identical(source.run(ROAD[:40]), expected, "restored to initialization mode")
    other = make_driver("other")
    other.initialize(ROAD[3])
    other.run(ROAD[:3])
    restore(other, blobs[1], 0.0)
    other.fmu.exit_initialization()
    assert_identical(other.run(ROAD[:40]), expected, "deserialized into initialization mode")

    # Back to instantiated: the parameters come back, and the instance is set up anew.
    restore(other, blobs[0], 0.0)
    other.initialize(ROAD[0])
    assert other.fmu.get_real(other.refs(("Mc", "RF"))) == [4500.0, 1e6]
    assert_identical(other.run(ROAD[:40]), expected, "deserialized into instantiated")
    for state in (instantiated, initializing):
        source.fmu.free_state(state)


CONTINUE_ELSEWHERE = textwrap.dedent("""
    # Deserializes a state written by another process and continues it on the same interface.
    import sys
    fmu_tests, interface, fmu, blob_path, u_path, t_hex, out_path, names, unzipdir = sys.argv[1:10]
    sys.path[:0] = [fmu_tests, fmu_tests + "/.."]
    import fmpy
    import numpy as np
    import interfaces
    from driver import Driver

    md = fmpy.read_model_description(fmu)
    d = Driver(interfaces.BY_ID[interface].open(md, fmpy.extract(fmu, unzipdir), "elsewhere"))
    with open(blob_path, "rb") as f:
        state = d.fmu.deserialize(f.read())
    d.fmu.set_state(state)
    d.fmu.free_state(state)
    d.t = float.fromhex(t_hex)
    rows = d.run(np.load(u_path), read=names.split(","))
    d.fmu.terminate()
    d.fmu.free()
    np.save(out_path, rows)
""")


@each_interface()
def test_serialized_state_continues_in_another_process(make_driver, expected, archive, interface, tmp_path):
    blob, t = serialized_tuned_state(make_driver)
    (tmp_path / "state.bin").write_bytes(blob)
    np.save(tmp_path / "u.npy", ROAD[40:120])
    (tmp_path / "continue.py").write_text(CONTINUE_ELSEWHERE)
    done = subprocess.run(
        [sys.executable, str(tmp_path / "continue.py"), str(pathlib.Path(__file__).parent), interface.id, archive,
         str(tmp_path / "state.bin"), str(tmp_path / "u.npy"), float.hex(t), str(tmp_path / "out.npy"),
         ",".join(RECORDED), str(tmp_path / "unzipped")],
        capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert_identical(np.load(tmp_path / "out.npy"), expected, "continued in another process")


def fnv1a(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def split(blob):
    """(tag, format, guid, payload) of a serialized state: tag, u32 format version, the GUID
    and the payload as u64-length-prefixed bytes, then a u64 checksum of all that before it."""
    (format_,) = struct.unpack_from("<I", blob, 8)
    (n_guid,) = struct.unpack_from("<Q", blob, 12)
    guid = blob[20:20 + n_guid]
    (n_payload,) = struct.unpack_from("<Q", blob, 20 + n_guid)
    payload = blob[28 + n_guid:28 + n_guid + n_payload]
    assert 36 + n_guid + n_payload == len(blob), "unexpected layout of the serialized state"
    assert struct.unpack_from("<Q", blob, len(blob) - 8)[0] == fnv1a(blob[:-8]), "unexpected checksum"
    return blob[:8], format_, guid, payload


def join(tag, format_, guid, payload):
    body = (tag + struct.pack("<I", format_) + struct.pack("<Q", len(guid)) + guid
            + struct.pack("<Q", len(payload)) + payload)
    return body + struct.pack("<Q", fnv1a(body))


def bad_blobs(blob, guid_text):
    tag, format_, guid, payload = split(blob)
    assert guid == guid_text.encode() and join(tag, format_, guid, payload) == blob
    rng = np.random.default_rng(7)
    yield "empty", b""
    for n in (1, 7, 8, 12, 20, len(blob) // 2, len(blob) - 9, len(blob) - 8, len(blob) - 1):
        yield f"truncated to {n} bytes", blob[:n]
    for i in range(len(blob)):
        yield f"byte {i} flipped", blob[:i] + bytes([blob[i] ^ 0x10]) + blob[i + 1:]
    yield "a trailing byte", blob + b"\0"
    yield "twice", blob + blob
    yield "another FMU's GUID, valid checksum", join(tag, format_, b"{00000000-0000-0000-0000-000000000000}", payload)
    yield "format version 2, valid checksum", join(tag, format_ + 1, guid, payload)
    yield "a payload one value short, valid checksum", join(tag, format_, guid, payload[:-8])
    yield "another tag, valid checksum", join(b"FMI2XXXX", format_, guid, payload)
    yield "random bytes", rng.integers(0, 256, len(blob), dtype=np.uint8).tobytes()


@each_interface()
def test_damaged_empty_truncated_and_foreign_blobs_are_refused(make_driver):
    blob, _ = serialized_tuned_state(make_driver)
    expected = undisturbed(make_driver, 30)
    d = make_driver("refuses")
    d.initialize(ROAD[0])
    d.run(ROAD[:3])
    function = d.fmu.function("DeSerializeFMUstate")
    refused = 0
    for what, bad in bad_blobs(blob, d.slave.guid):
        with pytest.raises(FMICallException, match=function) as error:
            d.fmu.deserialize(bad)
        assert error.value.status == ERROR, what
        refused += 1
        assert len(d.errors(function)) == refused, f"{what}: no error message"
    with pytest.raises(FMICallException):     # a refused blob left the instance in the error state
        d.fmu.advance(d.t, H)
    d.fmu.reset()
    d.initialize(ROAD[0])
    assert_identical(d.run(ROAD[:30]), expected, "the run after refusals and reset")


@each_interface()
def test_serialize_needs_exactly_the_size_it_announced(make_driver):
    d = make_driver("sizes")
    d.initialize(ROAD[0])
    state = d.fmu.get_state()
    size = len(d.fmu.serialize(state))
    for wrong in (0, size - 1, size + 1):
        buffer = create_string_buffer(max(wrong, 1))
        with pytest.raises(FMICallException):
            d.fmu.serialize_into(state, buffer, wrong)
    assert len(d.errors(d.fmu.function("SerializeFMUstate") + ": size")) == 3, d.log
    d.fmu.free_state(state)


# --- directional derivatives --------------------------------------------------------------------

CALCULATED = ("P10_static", "Ic_pitch", "Ic_roll")
UNKNOWNS = RECORDED + CALCULATED


def central_differences(d, q, names, delta=1e-3):
    """(4, len(names)): d(names)/dq_j by central differences of the readings (no step taken)."""
    columns = []
    for j in range(4):
        readings = []
        for sign in (1, -1):
            moved = np.array(q, float)
            moved[j] += sign * delta
            d.set_inputs(moved)
            readings.append(d.read(names))
        columns.append((readings[0] - readings[1]) / (2 * delta))
    d.set_inputs(q)
    return np.array(columns)


def directional(d, names, seeds):
    return np.array(d.fmu.directional_derivative(d.refs(names), d.in_refs, list(seeds)))


@each_interface()
@pytest.mark.parametrize("start", [{}, dict(rearSuspension="leaf", Mc=5000.0, Kc=5e5)],
                         ids=["air", "leaf"])
def test_directional_derivatives_in_initialization_mode_follow_the_equilibrium(make_driver, start):
    d = make_driver("initialization")
    d.set(start)
    d.fmu.enter_initialization(0.0)
    q = [0.01, -0.004, 0.006, 0.002]
    d.set_inputs(q)
    fd = central_differences(d, q, UNKNOWNS)
    exact = np.array([directional(d, UNKNOWNS, np.eye(4)[j]) for j in range(4)])
    # The model is linear, so the differences are exact but for rounding; accelerations at an
    # equilibrium are zero up to it (1e-12 m/s2 per m here).
    scale = np.max(np.abs(exact), axis=0)
    excess = np.abs(fd - exact) - (1e-8 * scale + 1e-9)
    worst = UNKNOWNS[np.argmax(np.max(excess, axis=0))]
    print(f"\ninitialization mode: closest to its tolerance: {worst}")
    assert np.all(excess <= 0), {n: (exact[:, i], fd[:, i]) for i, n in enumerate(UNKNOWNS)
                                 if np.any(excess[:, i] > 0)}
    body_z = UNKNOWNS.index("body_z")
    assert exact[0, body_z] > 0.05, f"d body_z / d q1 = {exact[0, body_z]} before the run"
    assert exact[0, body_z] == pytest.approx(fd[0, body_z], rel=1e-9)
    # Calculated parameters do not depend on the inputs; accelerations at rest are zero.
    assert np.all(exact[:, [UNKNOWNS.index(n) for n in CALCULATED]] == 0.0)
    assert np.max(np.abs(exact[:, :len(OUTPUTS)])) < 1e-6
    # Linear in the seed: J·v is the combination of the columns.
    v = np.array([1.0, -0.5, 0.25, 2.0])
    assert np.allclose(directional(d, UNKNOWNS, v), v @ exact, rtol=1e-9, atol=1e-12)
    d.fmu.exit_initialization()


@each_interface()
def test_directional_derivatives_are_zero_during_the_run_and_change_nothing(make_driver):
    expected = undisturbed(make_driver, 60)
    d = make_driver("running")
    d.initialize(ROAD[0])
    d.run(ROAD[:30])
    before = d.read(UNKNOWNS)
    # No direct feedthrough: moving the inputs without a step moves nothing, exactly.
    assert np.all(central_differences(d, ROAD[29], UNKNOWNS) == 0.0)
    for seeds in (np.eye(4)[0], np.eye(4)[3], [1.0, -0.5, 0.25, 2.0]):
        assert np.all(directional(d, UNKNOWNS, seeds) == 0.0), seeds
    assert_identical(d.read(UNKNOWNS), before, "readings after the directional derivatives")
    assert_identical(d.run(ROAD[30:60]), expected[30:], "the run after asking for derivatives")


@each_interface()
@pytest.mark.parametrize("unknown, known", [
    ("floor_acc_z", "floor_acc_z"),   # a known must be an input or a continuous state
    ("floor_acc_z", "wheel_fl_z_acc"),
    ("floor_acc_z", "RF"),
    ("body_z", "P10_static"),
    ("q1", "q2"),                     # an unknown must be an output, local or calculated parameter
    ("RF", "q1"),
    ("Mc", "q1"),
])
def test_directional_derivative_refuses_bad_knowns_and_unknowns(make_driver, unknown, known):
    d = make_driver("refuses")
    d.initialize(ROAD[0])
    d.run(ROAD[:2])
    with pytest.raises(FMICallException):
        d.fmu.directional_derivative([d.vr[unknown]], [d.vr[known]], [1.0])
    assert d.errors(d.fmu.function("GetDirectionalDerivative")), d.log
    d.fmu.reset()
    d.initialize(ROAD[0])
    d.run(ROAD[:2])


@each_interface(MODEL_EXCHANGE, "only Model Exchange's host sets the continuous states")
def test_directional_derivatives_of_the_state_derivatives_are_the_jacobian(make_driver):
    """What a Model Exchange host asks for (an implicit solver's Newton matrix): the derivatives'
    directional derivatives with respect to the states and the inputs, against central
    differences of fmi2GetDerivatives / fmi3GetContinuousStateDerivatives (the model is linear:
    exact but for rounding)."""
    d = make_driver("jacobian")
    d.initialize(ROAD[0])
    d.run(ROAD[:20])
    f = d.fmu
    f.fmu.enterContinuousTimeMode()                   # states may be set in continuous-time mode only
    x, q = f.continuous_states(), np.array(ROAD[19])
    unknowns = [v.valueReference for v in f.state_derivatives]
    knowns = [v.valueReference for v in f.states] + d.in_refs
    columns, exact = [], []
    for j, known in enumerate(knowns):
        delta = 1e-6 * max(abs(x[j]), 1e-2) if j < len(x) else 1e-4
        readings = []
        for sign in (1, -1):
            moved_x, moved_q = x.copy(), q.copy()
            if j < len(x):
                moved_x[j] += sign * delta
            else:
                moved_q[j - len(x)] += sign * delta
            f.set_continuous_states(moved_x)
            d.set_inputs(moved_q)
            readings.append(f.derivatives())
        columns.append((readings[0] - readings[1]) / (2 * delta))
        f.set_continuous_states(x)
        d.set_inputs(q)
        exact.append(f.directional_derivative(unknowns, [known], [1.0]))
    fd, exact = np.array(columns).T, np.array(exact).T
    scale = np.max(np.abs(fd), axis=1, keepdims=True)
    assert np.all(np.abs(exact - fd) <= 1e-6 * scale + 1e-12), np.max(np.abs(exact - fd) / np.maximum(scale, 1e-300))
    # der(body_z) = body_z_vel, and the road acts on the wheels: the comparison has teeth.
    names = [v.name for v in f.states]
    assert exact[names.index("body_z"), names.index("body_z_vel")] == 1.0
    assert exact[names.index("wheel_fl_z_vel"), len(names)] > 1e3
    assert np.count_nonzero(exact) > 2 * len(names)


# --- first-order hold ---------------------------------------------------------------------------

def ramp_road(t):
    """A smooth road whose samples the first-order hold interpolates."""
    return signals.mixed_road(t) * 2


@each_interface(*ONLY_FMI2_CS)
def test_first_order_hold_equals_a_fine_zoh_of_the_same_ramp(make_driver):
    n_steps = 40
    t = np.arange(n_steps + 1) * H
    q = ramp_road(t)
    slopes = np.diff(q, axis=0) / H

    foh = make_driver("first-order hold")
    foh.initialize(q[0], slope=slopes[0])           # the derivative for step 0, set in init mode
    rows = [foh.read()] + [foh.step(q[k], slope=None if k == 0 else slopes[k]) for k in range(n_steps)]
    rows.append(foh.step(q[n_steps]))                # no derivative set: held over this step
    foh_rows = np.array(rows)

    def fine(n_sub):
        """The same ramp as n_sub held midpoint values per step; readings on the coarse grid."""
        d = make_driver(f"{n_sub} zero-order holds per step")
        d.initialize(q[0])
        rows = [d.read()]
        for k in range(n_steps + 1):
            rate = slopes[k] if k < n_steps else 0.0 * slopes[0]
            for i in range(n_sub):
                d.step(q[k] + rate * (i + 0.5) * H / n_sub, H / n_sub, read=())
            d.t = (k + 1) * H                        # the coarse grid, as the FOH run counts it
            rows.append(d.read())
        return np.array(rows)

    fine50, fine100 = fine(50), fine(100)
    errs = assert_close(foh_rows, fine100, RECORDED, 1e-6, "first-order hold vs 100 ZOH sub-steps")
    # The midpoint hold converges as 1/n²: extrapolated, it pins the first-order hold far closer.
    assert_close(foh_rows, (4 * fine100 - fine50) / 3, RECORDED, 1e-9,
                 "first-order hold vs the sub-steps extrapolated to n = ∞")

    coarse = make_driver("plain zero-order hold")
    coarse.initialize(q[0])
    zoh_rows = np.vstack([coarse.read(), coarse.run(q)])
    plain = assert_close(zoh_rows, fine100, RECORDED, np.inf, "plain ZOH of the samples vs the same")
    assert max(plain.values()) > 1e3 * max(errs.values()), "the input derivatives made no difference"


def linear_input_response(m, b_rate, x0, q, slopes):
    """The reference's states for inputs linear over each step, q(t_k + s) = q_k + s·slope_k, with
    x' = A x + B q + b_rate q' (exact: the exponential of the augmented matrix)."""
    n = m.n
    aug = np.zeros((n + 8, n + 8))
    aug[:n, :n], aug[:n, n:n + 4], aug[:n, n + 4:] = m.A, m.B, b_rate
    aug[n:n + 4, n + 4:] = np.eye(4)
    e = scipy.linalg.expm(aug * H)
    phi, gamma0, gamma1 = e[:n, :n], e[:n, n:n + 4], e[:n, n + 4:]
    xs = [x0]
    for qk, rk in zip(q, slopes):
        xs.append(phi @ xs[-1] + gamma0 @ qk + gamma1 @ rk)
    return np.array(xs)


@each_interface(*ONLY_FMI2_CS)
def test_first_order_hold_with_tyre_damping_is_the_exact_linear_input_response(make_driver):
    """With tyre damping the slope also acts through Ct·q', which no ZOH sub-division shows:
    compare with the reference's exact response to inputs linear over each step."""
    start = {f"Ct{c}": 800.0 * (i + 1) for i, c in enumerate(rm.CORNERS)}
    n_steps = 60
    q = ramp_road(np.arange(n_steps + 1) * H)
    slopes = np.diff(q, axis=0) / H
    d = make_driver("tyre damping")
    d.initialize(q[0], start=start)
    fmu = np.array([d.read()] + [d.step(q[k], slope=slopes[k]) for k in range(n_steps)])

    m = rm.build(rm.params(**start))
    b_rate = np.zeros((m.n, 4))
    for i, c in enumerate(rm.CORNERS):
        b_rate[rm.NZ + i, i] = m.p["Ct" + c] / m.M[i, i]
    x0 = rm.equilibrium(m, q[0])

    def reference(b):
        xs = linear_input_response(m, b, x0, q[:n_steps], slopes)
        # Outputs are body and cargo rows of A·x: the road and its rate act on the wheels only.
        ref = {**dict(zip(OUTPUTS, m.outputs(xs).T)), **m.locals(xs)}
        return np.column_stack([ref[name] for name in RECORDED])

    errs = assert_close(fmu, reference(b_rate), RECORDED, 1e-7,
                        "FOH with tyre damping vs the exact linear-input reference")
    # Leaving out Ct·q' is visibly different: the comparison has teeth.
    missing = assert_close(fmu, reference(0 * b_rate), RECORDED, np.inf, "the same without Ct·q'")
    assert max(missing.values()) > 1e3 * max(errs.values())


@each_interface(*ONLY_FMI2_CS)
@pytest.mark.parametrize("order", [0, 2, 3, -1])
def test_input_derivative_order_other_than_one_is_refused(make_driver, order):
    d = make_driver("order")
    d.initialize(ROAD[0])
    with pytest.raises(FMICallException):
        d.fmu.set_input_derivatives([d.vr["q1"]], [order], [0.1])
    assert d.errors(f"order {order}"), d.log


@each_interface(*ONLY_FMI2_CS)
@pytest.mark.parametrize("name", ["floor_acc_z", "body_z", "RF", "P10_static"])
def test_input_derivative_of_a_non_input_is_refused(make_driver, name):
    d = make_driver("not an input")
    d.initialize(ROAD[0])
    with pytest.raises(FMICallException):
        d.fmu.set_input_derivatives([d.vr[name]], [1], [0.1])
    assert d.errors(f"{name} is not an input"), d.log


# --- output derivatives -------------------------------------------------------------------------

def forward_difference(d, state, t, delta):
    d.fmu.set_state(state)
    before = d.read(OUTPUTS)
    d.fmu.advance(t, delta)
    return (d.read(OUTPUTS) - before) / delta


@each_interface(*OUTPUT_DERIVATIVES)
@pytest.mark.parametrize("new_input", [False, True], ids=["inputs of the last step", "new inputs"])
def test_output_derivatives_equal_richardson_extrapolated_differences(make_driver, new_input):
    expected = undisturbed(make_driver, 120)
    d = make_driver("jerks")
    d.initialize(ROAD[0])
    worst = 0.0
    for start, stop in ((0, 20), (20, 57), (57, 120)):
        d.run(ROAD[start:stop])
        if new_input and stop < 120:
            d.set_inputs(ROAD[stop])                 # what the next step will hold
        jerk = np.array(d.fmu.output_derivatives(d.refs(OUTPUTS), [1] * len(OUTPUTS)))
        state = d.fmu.get_state()
        delta = 1e-5
        coarse = forward_difference(d, state, d.t, delta)
        fine = forward_difference(d, state, d.t, delta / 2)
        richardson = 2 * fine - coarse
        scale = np.maximum(np.abs(jerk), 1e-3 * np.max(np.abs(jerk)))
        worst = max(worst, np.max(np.abs(richardson - jerk) / scale))
        assert np.max(np.abs(richardson - jerk) / scale) < 1e-5, (stop, richardson, jerk)
        # The first-order forward difference is visibly worse: the comparison has teeth.
        assert np.max(np.abs(coarse - jerk) / scale) > 10 * np.max(np.abs(richardson - jerk) / scale)
        d.fmu.set_state(state)
        d.fmu.free_state(state)
    print(f"\noutput derivatives vs Richardson differences: {worst:.1e}")
    assert np.any(np.abs(jerk) > 1.0)
    assert_identical(d.read(), expected[-1], "the run after the probes")


@each_interface(*OUTPUT_DERIVATIVES)
@pytest.mark.parametrize("order", [0, 2])
def test_output_derivative_order_other_than_one_is_refused(make_driver, order):
    d = make_driver("order")
    d.initialize(ROAD[0])
    d.run(ROAD[:2])
    with pytest.raises(FMICallException):
        d.fmu.output_derivatives([d.vr["cargo2_acc_z"]], [order])
    assert d.errors(f"order {order}"), d.log


# --- variable communication steps ---------------------------------------------------------------

SEGMENT = 4 * H
N_SEGMENTS = 40
SEGMENT_ROAD = signals.mixed_road(np.arange(N_SEGMENTS) * SEGMENT)


def run_segments(d, pieces):
    """Each segment's input held over it, stepped in `pieces(k)` fractions; readings at the
    segment ends."""
    rows = []
    for k, q in enumerate(SEGMENT_ROAD):
        end = (k + 1) * SEGMENT
        fractions = pieces(k)
        for f in fractions[:-1]:
            d.step(q, f * SEGMENT, read=())
        d.step(q, end - d.t, read=())               # land on the segment end
        rows.append(d.read())
    return np.array(rows)


@each_interface(CO_SIMULATION, "canHandleVariableCommunicationStepSize is Co-Simulation's; a Model Exchange "
                "step is the host's integrator")
def test_any_partition_of_a_held_input_gives_the_same_run(make_driver):
    runs = {}
    rng = np.random.default_rng(11)
    irregular = [rng.dirichlet(np.ones(rng.integers(1, 6))) for _ in range(N_SEGMENTS)]
    for name, pieces in [("4h", lambda k: [1.0]), ("2h", lambda k: [0.5, 0.5]),
                         ("h", lambda k: [0.25] * 4), ("irregular", lambda k: irregular[k])]:
        d = make_driver(name)
        d.initialize(SEGMENT_ROAD[0])
        runs[name] = run_segments(d, pieces)
    for name in ("4h", "2h", "irregular"):
        assert_close(runs[name], runs["h"], RECORDED, 1e-10, f"steps of {name} vs steps of h")
    assert np.max(np.abs(runs["h"][:, :len(OUTPUTS)])) > 0.1
