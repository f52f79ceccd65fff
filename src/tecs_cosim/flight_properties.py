"""Hostile-setpoint flights and the rules every one of them must keep, each with its figure (the
README's "Hostile setpoints" lists them).

A `FlightCase` is a start point, a setpoint program per channel, a stop time and the FMU parameters
it is flown with; `fly` co-simulates it through the runner, `violations` and `checks` judge it. The
random cases come from `tecs_cosim.hostile_flights`; this module has no test dependency, so a
regression case file (`FlightCase.to_json`) replays anywhere.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from citation_plant import CITATION_II
from citation_plant.aerodynamics import max_lift
from citation_plant.performance import climb_rate
from tecs_autopilot import Limits
from tecs_autopilot.fast_law import PAPER

from .contract import SETPOINT_SEGMENTS
from .runner import Result, Runner
from .scenarios import STALL_TOLERANCE
from .stall_ratio import lowest_stall_ratio

MACH_TOLERANCE = 0.01  # above M_MO [1]
FLOOR_TOLERANCE = 5.0  # below the altitude floor, min_altitude [m] (issue 14)
REACH_ALTITUDE = 5.0  # [m]
REACH_AIRSPEED = 0.5  # [m/s]
REACH_CLIMB_MARGIN = 1.5  # climb rate left at full thrust for a setpoint to count as reachable [m/s]
SETTLE_TIME = 250.0  # time a reachable setpoint is given, plus the climb or descent at the rates below [s]
SLOWEST_CLIMB = 2.0  # [m/s]
SLOWEST_DESCENT = 8.0  # [m/s]
SLOWEST_ACCELERATION = 0.1  # [m/s2]

Segment = tuple[float, float, float]  # start [s], target, ramp duration [s]

_MACHS = np.linspace(0.0, 0.75, 16)  # beyond M_MO + 0.03 the last value holds
_STALL_ALPHAS = np.array([max_lift(CITATION_II, x)[0] for x in _MACHS])  # alpha of maximum lift [rad]


@dataclass(frozen=True)
class FlightCase:
    """A hostile-setpoint flight: the trim it starts from, its setpoint programs and its length.

    Parameters
    ----------
    altitude : float
        Trim altitude [m].
    airspeed : float
        Trim true airspeed [m/s].
    mass : float
        Initial mass [kg].
    fuel_burn : bool
        Whether the plant burns fuel.
    altitude_program, airspeed_program : tuple of Segment
        Setpoint segments (start [s], target [m or m/s], ramp [s]), at most `SETPOINT_SEGMENTS` each.
    stop_time : float
        Length of the flight [s].
    label : str
        What kind of case (for statistics; not compared).
    parameters : dict
        "component.variable" -> value, set after the case's own values (the axes a campaign flies
        the case along, e.g. the autopilot's control law).
    """

    altitude: float  # trim altitude [m]
    airspeed: float  # trim true airspeed [m/s]
    mass: float  # [kg]
    fuel_burn: bool
    altitude_program: tuple[Segment, ...] = ()
    airspeed_program: tuple[Segment, ...] = ()
    stop_time: float = 300.0  # [s]
    label: str = field(default="", compare=False)  # what kind of case (for statistics)
    # "component.variable" -> value set after the case's own values: the axes a campaign flies
    # the case along (e.g. the autopilot's control law)
    parameters: dict = field(default_factory=dict)

    def __post_init__(self):
        for program in (self.altitude_program, self.airspeed_program):
            if len(program) > SETPOINT_SEGMENTS:
                raise ValueError(f"at most {SETPOINT_SEGMENTS} segments per channel, not {len(program)}")

    def overrides(self) -> dict[str, float | bool | str]:
        """The runner's `--set` values of this case (every setpoint segment, used or not, then
        its `parameters`)."""
        values: dict[str, float | bool] = {
            "aircraft.initial_altitude": self.altitude,
            "aircraft.initial_airspeed": self.airspeed,
            "aircraft.initial_mass": self.mass,
            "aircraft.initial_flight_path_angle": 0.0,
            "aircraft.fuel_burn": self.fuel_burn,
            "setpoints.altitude_initial": self.altitude,
            "setpoints.airspeed_initial": self.airspeed,
            "setpoints.climb_mode": False,
        }
        for channel, program in (("altitude", self.altitude_program), ("airspeed", self.airspeed_program)):
            for k in range(1, SETPOINT_SEGMENTS + 1):
                time, value, ramp = program[k - 1] if k <= len(program) else (-1.0, 0.0, 0.0)
                values |= {
                    f"setpoints.{channel}_time_{k}": time,
                    f"setpoints.{channel}_value_{k}": value,
                    f"setpoints.{channel}_ramp_{k}": ramp,
                }
        return values | self.parameters

    def last_change(self) -> float:
        """When the last setpoint segment ends [s] (0 if there is none)."""
        ends = [t + r for t, _, r in (*self.altitude_program, *self.airspeed_program) if t >= 0.0]
        return max(ends, default=0.0)

    def to_json(self) -> str:
        """The case as JSON text (the form of the regression cases)."""
        return json.dumps(asdict(self), indent=2)

    @classmethod
    def from_json(cls, text: str) -> FlightCase:
        """The case written by `to_json`."""
        d = json.loads(text)
        d["altitude_program"] = tuple(tuple(s) for s in d["altitude_program"])
        d["airspeed_program"] = tuple(tuple(s) for s in d["airspeed_program"])
        return cls(**d)


def fly(case: FlightCase, ssp: Path, step: float = 0.02, law: str = PAPER) -> Result:
    """Co-simulate the case through the runner on an SSP package of the system, the autopilot
    flying `law` (its parameter of that name)."""
    overrides = case.overrides() if law == PAPER else case.overrides() | {"autopilot.law": law}
    return Runner(ssp, overrides).run(case.stop_time, step)


def _final_setpoints(case: FlightCase, result: Result) -> tuple[float, float]:
    """The altitude setpoint the autopilot flies at the end (after its floor) and its final
    airspeed command (the airspeed setpoint within the protected range)."""
    altitude = max(float(result["setpoints.altitude_setpoint"][-1]), Limits().min_altitude)
    return altitude, float(result["autopilot.airspeed_command"][-1])


def reach_time(case: FlightCase, result: Result) -> float:
    """Time the flight needs after its last setpoint change to reach its final setpoints [s]."""
    t = result["time"]
    i = min(int(np.searchsorted(t, case.last_change())), len(t) - 1)
    altitude, airspeed = _final_setpoints(case, result)
    dh = altitude - float(result["aircraft.altitude"][i])
    dv = abs(airspeed - float(result["aircraft.true_airspeed"][i]))
    return SETTLE_TIME + (dh / SLOWEST_CLIMB if dh > 0.0 else -dh / SLOWEST_DESCENT) + dv / SLOWEST_ACCELERATION


def reachable(case: FlightCase, result: Result) -> bool:
    """Whether the final setpoints are reachable and the flight left time to reach them."""
    altitude, airspeed = _final_setpoints(case, result)
    mass = float(result["aircraft.mass"][-1])
    if case.stop_time - case.last_change() < reach_time(case, result):
        return False
    return climb_rate(CITATION_II, altitude, airspeed, mass) >= REACH_CLIMB_MARGIN


@dataclass(frozen=True)
class Check:
    """One rule applied to one flight: its measured figure against its limit.

    Parameters
    ----------
    rule : str
        The rule's name (one of RULES).
    value : float
        The flight's figure, in `unit`.
    limit : float
        The rule's bound, in `unit`.
    comparison : str
        ``"<"``, ``"<="`` or ``">="``: how `value` must compare with `limit`.
    unit : str
        The unit of `value` and `limit`.
    message : str
        What the flight broke, with its measured value (meaningful when the check fails).
    """

    rule: str
    value: float
    limit: float
    comparison: str
    unit: str
    message: str

    @property
    def passed(self) -> bool:
        """Whether `value` compares with `limit` as `comparison` says."""
        if self.comparison == "<":
            return self.value < self.limit
        if self.comparison == "<=":
            return self.value <= self.limit
        return self.value >= self.limit


_LIMITS = Limits()
_BOUNDS = {  # actuator column -> (lower, upper) bound [1 or rad]
    "aircraft.throttle": (0.0, 1.0),
    "autopilot.throttle_command": (0.0, 1.0),
    "aircraft.elevator": (_LIMITS.elevator_min, _LIMITS.elevator_max),
    "autopilot.elevator_command": (_LIMITS.elevator_min, _LIMITS.elevator_max),
}
BOUND_TOLERANCE = 1e-12  # beyond an actuator's limit [1 or rad]


def _bound_rule(column: str) -> str:
    return f"{column.replace('.', '_')}_beyond_limits"


# rule -> (its limit, comparison, unit); the flight's figure of each is in `checks`
RULES = {
    "run_complete": (1.0, ">=", "1"),
    "non_finite_outputs": (0.0, "<=", "1"),
    "alpha_above_max_lift": (0.0, "<", "rad"),
    "lowest_stall_ratio": (_LIMITS.stall_margin - STALL_TOLERANCE, ">=", "1"),
    "highest_mach": (_LIMITS.max_operating_mach + MACH_TOLERANCE, "<=", "1"),
    "lowest_altitude": (_LIMITS.min_altitude - FLOOR_TOLERANCE, ">=", "m"),
    **{_bound_rule(c): (BOUND_TOLERANCE, "<=", "rad" if "elevator" in c else "1") for c in _BOUNDS},
    "final_altitude_error": (REACH_ALTITUDE, "<=", "m"),
    "final_airspeed_error": (REACH_AIRSPEED, "<=", "m/s"),
}


def _check(rule: str, value: float, message: str) -> Check:
    limit, comparison, unit = RULES[rule]
    return Check(rule, float(value), limit, comparison, unit, message)


def checks(case: FlightCase, result: Result) -> list[Check]:
    """Every rule that applies to the flight, with its figure.

    A flight with non-finite outputs is judged on that alone; the final setpoint's errors are
    checked only when it is reachable (`reachable`) in a complete run.
    """
    found = [_check("run_complete", result.complete, f"the run stopped: {result.error}")]
    finite = np.isfinite(result.values)
    if not np.all(finite):
        bad = sorted({result.names[j] for j in np.nonzero(~finite)[1]})
        return found + [
            _check("non_finite_outputs", np.count_nonzero(~finite), f"non-finite values in {', '.join(bad)}")
        ]
    found.append(_check("non_finite_outputs", 0, ""))
    t, h, v = result["time"], result["aircraft.altitude"], result["aircraft.true_airspeed"]
    alpha, mach = result["aircraft.angle_of_attack"], result["aircraft.mach"]
    margin = alpha - np.interp(mach, _MACHS, _STALL_ALPHAS)
    i = int(margin.argmax())
    found.append(
        _check(
            "alpha_above_max_lift",
            margin[i],
            f"stall: alpha {math.degrees(alpha[i]):.2f} deg at Mach {mach[i]:.3f}, t = {t[i]:g} s",
        )
    )
    ratio, i = lowest_stall_ratio(result, samples=2000)
    found.append(
        _check(
            "lowest_stall_ratio",
            ratio,
            f"airspeed {v[i]:.1f} m/s = {ratio:.3f} V_s(1 g) at t = {t[i]:g} s, h = {h[i]:.0f} m",
        )
    )
    i = int(mach.argmax())
    found.append(_check("highest_mach", mach[i], f"Mach {mach[i]:.4f} above M_MO at t = {t[i]:g} s"))
    i = int(h.argmin())
    found.append(
        _check(
            "lowest_altitude",
            h[i],
            f"altitude {h[i]:.2f} m, below the floor - {FLOOR_TOLERANCE:g} m, at t = {t[i]:g} s",
        )
    )
    for column, (lo, hi) in _BOUNDS.items():
        x = result[column]
        found.append(
            _check(
                _bound_rule(column),
                max(lo - x.min(), x.max() - hi),
                f"{column} left [{lo:g}, {hi:g}]: [{x.min():.6g}, {x.max():.6g}]",
            )
        )
    if result.complete and reachable(case, result):
        altitude, airspeed = _final_setpoints(case, result)
        message = (
            f"reachable setpoint not reached: altitude {h[-1]:.1f} m for {altitude:.1f} m, "
            f"airspeed {v[-1]:.2f} m/s for {airspeed:.2f} m/s at t = {t[-1]:g} s"
        )
        found.append(_check("final_altitude_error", abs(h[-1] - altitude), message))
        found.append(_check("final_airspeed_error", abs(v[-1] - airspeed), message))
    return found


def violations(case: FlightCase, result: Result) -> list[str]:
    """What the flight broke ([] if nothing), each with its measured value (one line per broken
    rule; the final setpoint's altitude and airspeed share one)."""
    return list(dict.fromkeys(c.message for c in checks(case, result) if not c.passed))
