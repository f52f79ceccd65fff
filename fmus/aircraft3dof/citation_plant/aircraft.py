"""The plant as a stepping object: trimmed start, input checks, envelope checks, state save/restore.

This is what the FMU wrapper drives. It raises `PlantError` subclasses for anything a master must
hear about (a refused step), and returns notes (clipped inputs) for the log.
"""

from __future__ import annotations

import math
from dataclasses import replace

from .atmosphere import density_and_sound_speed
from .data import CITATION_II, AircraftData
from .dynamics import Dynamics, FlightCondition
from .numerics import clipped, not_finite, not_positive
from .trim import trim

DEFAULT_ALTITUDE = 7000.0  # the paper's test point [m]
DEFAULT_MACH = 0.54  # the paper's test point [1]
DEFAULT_MASS = 6000.0  # mid mass between MZFW 5126 kg and MTOW 6713 kg [kg]
DEFAULT_AIRSPEED = DEFAULT_MACH * density_and_sound_speed(DEFAULT_ALTITUDE)[1]  # 168.6 m/s

# Commands beyond these are not a controller's saturation but a fault: the step is refused.
ELEVATOR_COMMAND_RANGE = (-math.pi / 2.0, math.pi / 2.0)  # [rad]
THROTTLE_COMMAND_RANGE = (-0.5, 1.5)  # [1]
THROTTLE_LIMITS = (0.0, 1.0)  # [1]
INITIAL_CONDITION = ("altitude", "true_airspeed", "mass", "flight_path_angle")  # checked finite, in this order
RUN_DOWN_END = 10.0  # a failed engine's thrust is gone after this many spool time constants (e^-10) [1]
# the plant's outputs, named as in the interface contract, in the order of `Aircraft.output_values`
OUTPUTS = (
    "altitude",
    "true_airspeed",
    "flight_path_angle",
    "airspeed_rate",
    "climb_rate",
    "pitch_angle",
    "pitch_rate",
    "angle_of_attack",
    "mach",
    "mass",
    "fuel_mass",
    "fuel_flow",
    "thrust",
    "max_thrust",
    "elevator",
    "throttle",
    "body_velocity_u",
    "body_velocity_w",
    "ground_distance",
)


def _within(accepted: tuple, limits: tuple) -> tuple:
    """The range of the commands that are accepted and within their limits: clipped to nothing."""
    return max(accepted[0], limits[0]), min(accepted[1], limits[1])


_THROTTLE_FREE = _within(THROTTLE_COMMAND_RANGE, THROTTLE_LIMITS)


class PlantError(Exception):
    """A step the plant refuses; the state is left as it was."""


class InputError(PlantError):
    """A non-finite or physically meaningless input or step size."""


class EnvelopeError(PlantError):
    """The step would take the aircraft out of the model's valid domain."""


