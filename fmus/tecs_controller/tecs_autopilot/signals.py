"""What goes in and out of the autopilot: setpoints, sensor measurements, gains, limits, commands.

All SI, angles in radians. The autopilot sees only what sensors and an FMS would give; it knows
nothing of the plant's model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

G0 = 9.80665  # standard gravity [m/s2]

NORMAL, SPEED_ON_ELEVATOR, PATH_ON_ELEVATOR = 0, 1, 2  # control priority modes


class Setpoint(NamedTuple):
    """Altitude and airspeed setpoints (NamedTuples: built every step)."""

    altitude: float  # [m]
    airspeed: float  # true airspeed [m/s]


class Measurement(NamedTuple):
    altitude: float  # [m]
    true_airspeed: float  # [m/s]
    flight_path_angle: float  # [rad]
    airspeed_rate: float  # dV/dt [m/s2]
    pitch_angle: float  # [rad]
    pitch_rate: float  # [rad/s]
    mach: float  # [1]
    mass: float  # gross mass, from the fuel computer [kg]
    thrust: float  # engine thrust estimate [N]
    max_thrust: float  # thrust available at full throttle [N]
    elevator: float  # elevator position [rad]
    throttle: float  # engine power setting [1]

    def problem(self) -> str:
        """Why this measurement cannot be flown on ("" if it can): non-finite or physically void."""
        if not math.isfinite(sum(self)):
            for name, value in zip(self._fields, self):
                if not math.isfinite(value):
                    return f"{name} = {value} is not finite"
            return "the measurement overflows"
        if self.true_airspeed < 10.0 or self.mach <= 0.0 or self.mass <= 0.0 or self.max_thrust <= 0.0:
            return (
                f"no valid measurement yet (true_airspeed = {self.true_airspeed}, mach = {self.mach}, "
                f"mass = {self.mass}, max_thrust = {self.max_thrust})"
            )
        return ""


@dataclass(frozen=True)
class TecsGains:
    """The aircraft-independent gains of the outer loop and the TECS core (paper, Fig. 4)."""

    k_tp: float = -0.65  # thrust channel, proportional on the energy rate feedback [1]
    k_ti: float = 0.20286  # thrust channel, integral on the energy rate error [1/s]
    k_ep: float = -0.65  # pitch channel, proportional on the distribution rate feedback [rad]
    k_ei: float = 0.20286  # pitch channel, integral on the distribution rate error [rad/s]
    k_h: float = 0.03  # altitude error to vertical speed command [1/s]
    k_v: float = 0.03  # airspeed error to acceleration command [1/s]
    k_ecp: float = 1.0  # share of the available energy rate the path may take at a thrust limit [1]


@dataclass(frozen=True)
class Limits:
    """What the commands are limited to."""

    min_altitude: float = 30.0  # floor of the altitude setpoint [m]
    max_flight_path_angle: float = 0.15  # |gamma_c| [rad]
    max_acceleration: float = 1.0  # |dV/dt command| [m/s2]
    min_pitch: float = math.radians(-15.0)  # pitch command [rad]
    max_pitch: float = math.radians(20.0)  # [rad]
    elevator_min: float = math.radians(-20.0)  # elevator command travel [rad]
    elevator_max: float = math.radians(15.0)  # [rad]
    stall_margin: float = 1.3  # V_min = margin x 1-g stall speed [1]
    max_operating_mach: float = 0.72  # M_MO [1]
    mach_margin: float = 0.02  # V_max = (M_MO - margin) x speed of sound [1]


class Commands(NamedTuple):
    """The autopilot's commands and the diagnostics behind them (a NamedTuple: one per step)."""

    elevator: float  # elevator command [rad]
    throttle: float  # throttle command [1]
    flight_path_angle: float  # gamma_c [rad]
    acceleration: float  # (dV/dt / g)_c [1]
    pitch: float  # theta_c [rad]
    thrust: float  # T_c [N]
    airspeed: float  # airspeed command after envelope protection [m/s]
    energy_rate_error: float  # E_dot - E_dot_c [1]
    distribution_rate_error: float  # L_dot - L_dot_c [1]
    priority: int  # NORMAL, SPEED_ON_ELEVATOR or PATH_ON_ELEVATOR
    thrust_limited: bool  # the thrust integrator is at its upper or lower clamp
    holding: bool  # no valid measurement: the commands are held
