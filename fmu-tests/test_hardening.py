"""Hostile input through fmpy, as a Python user meets it, on each of the four interfaces
(interfaces.py: FMI 2.0 and FMI 3.0, Co-Simulation and Model Exchange): every refusal is an
FMICallException (never a crash), the log message names the function of that standard and the
variable, and the instance stays usable for getters and reset. FMI 2.0's messages come through
fmpy's native logger proxy, which formats them with vsnprintf: printf directives in them must
arrive verbatim.

| test                                           | fmi2-cs | fmi2-me | fmi3-cs | fmi3-me |
| ---------------------------------------------- | ------- | ------- | ------- | ------- |
| non-finite and out-of-range parameters         | x       | x       | x       | x       |
| range messages name both ends                  | x       | x       | x       | x       |
| unknown and mistyped value references          | x       | x       | x       | x       |
| bad steps (1)                                  | x       |         | x       |         |
| bad times and states (2)                       |         | x       |         | x       |
| printf directives verbatim                     | x       | x       | x       | x       |
| unknown category quoted verbatim               | x       | x       | x       | x       |
| garbage serialized states                      | x       | x       | x       | x       |
| after an error only getters, reset and states  | x       | x       | x       | x       |

(1) A step (doStep) is Co-Simulation's; Model Exchange's host owns time. (2) Only Model
Exchange's host sets time and continuous states (FMI 2.0's at the C level too:
xtask/tests/hardening/model_exchange.rs).

The C-level cases (NULL pointers, foreign components, hostile serialized states) are in
xtask/tests/hardening/; this file is also the one docs/robustness.md runs under valgrind.
"""
import math

import pytest
from fmpy.fmi1 import FMICallException

from interfaces import CO_SIMULATION, MODEL_EXCHANGE, REAL, each_interface

DISCARD = 2  # fmi2Discard and fmi3Discard

H = 0.0025


@pytest.fixture
def fmu(open_fmu, interface):
    """make(name) -> an instantiated handle of the test's interface (logging on, every message
    recorded); freed afterwards."""
    return lambda name="hardening": open_fmu(interface, name)


def refused(fmu, call, *mentions):
    """call() raises FMICallException (an error status), and an error message names every mention."""
    fmu.take_log()
    with pytest.raises(FMICallException) as e:
        call()
    assert "error" in str(e.value)
    errors = fmu.errors()
    assert any(all(m in e for m in mentions) for e in errors), f"no error naming {mentions} in {errors}"


def discarded(fmu, call, *mentions):
    """call() raises FMICallException with Discard (outside the model's domain: the instance goes
    on, as it was before the call), and a message of that status names every mention."""
    fmu.take_log()
    with pytest.raises(FMICallException) as e:
        call()
    assert e.value.status == DISCARD, e.value
    messages = [m for status, _, m in fmu.take_log() if status == DISCARD]
    assert any(all(m in x for m in mentions) for x in messages), f"no discard naming {mentions} in {messages}"


def real_parameters(fmu):
    return [v for v in fmu.variables.values() if v.causality == "parameter" and v.type in REAL]


def observed(fmu, causalities):
    return [v.valueReference for v in fmu.variables.values() if v.causality in causalities and v.type in REAL]


@each_interface()
def test_non_finite_and_out_of_range_parameters_are_refused_naming_them(fmu):
    slave = fmu()
    for v in real_parameters(slave):
        lo, hi = float(v.min), float(v.max)
        for bad in (math.nan, math.inf, -math.inf, lo - 1e-3 * max(abs(lo), 1.0), hi + 1e-3 * max(abs(hi), 1.0)):
            slave.reset()
            refused(slave, lambda: slave.set_real([v.valueReference], [bad]), slave.function("SetReal"), v.name)
            # After the error the getters still work: the old value is in place.
            assert slave.get_real([v.valueReference]) == [float(v.start)], v.name
    for name, bad_items in (("rearSuspension", (0, 3, -7)), ("integrator", (0, 4, -7)), ("modelType", (0, 3, -7))):
        for bad in bad_items:
            slave.reset()
            refused(slave, lambda: slave.set_enum([slave.vr(name)], [bad]), slave.function("SetInteger"), name)
            assert slave.get_enum([slave.vr(name)]) == [1]


@each_interface()
def test_range_messages_name_both_ends(fmu):
    slave = fmu()
    refused(slave, lambda: slave.set_real([slave.vr("RF")], [1.0]), "RF", "10000", "1000000000")


@each_interface()
def test_unknown_and_mistyped_value_references_are_refused(fmu):
    slave = fmu()
    slave.initialize()
    for call, fmi2_name, mention in ((lambda: slave.get_real([99999]), "GetReal", "99999"),
                                     (lambda: slave.get_enum([slave.vr("RF")]), "GetInteger", "RF"),
                                     (lambda: slave.get_boolean([slave.vr("q1")]), "GetBoolean", "q1"),
                                     (lambda: slave.get_string([slave.vr("q1")]), "GetString", "q1")):
        refused(slave, call, slave.function(fmi2_name), mention)


