"""The random generation of hostile-setpoint flights: start points anywhere in the envelope with
thrust to spare, random masses, random setpoint programs of steps and ramps inside and far outside
the envelope, and the paper's resilience pattern (Fig. 7) with random magnitudes and durations.

One generator serves two sources of randomness, through the `Draw` interface it draws from:

- `SeededDraw`, Python's `random.Random`: `seeded_case(seed, index)` is the flight `index` of the
  campaign seeded `seed`, the same flight on every machine and in every process (the campaign kind
  `hostile` flies these);
- hypothesis, in the property tests (`tests/property/strategies.py` adapts its `draw`), which
  explores the same space and shrinks a failing case.

Standard library and the host-side physics only (no test dependency).
"""

from __future__ import annotations

import math
import random
from typing import Protocol

from citation_plant import CITATION_II
from citation_plant.atmosphere import density_and_sound_speed
from citation_plant.performance import climb_rate, stall_speed
from tecs_autopilot import Limits

from .contract import variables
from .flight_properties import FlightCase

LIMITS = Limits()
HORIZON = 300.0  # setpoint changes happen in the first HORIZON seconds [s]
AFTER = 600.0  # flown after the last change of a random program [s]
START_CLIMB_MARGIN = 0.5  # a start point must leave this climb rate at full thrust [m/s]
MAX_SEGMENTS = 4  # setpoint segments per channel of a random program
MAX_ATTEMPTS = 1000  # start points drawn before a seeded case gives up
RANDOM_PROGRAM, RESILIENCE_PATTERN = "random program", "resilience pattern"
# Far outside the envelope, but within what the SetpointSchedule accepts (its contract's ranges):
# a value beyond those is a bad parameter, refused at initialization (tests/contract).
_VALID = {v.name: v.valid for v in variables("SetpointSchedule", "parameter")}
ALTITUDES, AIRSPEEDS = _VALID["altitude_value_1"], _VALID["airspeed_value_1"]  # [m], [m/s]
# The resilience pattern's four phases: (altitude change [m], airspeed change [m/s], duration [s])
# ranges of an accelerated climb, a steep climb while accelerating, a constant-airspeed descent and
# a steep descent while decelerating.
_RESILIENCE_PHASES = (
    ((300.0, 3000.0), (5.0, 40.0), (100.0, 400.0)),
    ((1000.0, 5000.0), (5.0, 30.0), (200.0, 500.0)),
    ((-3000.0, -1000.0), (0.0, 0.0), (150.0, 400.0)),
    ((-5000.0, -1000.0), (-40.0, -10.0), (300.0, 500.0)),
)


class Rejected(Exception):
    """A draw that does not make a case (`Draw.assume` with a false condition)."""


class Draw(Protocol):
    """What the generator draws from."""

    def floats(self, low: float, high: float) -> float:
        """A float in [low, high]."""

    def integers(self, low: int, high: int) -> int:
        """An integer in [low, high]."""

    def booleans(self) -> bool:
        """True or False."""

    def assume(self, condition: bool) -> None:
        """Reject the case being drawn unless `condition`."""


class SeededDraw:
    """A `Draw` on Python's Mersenne Twister; every value comes from `random()` alone, whose
    sequence for a given seed Python keeps the same across versions and platforms.

    Parameters
    ----------
    rng : random.Random
        The generator drawn from (advanced by each draw).
    """

    def __init__(self, rng: random.Random):
        self.rng = rng

    def floats(self, low: float, high: float) -> float:
        """A float drawn uniformly from [`low`, `high`), in their unit."""
        return low + (high - low) * self.rng.random()

    def integers(self, low: int, high: int) -> int:
        """An integer drawn uniformly from `low` to `high`, both included."""
        return low + min(math.floor(self.rng.random() * (high - low + 1)), high - low)

    def booleans(self) -> bool:
        """True or False, each with probability 1/2."""
        return self.rng.random() < 0.5

    def assume(self, condition: bool) -> None:
        """Reject the flight being drawn (raise `Rejected`) unless `condition` holds."""
        if not condition:
            raise Rejected


