"""Best-rate-of-climb speed for the current altitude and mass, from a table the design tools
compute from the plant's performance model (`tecs-cosim design-climb`): JSON

    {"altitudes": [m, ...], "masses": [kg, ...], "speeds": [[true airspeed, m/s, per altitude] per mass]}

Interpolated linearly in altitude and in mass, clamped at the table's edges.
"""

from __future__ import annotations

import json
from pathlib import Path


def _locate(grid: list[float], x: float) -> tuple[int, float]:
    """Lower index and fraction of x in an increasing grid, clamped."""
    if x <= grid[0]:
        return 0, 0.0
    for i in range(len(grid) - 1):
        if x <= grid[i + 1]:
            return i, (x - grid[i]) / (grid[i + 1] - grid[i])
    return len(grid) - 2, 1.0


class ClimbSpeeds:
    def __init__(self, table: dict):
        self.altitudes = [float(h) for h in table["altitudes"]]
        self.masses = [float(m) for m in table["masses"]]
        self.speeds = [[float(v) for v in row] for row in table["speeds"]]

    @classmethod
    def load(cls, path: Path) -> ClimbSpeeds:
        return cls(json.loads(Path(path).read_text()))

    def speed(self, altitude: float, mass: float) -> float:
        """Best-rate-of-climb true airspeed [m/s] at an altitude [m] and mass [kg]."""
        i, fh = _locate(self.altitudes, altitude)
        j, fm = _locate(self.masses, mass)
        along = [row[i] + fh * (row[i + 1] - row[i]) for row in (self.speeds[j], self.speeds[j + 1])]
        return along[0] + fm * (along[1] - along[0])
