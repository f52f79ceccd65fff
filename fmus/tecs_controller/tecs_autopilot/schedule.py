"""The inner-loop gain schedule: a table over (true airspeed, altitude), read once, interpolated
bilinearly in pure Python and clamped at the grid edges (`numerics.bilinear`, whose arithmetic
`numerics.BilinearTables` repeats with the last cell's corners kept).

The table is written by the design tool (`tecs-cosim design-gains`) as JSON:

    {"airspeeds": [m/s, ...], "altitudes": [m, ...],
     "gains": {name: [[value per airspeed] per altitude], ...},   (the names of InnerGains)
     "stall": {"masses": [kg, ...], "altitudes": [m, ...], "speeds": [[m/s per altitude] per mass]},
     ...}
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import NamedTuple

from .numerics import BilinearTables


class InnerGains(NamedTuple):
    """The scheduled inner-loop gains at one flight condition (a NamedTuple: one per step)."""

    throttle_kp: float  # throttle per thrust error [1/N]
    throttle_ki: float  # throttle per thrust error and second [1/(N s)]
    pitch_kp: float  # elevator per pitch error [1]
    pitch_ki: float  # elevator per pitch error and second [1/s]
    pitch_kq: float  # elevator per pitch rate [s]
    pitch_gain: float  # pitch command per unit of the pitch channel's output [rad]
    # the pitch normalization that matches the channels' loop gains, flown in the path modes (PoECP and
    # the altitude protection; `pitch_gain` is it moved for the +2 m/s step, `decoupling.py`) [rad]
    matched_pitch_gain: float


GAIN_NAMES = InnerGains._fields
MATCHED = "matched_pitch_gain"  # the one table a profile may leave out (`GainSchedule`)
# NamedTuples built every step: tuple.__new__ spares them their keyword-handling constructor (half the cost)
_new = tuple.__new__


class GainSchedule:
    """Scheduled inner-loop gains and stall speeds."""

    def __init__(self, table: dict):
        self.airspeeds = [float(v) for v in table["airspeeds"]]
        self.altitudes = [float(h) for h in table["altitudes"]]
        gains = table["gains"]
        # a profile designed before the +2 m/s step's check has no matched table: its pitch_gain is
        # the matched one
        self.gains = {name: gains[name] for name in GAIN_NAMES if name != MATCHED}
        self.gains[MATCHED] = gains.get(MATCHED, gains["pitch_gain"])
        stall = table["stall"]
        self.stall_masses = [float(m) for m in stall["masses"]]
        self.stall_altitudes = [float(h) for h in stall["altitudes"]]
        self.stall_speeds = stall["speeds"]
        for grid in (self.airspeeds, self.altitudes, self.stall_masses, self.stall_altitudes):
            if len(grid) < 2 or any(b <= a for a, b in zip(grid, grid[1:])):
                raise ValueError("gain schedule grids must be increasing with at least two points")
        # the interpolations of every step, each keeping its last cell (`numerics.BilinearTables`)
        self._gains = BilinearTables(self.airspeeds, self.altitudes, [self.gains[name] for name in GAIN_NAMES])
        self._stall = BilinearTables(self.stall_altitudes, self.stall_masses, [self.stall_speeds])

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
        return _new(InnerGains, self._gains.at(true_airspeed, altitude))

    def stall_speed(self, altitude: float, mass: float) -> float:
        """1-g stall speed (true airspeed) [m/s] at an altitude [m] and mass [kg]."""
        return self._stall.at(altitude, mass)[0]
