"""fmpy.simulate_fmu, the way users run the FMU, on the default experiment."""
import fmpy
import numpy as np

from studies import reference_model as rm
from studies import signals


def road_table(t):
    """simulate_fmu's input: a structured array with a 'time' column and one per input."""
    u = signals.mixed_road(t)
    table = np.zeros(len(t), dtype=[("time", float)] + [(q, float) for q in ("q1", "q2", "q3", "q4")])
    table["time"] = t
    for i, q in enumerate(("q1", "q2", "q3", "q4")):
        table[q] = u[:, i]
    return table


def test_default_experiment_with_road_input(fmu_path):
    t = np.linspace(0.0, 10.0, 4001)
    result = fmpy.simulate_fmu(fmu_path, input=road_table(t), output=list(rm.OUTPUT_NAMES),
                               output_interval=0.0025)
    assert result["time"][0] == 0.0 and np.isclose(result["time"][-1], 10.0)
    assert len(result) == 4001
    for name in rm.OUTPUT_NAMES:
        y = result[name]
        assert np.all(np.isfinite(y)), name
        assert abs(y[0]) < 1e-12, name                 # starts at rest, no road offset
        assert np.max(np.abs(y)) > 1e-3, name          # every output responds to the road


def test_zero_input_stays_at_rest(fmu_path):
    result = fmpy.simulate_fmu(fmu_path, output=list(rm.OUTPUT_NAMES), output_interval=0.0025,
                               stop_time=1.0)
    for name in rm.OUTPUT_NAMES:
        assert np.max(np.abs(result[name])) < 1e-12, name