@each_interface(CO_SIMULATION, "a step (doStep) is Co-Simulation's; Model Exchange's host owns time")
def test_bad_steps_are_refused_and_leave_the_outputs(fmu):
    for t, h in ((H, 0.0), (H, -H), (H, math.nan), (H, math.inf), (5 * H, H), (math.nan, H)):
        slave = fmu()
        outputs = observed(slave, ("output",))
        slave.initialize()
        slave.set_real([slave.vr("q1")], [0.01])
        slave.advance(0.0, H)
        before = slave.get_real(outputs)
        refused(slave, lambda: slave.advance(t, h), slave.function("DoStep"))
        assert slave.get_real(outputs) == before
        # No step until reset.
        refused(slave, lambda: slave.advance(H, H), slave.function("DoStep"))
        slave.reset()
        slave.initialize()
        slave.advance(0.0, H)


@each_interface(MODEL_EXCHANGE, "the host sets time and states in Model Exchange only")
def test_bad_times_and_states_are_refused_and_leave_the_readings(fmu):
    """Model Exchange's counterpart of bad steps: a non-finite time or state and a tunable
    parameter in continuous-time mode are refused naming what they were; an absurd state is
    outside the model's domain, discarded naming it."""
    for case in ("time", "NaN state", "absurd state", "tunable in continuous-time mode"):
        slave = fmu()
        readings = observed(slave, ("output", "local"))
        slave.initialize()
        slave.set_real([slave.vr("q1")], [0.01])
        slave.advance(0.0, H)
        before = slave.get_real(readings)
        slave.fmu.enterContinuousTimeMode()
        x = slave.continuous_states()
        k = [v.name for v in slave.states].index("cargo1_z_vel")
        if case == "time":
            refused(slave, lambda: slave.fmu.setTime(math.nan), slave.function("SetTime"), "NaN")
        elif case == "tunable in continuous-time mode":
            refused(slave, lambda: slave.set_real([slave.vr("RF")], [2e6]), slave.function("SetReal"), "RF",
                    "event mode")
        elif case == "NaN state":
            x[k] = math.nan
            refused(slave, lambda: slave.set_continuous_states(x), slave.function("SetContinuousStates"),
                    "cargo1_z_vel", "NaN")
        else:
            x[k] = 1e300
            discarded(slave, lambda: slave.set_continuous_states(x), slave.function("SetContinuousStates"),
                      "(cargo1_z_vel) = 1000000", "not a state of this model")
        assert slave.get_real(readings) == before, case
        slave.reset()
        slave.initialize()
        slave.advance(0.0, H)


@each_interface()
def test_printf_directives_reach_a_formatting_host_verbatim(fmu):
    name = "%s%n%s%n%x"
    slave = fmu(name)
    refused(slave, lambda: slave.advance(0.0, H), "illegal call")
    records = slave.take_log()
    slave.reset()
    slave.set_debug_logging(True, ["%s%n%d"])  # unknown category: a warning quoting it
    records += slave.take_log()
    slave.reset()
    refused(slave, lambda: slave.set_real([slave.vr("Mc")], [-1.0]), "Mc")
    records += slave.take_log()
    assert len(records) >= 3 and all(n == slave.logged_name() for _, n, _ in records), records
    assert any("%s%n%d" in m for _, _, m in records), records


@each_interface()
def test_unknown_category_warning_quotes_it_verbatim(fmu):
    slave = fmu("categories")
    slave.take_log()
    slave.set_debug_logging(True, ["%s%n%d"])
    assert any("%s%n%d" in m for _, _, m in slave.take_log())


@each_interface()
def test_garbage_serialized_states_are_refused_and_the_good_one_still_works(fmu):
    slave = fmu()
    slave.initialize()
    slave.advance(0.0, H)
    state = slave.get_state()
    good = slave.serialize(state)
    slave.free_state(state)
    for bad in (b"", good[:-1], good[:20], bytes(len(good)), b"%s%n" * 50, good[:30] + b"\xff" + good[31:]):
        refused(slave, lambda: slave.deserialize(bad), slave.function("DeSerializeFMUstate"))
    state = slave.deserialize(good)
    slave.set_state(state)
    slave.free_state(state)
    slave.advance(H, H)


@each_interface()
def test_after_an_error_only_getters_reset_and_states_work(fmu):
    slave = fmu()
    slave.initialize()
    slave.advance(0.0, H)
    readings = observed(slave, ("output", "local"))
    before = slave.get_real(readings)
    refused(slave, lambda: slave.set_real([slave.vr("q1")], [math.nan]), "q1")
    for call in (lambda: slave.advance(H, H),
                 lambda: slave.set_real([slave.vr("q1")], [0.0]),
                 lambda: slave.terminate(),
                 lambda: slave.enter_initialization()):
        refused(slave, call, "illegal call sequence")
        assert slave.get_real(readings) == before
    state = slave.get_state()
    slave.free_state(state)
    slave.reset()
    slave.initialize()
    slave.advance(0.0, H)
