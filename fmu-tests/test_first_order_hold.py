"""RoadProfile's output derivatives through fmpy, and the first-order hold they give
VehicleCargo in a co-simulation: each elevation's rate matches the road a moment later, and a
1 ms co-simulation that passes the rates on as input derivatives follows a 0.1 ms one far more
closely than one that holds the road over each step (docs/validity.md measures it at 1-50 ms)."""
import numpy as np
import pytest

from conftest import Slave, packed
from studies import road_system as rs
from studies.road_system import QS

SPEED = 20.0          # m/s: one 2 cm grid segment of the road per millisecond


@pytest.fixture(scope="module")
def fmus():
    return (packed(rs.road_profile_fmu(), "ROADPROFILE_FMU"),
            packed(rs.vehicle_cargo_fmu(), "VEHICLECARGO_FMU"))


def rates(road):
    return road.derivatives(QS + ("distance",))


def test_elevations_move_at_their_rates(fmus):
    road = Slave(fmus[0], dict(speed=17.0, road_class=3))
    try:
        for _ in range(25):
            rate, before = rates(road), road.get(QS)
            road.step(1e-6)
            after = road.get(QS)
            quotient = (np.array(after) - before) / 1e-6
            assert quotient == pytest.approx(rate[:4], rel=1e-6, abs=1e-9)
            assert rate[4] == 17.0
            road.step(0.0113)
    finally:
        road.close()


def cosimulate(fmus, h, steps, hold):
    """cargo2_acc_z every step of h: the road stepped first, its elevations (and, with
    hold='first', their rates as input derivatives) given to VehicleCargo for the step."""
    road = Slave(fmus[0], dict(speed=SPEED, road_class=3), name="road")
    truck = Slave(fmus[1], {}, inputs=dict(zip(QS, road.get(QS))), name="truck")
    try:
        values = []
        for _ in range(steps):
            truck.set(dict(zip(QS, road.get(QS))))
            if hold == "first":
                truck.set_derivatives(dict(zip(QS, rates(road)[:4])))
            truck.step(h)
            road.step(h)
            values.append(truck.get(["cargo2_acc_z"])[0])
    finally:
        road.close()
        truck.close()
    return np.array(values)


def test_first_order_hold_follows_the_fine_run(fmus):
    fine = cosimulate(fmus, 1e-4, 5000, "held")[9::10]
    held = cosimulate(fmus, 1e-3, 500, "held")
    first = cosimulate(fmus, 1e-3, 500, "first")
    error = {name: np.sqrt(np.mean((run - fine) ** 2)) for name, run in (("held", held), ("first", first))}
    print(f"\nRMS deviation from the 0.1 ms run at 1 ms: {error}")
    assert error["first"] < 0.3 * error["held"], error