class Aircraft:
    """Citation II longitudinal plant, trimmed at construction.

    Parameters
    ----------
    altitude : float
        Initial geopotential altitude [m].
    true_airspeed : float
        Initial true airspeed [m/s].
    mass : float
        Initial gross mass [kg].
    fuel_burn : bool
        Whether fuel is consumed (mass and Iyy then decrease).
    flight_path_angle : float
        Initial flight path angle [rad].
    data : AircraftData
        The aircraft.

    Raises
    ------
    TrimError
        If the initial condition cannot be trimmed.
    """

    def __init__(
        self,
        altitude: float = DEFAULT_ALTITUDE,
        true_airspeed: float = DEFAULT_AIRSPEED,
        mass: float = DEFAULT_MASS,
        fuel_burn: bool = False,
        flight_path_angle: float = 0.0,
        data: AircraftData = CITATION_II,
    ):
        initial = (altitude, true_airspeed, mass, flight_path_angle)
        given = ((name, value) for name, value in vars(data).items() if value is not None)  # None: optional, unset
        problem = not_finite(zip(INITIAL_CONDITION, initial), "initial ") or not_finite(given)
        if problem:
            raise InputError(problem)
        if data.engines_operating not in (1, 2):
            raise InputError(f"engines_operating = {data.engines_operating}: it must be 2 or 1")
        if not 0.0 <= altitude <= data.max_altitude:
            raise InputError(f"initial altitude = {altitude} m is outside [0, {data.max_altitude}] m")
        if not data.basic_empty_mass <= mass <= data.max_takeoff_mass:
            raise InputError(
                f"initial mass = {mass} kg is outside [{data.basic_empty_mass}, {data.max_takeoff_mass}] kg (BEW, MTOW)"
            )
        self.data = data
        # the elevator commands taken as they are: within the limits and the accepted range
        self._elevator_free = _within(ELEVATOR_COMMAND_RANGE, (data.elevator_min, data.elevator_max))
        self.trim_point = trim(data, altitude, true_airspeed, mass, flight_path_angle)
        self.zero_fuel_mass, _ = data.zero_fuel_and_fuel(mass)
        self.fuel_burn = fuel_burn
        self.since_failure: float | None = None  # time since an engine failed while it runs down [s]
        self.dynamics = Dynamics(data, self.zero_fuel_mass, fuel_burn)
        self.state = list(self.trim_point.state)
        self.elevator_command = self.trim_point.elevator
        self.throttle_command = self.trim_point.throttle
        self._clip_reported: set[str] = set()
        self._derivative, self.condition = self.dynamics.evaluate(
            self.state, self.elevator_command, self.throttle_command
        )

    def step(self, dt: float, elevator_command: float, throttle_command: float) -> list[str]:
        """Advance by `dt` [s] holding the commands; return notes for the log.

        Raises `InputError` or `EnvelopeError` and leaves the state unchanged if the step is
        refused.
        """
        if not (math.isfinite(dt) and dt > 0.0):
            raise InputError(not_positive("communication step size", dt, "s"))
        notes: list[str] = []
        # a command within its limits (and its accepted range) is taken as it is, as `clipped` takes it
        low, high = self._elevator_free
        if low <= elevator_command <= high:
            elevator = elevator_command
        else:
            elevator = self._checked(
                "elevator_command",
                elevator_command,
                ELEVATOR_COMMAND_RANGE,
                (self.data.elevator_min, self.data.elevator_max),
                notes,
            )
        low, high = _THROTTLE_FREE
        if low <= throttle_command <= high:
            throttle = throttle_command
        else:
            throttle = self._checked(
                "throttle_command", throttle_command, THROTTLE_COMMAND_RANGE, THROTTLE_LIMITS, notes
            )
        if self.since_failure is not None:  # a failed engine running down
            saved = self.data, self.dynamics, self.since_failure, self._derivative
            self._run_down(dt)
            try:
                self._derivative, _ = self.dynamics.evaluate(self.state, self.elevator_command, self.throttle_command)
                return self._advance(dt, elevator, throttle, notes)
            except PlantError:
                self.data, self.dynamics, self.since_failure, self._derivative = saved
                raise
        return self._advance(dt, elevator, throttle, notes)

    def _advance(self, dt: float, elevator: float, throttle: float, notes: list[str]) -> list[str]:
        """Integrate one step with the checked commands; the state is kept if the step is refused."""
        new_state = self.dynamics.step(self.state, dt, elevator, throttle, self._derivative)
        derivative, condition = self.dynamics.evaluate(new_state, elevator, throttle)
        self._check_envelope(new_state, condition)
        self.state = new_state
        self.elevator_command, self.throttle_command = elevator, throttle
        self._derivative, self.condition = derivative, condition
        return notes

    def fail_engine(self) -> list[str]:
        """One engine fails now: from here on the aircraft flies as with `engines_operating = 1`
        (half the maximum thrust, the dead engine's windmilling drag, the rudder trim drag), the
        failed engine running down with the spool lag (its share of thrust e^(-t / tau), the
        engine-out drag growing as 1 - that share; gone after RUN_DOWN_END time constants).
        Nothing happens if only one engine is running; return notes for the log."""
        if self.data.engines_operating == 1:
            return []
        self.since_failure = 0.0
        self._use_engines(1, 1.0)
        return ["one engine failed: it runs down; half the thrust, windmilling and rudder trim drag from here on"]

    def _run_down(self, dt: float) -> None:
        """The failed engine's share of thrust over the next step of dt [s], at its midpoint."""
        tau = self.data.engine_time_constant
        since = self.since_failure + dt
        share = math.exp(-(since - 0.5 * dt) / tau) if since < RUN_DOWN_END * tau else 0.0
        self._use_engines(1, share)
        self.since_failure = since if share > 0.0 else None

    def _use_engines(self, engines: int, failing_share: float = 0.0) -> None:
        """The data and the dynamics of `engines` operating (2 or 1) and a failing one's share."""
        self.data = replace(self.data, engines_operating=engines, failing_engine_share=failing_share)
        self.dynamics = Dynamics(self.data, self.zero_fuel_mass, self.fuel_burn)

    def _checked(self, name: str, value: float, accepted: tuple, limits: tuple, notes: list[str]) -> float:
        """The command clipped to its limits; InputError if it is not finite or far outside."""
        value, problem = clipped(name, value, accepted, limits, self._clip_reported, notes)
        if problem:
            raise InputError(problem)
        return value

    def _check_envelope(self, s: list[float], c: FlightCondition) -> None:
        d = self.data
        if not math.isfinite(sum(s)):
            raise EnvelopeError("the state became non-finite")
        problems = []
        if c.altitude < 0.0:
            problems.append(f"altitude {c.altitude:.1f} m is below sea level")
        if c.altitude > d.max_altitude:
            problems.append(f"altitude {c.altitude:.0f} m is above the model's {d.max_altitude:.0f} m")
        if c.true_airspeed < d.min_airspeed:
            problems.append(f"true airspeed {c.true_airspeed:.1f} m/s is below the model's {d.min_airspeed} m/s")
        if c.mach > d.max_mach:
            problems.append(f"Mach {c.mach:.3f} is above the model's {d.max_mach}")
        if not d.min_alpha <= c.angle_of_attack <= d.max_alpha:
            problems.append(
                f"angle of attack {math.degrees(c.angle_of_attack):.1f} deg is outside the model's "
                f"[{math.degrees(d.min_alpha):.0f}, {math.degrees(d.max_alpha):.0f}] deg"
            )
        if problems:
            raise EnvelopeError("step refused, leaving the valid domain: " + "; ".join(problems))

    def outputs(self) -> dict[str, float]:
        """The plant's outputs, named as in the interface contract (SI, radians)."""
        return dict(zip(OUTPUTS, self.output_values()))

    def output_values(self) -> tuple:
        """The plant's outputs in the order of `OUTPUTS` (what the FMU wrapper publishes every step)."""
        c = self.condition
        u, w, q, x, _z, theta, fuel, elevator, power = self.state
        return (
            c.altitude,
            c.true_airspeed,
            c.flight_path_angle,
            c.airspeed_rate,
            c.climb_rate,
            theta,
            q,
            c.angle_of_attack,
            c.mach,
            c.mass,
            fuel,
            c.fuel_flow,
            c.thrust,
            c.max_thrust,
            elevator,
            power,
            u,
            w,
            x,
        )

    def get_state(self) -> dict:
        """Everything that determines the future: a plain dict of floats, lists and strings."""
        return {
            "state": list(self.state),
            "elevator_command": self.elevator_command,
            "throttle_command": self.throttle_command,
            "clip_reported": sorted(self._clip_reported),
            "engines_operating": int(self.data.engines_operating),
            "failing_engine_share": self.data.failing_engine_share,
            "since_failure": self.since_failure,
        }

    def set_state(self, saved: dict) -> None:
        """Restore a state returned by `get_state`."""
        self.state = list(saved["state"])
        self.elevator_command = saved["elevator_command"]
        self.throttle_command = saved["throttle_command"]
        self._clip_reported = set(saved["clip_reported"])
        self._use_engines(saved["engines_operating"], saved["failing_engine_share"])
        self.since_failure = saved["since_failure"]
        self._derivative, self.condition = self.dynamics.evaluate(
            self.state, self.elevator_command, self.throttle_command
        )
