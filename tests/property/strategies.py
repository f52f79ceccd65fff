"""Hypothesis strategies for hostile-setpoint flights: start points anywhere in the envelope with
thrust to spare, random masses, random setpoint programs of steps and ramps inside and far outside
the envelope, and the paper's resilience pattern with random magnitudes."""

from __future__ import annotations

from hypothesis import assume
from hypothesis import strategies as st

from citation_plant import CITATION_II
from citation_plant.atmosphere import density_and_sound_speed
from citation_plant.performance import climb_rate, stall_speed
from tecs_autopilot import Limits
from tecs_cosim.contract import variables
from tecs_cosim.flight_properties import FlightCase

LIMITS = Limits()
HORIZON = 300.0  # setpoint changes happen in the first HORIZON seconds [s]
AFTER = 600.0  # flown after the last change [s]
START_CLIMB_MARGIN = 0.5  # a start point must leave this climb rate at full thrust [m/s]
# Far outside the envelope, but within what the SetpointSchedule accepts (its contract's ranges):
# a value beyond those is a bad parameter, refused at initialization (tests/contract).
_VALID = {v.name: v.valid for v in variables("SetpointSchedule", "parameter")}
ALTITUDES, AIRSPEEDS = _VALID["altitude_value_1"], _VALID["airspeed_value_1"]


def protected_range(altitude: float, mass: float) -> tuple[float, float]:
    """The autopilot's protected airspeed range at a point [m/s] (its defaults)."""
    v_min = LIMITS.stall_margin * stall_speed(CITATION_II, altitude, mass)
    v_max = (LIMITS.max_operating_mach - LIMITS.mach_margin) * density_and_sound_speed(altitude)[1]
    return v_min, v_max


@st.composite
def start_points(draw) -> dict:
    mass = draw(st.floats(5200.0, CITATION_II.max_takeoff_mass))
    altitude = draw(st.floats(100.0, 11000.0))
    v_min, v_max = protected_range(altitude, mass)
    assume(v_max > 1.05 * v_min)
    airspeed = draw(st.floats(1.02 * v_min, v_max))
    assume(climb_rate(CITATION_II, altitude, airspeed, mass) >= START_CLIMB_MARGIN)
    return {"altitude": altitude, "airspeed": airspeed, "mass": mass, "fuel_burn": draw(st.booleans())}


def _program(draw, inside: st.SearchStrategy, outside: st.SearchStrategy) -> tuple:
    """Up to four segments; a target is inside the envelope twice as often as far outside it."""
    segments = []
    for _ in range(draw(st.integers(0, 4))):
        time = draw(st.floats(1.0, HORIZON))
        value = draw(st.one_of(inside, inside, outside))
        ramp = draw(st.one_of(st.just(0.0), st.floats(1.0, 200.0)))
        segments.append((time, value, ramp))
    return tuple(sorted(segments))


@st.composite
def random_programs(draw) -> FlightCase:
    start = draw(start_points())
    h0 = start["altitude"]
    v_min, v_max = protected_range(h0, start["mass"])
    altitudes = _program(draw, st.floats(h0 - 2500.0, h0 + 2500.0), st.floats(*ALTITUDES))
    airspeeds = _program(draw, st.floats(v_min - 10.0, v_max + 10.0), st.floats(*AIRSPEEDS))
    case = FlightCase(**start, altitude_program=altitudes, airspeed_program=airspeeds, label="random program")
    return FlightCase(**{**case.__dict__, "stop_time": case.last_change() + AFTER})


@st.composite
def resilience_patterns(draw) -> FlightCase:
    """Accelerated climb; steep climb while accelerating; constant-airspeed descent; steep descent
    while decelerating (paper Fig. 7), each of random size and duration."""
    start = draw(start_points())
    h, v = start["altitude"], start["airspeed"]
    t = draw(st.floats(5.0, 30.0))
    altitudes, airspeeds = [], []
    for climb, accelerate, duration in (
        (st.floats(300.0, 3000.0), st.floats(5.0, 40.0), st.floats(100.0, 400.0)),
        (st.floats(1000.0, 5000.0), st.floats(5.0, 30.0), st.floats(200.0, 500.0)),
        (st.floats(-3000.0, -1000.0), st.just(0.0), st.floats(150.0, 400.0)),
        (st.floats(-5000.0, -1000.0), st.floats(-40.0, -10.0), st.floats(300.0, 500.0)),
    ):
        h, v = h + draw(climb), v + draw(accelerate)
        altitudes.append((t, h, 0.0))
        airspeeds.append((t, v, 0.0))
        t += draw(duration)
    return FlightCase(
        **start,
        altitude_program=tuple(altitudes),
        airspeed_program=tuple(airspeeds),
        stop_time=t,
        label="resilience pattern",
    )


def flight_cases() -> st.SearchStrategy:
    return st.one_of(random_programs(), resilience_patterns())
