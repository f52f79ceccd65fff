"""Envelope protection: what the autopilot does to keep the aircraft inside its flight envelope.

- **Airspeed range**: the airspeed command is kept within [V_min, V_max], V_min the 1-g stall speed
  of the gain schedule times `stall_margin`, V_max from M_MO less `mach_margin` (at the speed of
  sound the measurement implies, true_airspeed / mach).
- **Riding the protection minimum**: while the setpoint is below V_min the command is V_min, which
  moves with the altitude; its rate dV_min/dt (`min_airspeed_rate`: the stall table's slope in
  altitude times the measured climb rate) is fed forward into the acceleration command, so that
  the speed follows V_min instead of lagging it by dV_min/dt / K_V.
- **Underspeed**: below V_min a descent takes no thrust away (the energy rate command counts no
  negative path), and speed priority may give away all of the path (the path floor is lifted),
  except under the altitude protection; the control priority protects the speed (`priority.py`).
- **Overspeed**: above V_max at idle, the control priority protects the speed (`priority.py`).
- **Altitude floor**: the altitude command is at least `min_altitude`. Once the aircraft descends
  more steeply than gamma_c and its altitude, less the height that excess descent will still cost
  (`floor_anticipation` x V (gamma_c - gamma)), is within `floor_band` of the floor, the altitude
  protection engages; it latches until the aircraft climbs FLOOR_RELEASE above the higher of the
  band and the altitude where it engaged (`floor_protection`). Under it the altitude error below
  h_c is corrected at FLOOR_RECOVERY (`protected_path`) and the elevator holds the path (the
  ALTITUDE_PROTECTION priority, `priority.py`).

"Envelope" here is the flight envelope the autopilot protects, not the plant's valid domain.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from .schedule import GainSchedule
from .signals import Limits, Measurement, Setpoint
from .tecs_core import clamp

FLOOR_RELEASE = 10.0  # the altitude protection ends this far above its band or where it engaged [m]
FLOOR_RECOVERY = 0.2  # altitude error to vertical speed below h_c under the protection (K_h: 0.03) [1/s]
# half the altitude span of the stall table's slope (a central difference: the exact slope inside a
# 1 km cell, blended over 2 x 100 m across a node, where the bilinear table has a kink) [m]
STALL_SLOPE_SPAN = 100.0
# NamedTuples built every step: tuple.__new__ spares them their keyword-handling constructor (half the cost)
_new = tuple.__new__


class Envelope(NamedTuple):
    """The protected envelope at one step and the setpoints within it (a NamedTuple: one per step)."""

    min_airspeed: float  # V_min [m/s]
    max_airspeed: float  # V_max, at least V_min [m/s]
    airspeed_command: float  # V_c: the airspeed setpoint within [V_min, V_max] [m/s]
    altitude_command: float  # h_c: the altitude setpoint, at least min_altitude [m]
    underspeed: bool  # true airspeed below V_min
    overspeed: bool  # true airspeed above V_max
    airspeed_command_rate: float  # dV_c/dt fed forward: dV_min/dt while V_c is V_min, else 0 [m/s2]


def speed_limits(
    schedule: GainSchedule, limits: Limits, altitude: float, mass: float, true_airspeed: float, mach: float
) -> tuple[float, float]:
    """Protected airspeed range (V_min, V_max) [m/s], V_max at least V_min.

    Parameters
    ----------
    schedule : GainSchedule
        The aircraft's stall speeds.
    limits : Limits
        `stall_margin`, `max_operating_mach` and `mach_margin`.
    altitude : float
        Altitude [m].
    mass : float
        Mass [kg].
    true_airspeed : float
        True airspeed [m/s].
    mach : float
        Mach number [1] (with the airspeed: the speed of sound).
    """
    v_min = limits.stall_margin * schedule.stall_speed(altitude, mass)
    v_max = (limits.max_operating_mach - limits.mach_margin) * true_airspeed / mach
    return v_min, max(v_min, v_max)


def min_airspeed_rate(schedule: GainSchedule, limits: Limits, altitude: float, mass: float, climb_rate: float) -> float:
    """The rate of the protection minimum dV_min/dt [m/s2] in a climb or descent.

    dV_min/dt = stall_margin dV_s/dh dh/dt, the slope of the stall table in altitude by a central
    difference over 2 STALL_SLOPE_SPAN. The mass term (fuel burn lowers V_s by about 1e-4 of it a
    minute) is left out: the mass rate is not measured.

    Parameters
    ----------
    schedule : GainSchedule
        The aircraft's stall speeds.
    limits : Limits
        `stall_margin`.
    altitude : float
        Altitude [m].
    mass : float
        Mass [kg].
    climb_rate : float
        Measured climb rate V sin(gamma) [m/s].
    """
    span = STALL_SLOPE_SPAN
    rise = schedule.stall_speed(altitude + span, mass) - schedule.stall_speed(altitude - span, mass)
    return limits.stall_margin * rise / (2.0 * span) * climb_rate


def floor_protection(
    engaged_at: float | None,
    altitude: float,
    limits: Limits,
    gamma: float,
    gamma_c: float,
    speed: float,
) -> float | None:
    """The altitude at which the altitude protection engaged [m], or None while it is not engaged.

    It engages when the aircraft descends more steeply than gamma_c (and than level flight) and
    its altitude, less the height the excess descent costs before the protection has taken it out
    (`floor_anticipation` x V (gamma_c - gamma), the excess decaying as a first-order lag), is
    below the band's top, min_altitude + floor_band.

    Parameters
    ----------
    engaged_at : float or None
        The step before's value.
    altitude : float
        Altitude [m].
    limits : Limits
        `min_altitude`, `floor_band` and `floor_anticipation`.
    gamma, gamma_c : float
        Flight path angle and its command [rad].
    speed : float
        True airspeed [m/s].
    """
    top = limits.min_altitude + limits.floor_band
    if engaged_at is not None:
        return engaged_at if altitude <= max(top, engaged_at) + FLOOR_RELEASE else None
    if gamma < min(gamma_c, 0.0) and altitude - limits.floor_anticipation * speed * (gamma_c - gamma) < top:
        return altitude
    return None


def protected_path(gamma_c: float, altitude_command: float, altitude: float, speed: float, max_path: float) -> float:
    """The flight path angle command under the altitude protection [rad]: below the altitude
    command, the altitude error is corrected at FLOOR_RECOVERY [1/s] instead of K_h.

    Parameters
    ----------
    gamma_c : float
        The outer loop's flight path angle command [rad].
    altitude_command, altitude : float
        h_c (at least the floor) and h [m].
    speed : float
        The larger of the airspeed command and the airspeed [m/s].
    max_path : float
        Limit of the flight path angle command [rad].
    """
    return max(gamma_c, min(FLOOR_RECOVERY * (altitude_command - altitude) / speed, max_path))


def energy_rate_command(acceleration_command: float, gamma_c: float, envelope: Envelope) -> float:
    """The total energy rate command (V_dot/g)_c + gamma_c [1]; below V_min a descent takes no
    thrust away (its gamma_c [rad] counts as level flight)."""
    if envelope.underspeed:
        return acceleration_command + max(gamma_c, 0.0)
    return acceleration_command + gamma_c


class EnvelopeProtection:
    """The envelope protection of one autopilot, with the altitude protection's latch (`floor`).

    Parameters
    ----------
    schedule : GainSchedule
        The aircraft's stall speeds.
    limits : Limits
        The envelope's limits.
    """

    def __init__(self, schedule: GainSchedule, limits: Limits):
        self.schedule, self.limits = schedule, limits
        self.floor_engaged_at: float | None = None  # where the altitude protection engaged [m]

    def envelope(self, setpoint: Setpoint, m: Measurement) -> Envelope:
        """The protected envelope at a measurement, and the setpoints (altitude [m], true
        airspeed [m/s]) within it."""
        v_min, v_max = speed_limits(self.schedule, self.limits, m.altitude, m.mass, m.true_airspeed, m.mach)
        speed = m.true_airspeed
        v_c = clamp(setpoint.airspeed, v_min, v_max)
        rate = 0.0
        if setpoint.airspeed < v_min:  # the command is V_min: it rides the protection minimum
            climb_rate = speed * math.sin(m.flight_path_angle)
            rate = min_airspeed_rate(self.schedule, self.limits, m.altitude, m.mass, climb_rate)
        altitude = max(setpoint.altitude, self.limits.min_altitude)
        return _new(Envelope, (v_min, v_max, v_c, altitude, speed < v_min, speed > v_max, rate))

    def protect_path(self, gamma_c: float, envelope: Envelope, m: Measurement) -> tuple[float, bool, float]:
        """The altitude protection of the outer loop's flight path angle command `gamma_c` [rad]:
        (gamma_c as protected [rad], whether the protection is engaged, the path floor [rad]: the
        lowest flight path angle speed priority may give away to, -inf below V_min unless
        protected)."""
        lim = self.limits
        self.floor_engaged_at = floor_protection(
            self.floor_engaged_at, m.altitude, lim, m.flight_path_angle, gamma_c, m.true_airspeed
        )
        protected = self.floor_engaged_at is not None
        if protected:
            speed = max(envelope.airspeed_command, m.true_airspeed)
            gamma_c = protected_path(gamma_c, envelope.altitude_command, m.altitude, speed, lim.max_flight_path_angle)
        # the path speed priority may give away: below V_min all of it, except near the ground
        lifted = envelope.underspeed and not protected
        return gamma_c, protected, -math.inf if lifted else min(gamma_c, 0.0)
