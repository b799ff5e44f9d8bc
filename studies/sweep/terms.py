"""The terms every part of the sweep config check shares (config.py documents the format).

The config's keys, defaults and reserved names; the value a `{ calculated = "NAME" }` entry
becomes; and how a problem is reported: every check appends to one _Checker, which raises a
single ConfigError with a message per bad entry, so that a config is refused with all its
problems at once and before any run. Kept apart so that the FMU reader (model.py), the table
checkers (axes.py, experiment.py) and the plan (plan.py) speak the same words without importing
one another.
"""
import dataclasses
import difflib
from typing import Any

DEFAULT_FMU_NAME = "VehicleCargo"
DEFAULT_CASE = "default"

TOP_KEYS = {"name", "description", "fmu", "system", "step", "outputs", "summary", "road", "parameters", "random",
            "cases", "metrics", "method"}
METHODS = ("time", "spectral")
# What a spectral run cannot give: figures of a time series rather than of a stationary process.
TIME_ONLY_METRICS = ("peak", "lift_off")
ROAD_KEYS = {"class", "speed", "length", "duration", "warmup", "seeds", "coherence"}
RANGE_KEYS = {"start", "stop", "num", "step", "scale"}
DISTRIBUTIONS = ("uniform", "loguniform", "normal", "choice")
RUN_METRICS = ("rms", "ms", "peak", "psd_peaks", "grms", "band_rms", "psd", "awz", "vdv", "lift_off")
METRICS = RUN_METRICS + ("E",)
PSD_DEFAULTS: dict[str, Any] = {"count": 2, "band": [0.5, 20.0], "nperseg": 4096, "prominence": 0.05}
# grms and band_rms: the band of the lab's truck profiles (ASTM D4169, MIL-STD-810 514), cut at
# the run's Nyquist frequency by the Welch estimate itself.
BAND_DEFAULTS: dict[str, Any] = {"band": [1.0, 200.0], "nperseg": 4096}
# awz and vdv = true: the FMU's ISO 2631-1 Wk-weighted seat acceleration; lift_off = true: the
# cushion margins (below zero, a cargo layer has lifted off the one under it).
COMFORT_OUTPUT = "seat_acc_z_Wk"
LIFT_OFF_OUTPUTS = ("cushion1_margin", "cushion2_margin")
ACCELERATION_UNIT = "m/s2"     # outputs in it get Grms and PSDs in g
E_OF = ("rms", "ms")
# Columns of every row besides parameters and metrics (a parameter may not be named like one).
RESERVED = {"run_id", "case", "sample", "road_class", "road_speed", "road_length", "seed", "steps",
            "wall_s", "road_s", "fmu_s", "metrics_s", "engine_s", "worker", "instance_run", "error"}
ROAD_COORDS = ("road_class", "road_speed", "road_length")
ROAD_CLASSES = "ABCDEFGH"      # ISO 8608, as the road crate names them
VEHICLE_INPUTS = ("q1", "q2", "q3", "q4")
# RoadProfile's variables that the [road] table sets in a system
ROAD_FMU_VARIABLES = ("road_class", "seed", "speed", "wheelbase", "lr_correlation")


class ConfigError(ValueError):
    """A config that cannot run; `messages` holds one line per bad entry."""

    def __init__(self, path, messages):
        self.path = str(path)
        self.messages = list(messages)
        super().__init__(f"{self.path}: " + "; ".join(self.messages))

    def report(self):
        lines = [f"sweep: {self.path} is refused ({len(self.messages)} problem"
                 f"{'s' if len(self.messages) != 1 else ''}); nothing was run:"]
        return "\n".join(lines + [f"  {m}" for m in self.messages])


@dataclasses.dataclass(frozen=True)
class Calculated:
    """A start value copied from a calculated parameter after enterInitializationMode."""
    source: str

    def label(self):
        return f"={self.source}"


def _sig(x):
    """A generated float rounded to 12 significant digits (0.30000000000000004 -> 0.3)."""
    return float(f"{x:.12g}")


def _number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


class _Checker:
    def __init__(self, path):
        self.path = path
        self.messages = []

    def error(self, where, message):
        self.messages.append(f"{where}: {message}")

    def unknown_keys(self, table, allowed, where):
        for key in table:
            if key not in allowed:
                hint = difflib.get_close_matches(key, sorted(allowed), n=1)
                at = f"{where}.{key}" if where else key
                self.error(at, "unknown entry" + (f" (did you mean {hint[0]!r}?)" if hint else "")
                           + f"; allowed: {', '.join(sorted(allowed))}")

    def raise_if_any(self):
        if self.messages:
            raise ConfigError(self.path, self.messages)