def protected_range(altitude: float, mass: float) -> tuple[float, float]:
    """The autopilot's protected airspeed range (its default limits) at a point.

    Parameters
    ----------
    altitude : float
        [m]
    mass : float
        [kg]

    Returns
    -------
    tuple of float
        The protection minimum and maximum true airspeeds [m/s].
    """
    v_min = LIMITS.stall_margin * stall_speed(CITATION_II, altitude, mass)
    v_max = (LIMITS.max_operating_mach - LIMITS.mach_margin) * density_and_sound_speed(altitude)[1]
    return v_min, v_max


def start_point(draw: Draw) -> dict:
    """A trim point: altitude 100 m to 11 km [m], a true airspeed [m/s] in the protected range
    that leaves START_CLIMB_MARGIN of climb at full thrust, mass 5200 kg to MTOW [kg], fuel burn."""
    mass = draw.floats(5200.0, CITATION_II.max_takeoff_mass)
    altitude = draw.floats(100.0, 11000.0)
    v_min, v_max = protected_range(altitude, mass)
    draw.assume(v_max > 1.05 * v_min)
    airspeed = draw.floats(1.02 * v_min, v_max)
    draw.assume(climb_rate(CITATION_II, altitude, airspeed, mass) >= START_CLIMB_MARGIN)
    return {"altitude": altitude, "airspeed": airspeed, "mass": mass, "fuel_burn": draw.booleans()}


def _program(draw: Draw, inside: tuple[float, float], outside: tuple[float, float]) -> tuple:
    """Up to MAX_SEGMENTS (start [s], target, ramp [s]) segments, sorted by start; a target is
    inside the envelope twice as often as far outside it; half the segments are steps."""
    segments = []
    for _ in range(draw.integers(0, MAX_SEGMENTS)):
        time = draw.floats(1.0, HORIZON)
        value = draw.floats(*(outside if draw.integers(0, 2) == 2 else inside))
        ramp = draw.floats(1.0, 200.0) if draw.booleans() else 0.0
        segments.append((time, value, ramp))
    return tuple(sorted(segments))


def random_program(draw: Draw) -> FlightCase:
    """A random program of each channel from a random start point, flown AFTER seconds past its
    last change."""
    start = start_point(draw)
    h0 = start["altitude"]
    v_min, v_max = protected_range(h0, start["mass"])
    altitudes = _program(draw, (h0 - 2500.0, h0 + 2500.0), ALTITUDES)
    airspeeds = _program(draw, (v_min - 10.0, v_max + 10.0), AIRSPEEDS)
    case = FlightCase(**start, altitude_program=altitudes, airspeed_program=airspeeds, label=RANDOM_PROGRAM)
    return FlightCase(**{**case.__dict__, "stop_time": case.last_change() + AFTER})


def resilience_pattern(draw: Draw) -> FlightCase:
    """The paper's resilience sequence (Fig. 7) from a random start point, each phase of random
    size and duration; the flight ends with the last phase."""
    start = start_point(draw)
    h, v = start["altitude"], start["airspeed"]
    t = draw.floats(5.0, 30.0)
    altitudes, airspeeds = [], []
    for climb, accelerate, duration in _RESILIENCE_PHASES:
        h += draw.floats(*climb)
        v += draw.floats(*accelerate)
        altitudes.append((t, h, 0.0))
        airspeeds.append((t, v, 0.0))
        t += draw.floats(*duration)
    return FlightCase(
        **start,
        altitude_program=tuple(altitudes),
        airspeed_program=tuple(airspeeds),
        stop_time=t,
        label=RESILIENCE_PATTERN,
    )


def flight_case(draw: Draw) -> FlightCase:
    """A random program or a resilience pattern, one as often as the other."""
    return resilience_pattern(draw) if draw.booleans() else random_program(draw)


def seeded_case(seed: int, index: int) -> FlightCase:
    """Flight `index` of the campaign seeded `seed`: always the same flight.

    Each flight has its own generator, seeded by the text ``"hostile:<seed>:<index>"`` (a text seed
    does not depend on the process's hash seed), so a flight does not depend on the others drawn.
    Rejected start points are drawn again from the same generator.

    Parameters
    ----------
    seed : int
        The campaign's seed.
    index : int
        The flight's number in the campaign (0, 1, ...).
    """
    draw = SeededDraw(random.Random(f"hostile:{int(seed)}:{int(index)}"))
    for _ in range(MAX_ATTEMPTS):
        try:
            return flight_case(draw)
        except Rejected:
            continue
    raise RuntimeError(f"no start point in {MAX_ATTEMPTS} draws (seed {seed}, flight {index})")
