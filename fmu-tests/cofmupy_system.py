"""`python cofmupy_system.py ROAD.fmu TRUCK.fmu VALVE.fmu STEPS RESULT.npz`: cofmupy's Jacobi
master on the three FMI 2.0 archives (RoadProfile, VehicleCargo, ValveController) wired as the
semi-active system (RoadProfile's road into VehicleCargo, the truck's suspension sensors into
ValveController, its valve openings back), STEPS steps of 2.5 ms; every recorded series saved as
"<fmu>.<variable>", with the master's times.
test_old_readers.py runs it in the venv that holds cofmupy (and the fmpy 0.3.20 it pins)."""
import sys

import numpy as np
from cofmupy import Coordinator

H = 0.0025
ROAD = ["q1", "q2", "q3", "q4"]
SENSORS = ["h_rl", "h_rr", "h_rl_vel", "h_rr_vel", "body_rl_z_vel", "body_rr_z_vel"]
VALVES = ["valve_rl", "valve_rr"]


def wires(source, target, names):
    return [{"source": {"id": source, "variable": n, "type": "fmu"},
             "target": [{"id": target, "variable": n, "type": "fmu"}]} for n in names]


if __name__ == "__main__":
    road, truck, valve, steps, out = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]
    config = {
        "fmus": [{"id": "road", "path": road, "initialization": {"speed": 20.0}},
                 {"id": "truck", "path": truck, "initialization": {"RF": 2e6}},
                 {"id": "valve", "path": valve, "initialization": {}}],
        "connections": wires("road", "truck", ROAD) + wires("truck", "valve", SENSORS) + wires("valve", "truck", VALVES),
        "cosim_method": "jacobi",
    }
    coordinator = Coordinator()
    coordinator.start(config)
    for _ in range(steps):
        coordinator.do_step(H)
    results = coordinator.get_results()
    np.savez(out, **{"time" if key == "time" else ".".join(key): np.asarray(values, float)
                     for key, values in results.items()})
