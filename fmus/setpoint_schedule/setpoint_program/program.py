"""Setpoint programs: an initial value followed by timed steps and ramps.

Segment k starts at time t_k and moves the setpoint from wherever the program is at t_k to the
value v_k over r_k seconds (r_k = 0: a step). Segments with t_k < 0 are unused. Standard library
only: this runs inside the FMU.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Segment:
    """One segment of a setpoint program: from `time` [s], move to `value` over `ramp` [s].

    Parameters
    ----------
    time : float
        Start of the segment [s]; negative: unused.
    value : float
        The target: altitude [m] or true airspeed [m/s].
    ramp : float
        Duration of the ramp to the target [s]; 0 for a step.
    """

    time: float  # start [s]
    value: float  # target [m or m/s]
    ramp: float  # duration of the ramp to the target [s]; 0 for a step


class Program:
    """A piecewise-linear setpoint history."""

    def __init__(self, initial: float, segments: list[Segment]):
        for s in segments:
            if not (math.isfinite(s.time) and math.isfinite(s.value) and math.isfinite(s.ramp) and s.ramp >= 0.0):
                raise ValueError(f"segment {s} is not finite or has a negative ramp")
        if not math.isfinite(initial):
            raise ValueError(f"initial value {initial} is not finite")
        self.initial = initial
        self.segments = sorted((s for s in segments if s.time >= 0.0), key=lambda s: s.time)
        self.starts = []  # the program's value when each segment begins
        for s in self.segments:
            self.starts.append(self.value(s.time))

    def value(self, t: float) -> float:
        """The setpoint at time t [s]."""
        current = self.initial
        for segment, start in zip(self.segments, self.starts):
            if t < segment.time:
                break
            progress = 1.0 if segment.ramp == 0.0 else min(1.0, (t - segment.time) / segment.ramp)
            current = start + progress * (segment.value - start)
        return current
