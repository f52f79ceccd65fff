"""Point performance of the plant: stall speed, steady climb at full throttle, best rate of climb,
ceiling.

The climb figures come from steady-flight trims of the nonlinear model (`trim.trim` with the
throttle fixed and the flight path angle solved for), not from a separate point-mass model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .aerodynamics import max_lift
from .atmosphere import G0, density_and_sound_speed
from .data import AircraftData
from .trim import TrimError, trim

SERVICE_CEILING_CLIMB_RATE = 100.0 * 0.3048 / 60.0  # 100 ft/min [m/s]
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class ClimbPoint:
    """The best steady climb at full throttle at one altitude and mass."""

    altitude: float  # [m]
    mass: float  # [kg]
    true_airspeed: float  # best-rate-of-climb speed [m/s]
    climb_rate: float  # [m/s]


def stall_speed(data: AircraftData, altitude: float, mass: float) -> float:
    """1-g stall speed [m/s]: V_s = sqrt(2 m g / (rho S CL_max(M))), CL_max falling with Mach."""
    rho, sound_speed = density_and_sound_speed(altitude)
    v = 50.0
    for _ in range(30):
        _, cl_max = max_lift(data, v / sound_speed)
        v_new = math.sqrt(2.0 * mass * G0 / (rho * data.wing_area * cl_max))
        if abs(v_new - v) < 1e-9:
            break
        v = v_new
    return v_new


def climb_rate(data: AircraftData, altitude: float, true_airspeed: float, mass: float, throttle: float = 1.0) -> float:
    """Steady rate of climb [m/s] at a throttle setting; -inf where no steady flight exists."""
    try:
        point = trim(data, altitude, true_airspeed, mass, throttle=throttle)
    except TrimError:
        return -math.inf
    return true_airspeed * math.sin(point.flight_path_angle)


def best_climb(data: AircraftData, altitude: float, mass: float, stall_margin: float = 1.2) -> ClimbPoint:
    """Best rate of climb at full throttle, over speeds from `stall_margin` x V_s to M_MO.

    Golden-section search on the speed (the climb rate is unimodal in it).
    """
    _, sound_speed = density_and_sound_speed(altitude)
    lo = stall_margin * stall_speed(data, altitude, mass)
    hi = data.max_operating_mach * sound_speed
    for _ in range(40):
        v1 = hi - _GOLDEN * (hi - lo)
        v2 = lo + _GOLDEN * (hi - lo)
        if climb_rate(data, altitude, v1, mass) < climb_rate(data, altitude, v2, mass):
            lo = v1
        else:
            hi = v2
    v = 0.5 * (lo + hi)
    return ClimbPoint(altitude, mass, v, climb_rate(data, altitude, v, mass))


def service_ceiling(data: AircraftData, mass: float, high: float = 16000.0) -> float:
    """Altitude [m] where the best rate of climb falls to 100 ft/min (bisection)."""
    lo, hi = 0.0, high
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if best_climb(data, mid, mass).climb_rate > SERVICE_CEILING_CLIMB_RATE:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
