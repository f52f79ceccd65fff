"""The inner-loop gain schedule: a table over (true airspeed, altitude), read once, interpolated
bilinearly in pure Python and clamped at the grid edges.

The table is written by the design tool (`tecs-cosim design-gains`) as JSON:

    {"airspeeds": [m/s, ...], "altitudes": [m, ...],
     "gains": {name: [[value per airspeed] per altitude], ...},
     "stall": {"masses": [kg, ...], "altitudes": [m, ...], "speeds": [[m/s per altitude] per mass]},
     ...}
"""

from __future__ import annotations

import json
from bisect import bisect_right
from pathlib import Path
from typing import NamedTuple


class InnerGains(NamedTuple):
    """The scheduled inner-loop gains at one flight condition (a NamedTuple: one per step)."""

    throttle_kp: float  # throttle per thrust error [1/N]
    throttle_ki: float  # throttle per thrust error and second [1/(N s)]
    pitch_kp: float  # elevator per pitch error [1]
    pitch_ki: float  # elevator per pitch error and second [1/s]
    pitch_kq: float  # elevator per pitch rate [s]
    pitch_gain: float  # pitch command per unit of the pitch channel's output [rad]


GAIN_NAMES = InnerGains._fields
# NamedTuples built every step: tuple.__new__ spares them their keyword-handling constructor (half the cost)
_new = tuple.__new__


def _bracket(grid: list[float], x: float) -> tuple[int, float]:
    """Index i and weight w so that x ~ (1 - w) grid[i] + w grid[i + 1], clamped to the grid."""
    if x <= grid[0]:
        return 0, 0.0
    if x >= grid[-1]:
        return len(grid) - 2, 1.0
    i = bisect_right(grid, x) - 1
    return i, (x - grid[i]) / (grid[i + 1] - grid[i])


def bilinear(xs: list[float], ys: list[float], table: list[list[float]], x: float, y: float) -> float:
    """Interpolate table[j][i] (row per y, column per x) at (x, y), clamped at the edges."""
    i, wx = _bracket(xs, x)
    j, wy = _bracket(ys, y)
    row0, row1 = table[j], table[j + 1]
    low = row0[i] + wx * (row0[i + 1] - row0[i])
    high = row1[i] + wx * (row1[i + 1] - row1[i])
    return low + wy * (high - low)


class GainSchedule:
    """Scheduled inner-loop gains and stall speeds."""

    def __init__(self, table: dict):
        self.airspeeds = [float(v) for v in table["airspeeds"]]
        self.altitudes = [float(h) for h in table["altitudes"]]
        self.gains = {name: table["gains"][name] for name in GAIN_NAMES}
        stall = table["stall"]
        self.stall_masses = [float(m) for m in stall["masses"]]
        self.stall_altitudes = [float(h) for h in stall["altitudes"]]
        self.stall_speeds = stall["speeds"]
        for grid in (self.airspeeds, self.altitudes, self.stall_masses, self.stall_altitudes):
            if len(grid) < 2 or any(b <= a for a, b in zip(grid, grid[1:])):
                raise ValueError("gain schedule grids must be increasing with at least two points")
        self._tables = [self.gains[name] for name in GAIN_NAMES]  # in the order of InnerGains

    @classmethod
    def load(cls, path: Path) -> GainSchedule:
        """The gain schedule read from the JSON file `path`."""
        return cls(json.loads(Path(path).read_text()))

    def at(self, true_airspeed: float, altitude: float) -> InnerGains:
        """All inner-loop gains at a flight condition (the cell is located once for all).

        Parameters
        ----------
        true_airspeed : float
            True airspeed [m/s].
        altitude : float
            Altitude [m].
        """
        i, wx = _bracket(self.airspeeds, true_airspeed)
        j, wy = _bracket(self.altitudes, altitude)
        gains = []
        for table in self._tables:
            row0, row1 = table[j], table[j + 1]
            low = row0[i] + wx * (row0[i + 1] - row0[i])
            gains.append(low + wy * (row1[i] + wx * (row1[i + 1] - row1[i]) - low))
        return _new(InnerGains, gains)

    def stall_speed(self, altitude: float, mass: float) -> float:
        """1-g stall speed (true airspeed) [m/s] at an altitude [m] and mass [kg]."""
        return bilinear(self.stall_altitudes, self.stall_masses, self.stall_speeds, altitude, mass)
