"""The semi_active system (systems/semi_active, packed as target/ssp/semi_active.ssp): road_truck
with ValveController closing the loop. RoadProfile's q1..q4 drive VehicleCargo; VehicleCargo's rear
sensors drive ValveController's inputs of the same names; ValveController's valve_rl/valve_rr drive
VehicleCargo's valve inputs. For test_semi_active.py; the study of the strategies is Rust's
(`cargo xtask semi-active`, xtask/src/tasks/semi_active/).

Both masters exchange Jacobi style (road_system.py's docstring; test_semi_active.py checks each,
bit for bit, against the Rust master exchanging as it does, `road_system.rust_master`): every
FMU steps from t_k with the inputs it was given at t_k, and only then do the values move along the connections. ValveController's valves depend
directly on its inputs, but neither master evaluates that feedthrough within a communication
point: the command read after the step from t_k is the one for the sensors of t_k, and VehicleCargo
holds it over the next step, from t_k+1. So the loop has one step of pure delay.
- fmpy: every connector starts at 0, so over the first step VehicleCargo holds q = 0 and both
  valves closed (0), and ValveController sees sensors 0. Its result row k is the connectors after
  step k: VehicleCargo.valve_rl there is the command it holds over step k + 1.
- libcosim: initialization passes the values along (the road's q(t_0) to the truck, the truck's
  sensors at equilibrium to the controller, the controller's first command to the truck), so the
  first step holds q(t_0), the sensors of t_0 and their command. Its observer reports for an input
  the value held over the step just taken: VehicleCargo.valve_rl at row k + 1 is
  ValveController.valve_rl at row k.
"""
import os
import pathlib

import numpy as np

from . import road_system as rs
from .road_system import QS

SENSORS = ("h_rl", "h_rr", "h_rl_vel", "h_rr_vel", "body_rl_z_vel", "body_rr_z_vel")
VALVES = ("valve_rl", "valve_rr")
OUTPUTS = ("floor_acc_z", "cargo1_acc_z", "cargo1_acc_pitch", "cargo2_acc_z", "cargo2_acc_pitch",
           "cargo2_acc_roll", "seat_acc_z", "seat_acc_z_Wk", "cushion1_margin", "cushion2_margin")
RECORD = {"RoadProfile": QS, "VehicleCargo": OUTPUTS + SENSORS + VALVES, "ValveController": VALVES}


def ssp_file():
    return str(pathlib.Path(os.environ.get("SEMIACTIVE_SSP", rs.TARGET / "ssp" / "semi_active.ssp")).resolve())


def switches(valve):
    """How often a valve's command changes along a run."""
    return int(np.count_nonzero(np.diff(np.asarray(valve)) != 0))
