"""What goes in and out of the autopilot: setpoints, sensor measurements, gains, limits, commands.

All SI, angles in radians. The autopilot sees only what sensors and an FMS would give; it knows
nothing of the plant's model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from .numerics import out_of_range

G0 = 9.80665  # standard gravity [m/s2]

NORMAL, SPEED_ON_ELEVATOR, PATH_ON_ELEVATOR, ALTITUDE_PROTECTION = 0, 1, 2, 3  # control priority modes


class Setpoint(NamedTuple):
    """Altitude and airspeed setpoints (NamedTuples: built every step)."""

    altitude: float  # [m]
    airspeed: float  # true airspeed [m/s]


class Measurement(NamedTuple):
    """What the autopilot measures, one sample (SI, radians; the units are beside each field).

    The fields, in this order, are the autopilot FMU's measured inputs.
    """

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

    def problem(self, ranges: dict | None = None) -> str:
        """Why this measurement cannot be flown on ("" if it can): a signal not finite or outside
        its physical range (the autopilot's engagement needs every signal). `ranges`: the
        physical ranges of the airframe (default `PHYSICAL_RANGES`)."""
        for name, value in zip(self._fields, self):
            reason = range_problem(name, value, ranges)
            if reason:
                return f"{name} = {value} {reason}"
        return ""


# What no sensor of a flying Citation can read (a wider range than the aircraft's envelope; SI).
# A value outside is a fault of that signal. An aircraft profile may replace any of them (mass and
# thrust are the airframe's; the Citation's profile states these). The true airspeed's 10 m/s, mach > 0, mass > 0 and
# max_thrust > 0 also tell fmpy's zeros before the first step from a measurement.
PHYSICAL_RANGES: dict[str, tuple[float, float]] = {
    "altitude": (-1000.0, 25000.0),  # [m]: below the Dead Sea shore, above any business jet's ceiling
    "true_airspeed": (10.0, 350.0),  # [m/s]: Mach 1 at sea level is 340 m/s
    "flight_path_angle": (-math.pi / 2.0, math.pi / 2.0),  # [rad]
    "airspeed_rate": (-30.0, 30.0),  # [m/s2]: 3 g
    "pitch_angle": (-math.pi / 2.0, math.pi / 2.0),  # [rad]
    "pitch_rate": (-1.0, 1.0),  # [rad/s]: 57 deg/s
    "mach": (1e-3, 1.5),  # [1]
    "mass": (1.0, 1e5),  # [kg]
    "thrust": (-1e3, 1e6),  # [N]: windmilling drag to beyond any business jet's engines
    "max_thrust": (1.0, 1e6),  # [N]
    "elevator": (-math.pi / 2.0, math.pi / 2.0),  # [rad]
    "throttle": (-0.1, 1.1),  # [1]
}


def range_problem(name: str, value: float, ranges: dict | None = None) -> str:
    """The empty string if the value can be a reading of the signal, else why not (`ranges`:
    name -> (low, high), default `PHYSICAL_RANGES`; `numerics.out_of_range`)."""
    return out_of_range(value, *(ranges or PHYSICAL_RANGES)[name], kind="physical range")


# sensor_fault bit k is the k-th measured signal, in the order of Measurement's fields:
# 1 altitude, 2 true_airspeed, 4 flight_path_angle, 8 airspeed_rate, 16 pitch_angle, 32 pitch_rate,
# 64 mach, 128 mass, 256 thrust, 512 max_thrust, 1024 elevator, 2048 throttle.
FAULT_BIT: dict[str, int] = {name: 1 << k for k, name in enumerate(Measurement._fields)}


def fault_names(mask: int) -> list[str]:
    """The measured signals whose bits are set in a sensor_fault mask."""
    return [name for name, bit in FAULT_BIT.items() if mask & bit]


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

    min_altitude: float = 30.0  # floor of the altitude setpoint, protected (priority.py) [m]
    floor_band: float = 50.0  # height above min_altitude where the path wins once it is given away [m]
    # the altitude protection engages this much earlier per m/s of descent beyond gamma_c: the height
    # the paper's law loses beyond gamma_c after it engages, over V (gamma_c - gamma) then, is 7.0 s
    # and 6.8 s (hostile flights 203 and 218 of seed 1; the faster law 2.4-2.5 s) [s]
    floor_anticipation: float = 7.0
    max_flight_path_angle: float = 0.15  # |gamma_c| [rad]
    max_acceleration: float = 1.0  # |dV/dt command| [m/s2]
    min_pitch: float = math.radians(-15.0)  # pitch command [rad]
    max_pitch: float = math.radians(20.0)  # [rad]
    elevator_min: float = math.radians(-20.0)  # elevator command travel [rad]
    elevator_max: float = math.radians(15.0)  # [rad]
    stall_margin: float = 1.3  # V_min = margin x 1-g stall speed [1]
    max_operating_mach: float = 0.72  # M_MO [1]
    mach_margin: float = 0.02  # V_max = (M_MO - margin) x speed of sound [1]


@dataclass(frozen=True)
class SensorLimits:
    """Sensor fault detection (monitor.py): how far a measurement may disagree with the physics
    and with the signals it is redundant with before it is declared faulted. SI.

    The rate bounds are what the aircraft can do, not what this autopilot does (which is 20 to
    40 times less in the paper's scenarios). The tolerances are where an undetected error stops
    being harmless: a 2 m altitude error moves gamma_c by K_h 2 m / V = 0.0004 rad.
    """

    # a faulted signal is used again once it has been valid this long [s]
    confirmation_time: float = 2.0
    # a bit-identical signal is frozen once it has not changed this long while its redundant
    # signal says it moved by more than the tolerance (a sensor updating at 2 Hz or faster is not) [s]
    freeze_time: float = 0.5
    # the disagreement of a signal with its integrated rate is forgotten over this time [s]; a rate
    # offset above tolerance / disagreement_time is detected (0.4 m/s of climb rate, 0.06 m/s2, 0.002 rad/s)
    disagreement_time: float = 5.0
    # altitude against its integral of V sin(gamma), per step and over disagreement_time [m]
    altitude_tolerance: float = 2.0
    # true airspeed against its integral of airspeed_rate [m/s]: 0.1 % of the cruise speed
    airspeed_tolerance: float = 0.3
    # pitch angle against its integral of pitch_rate; the elevator's resolution [rad]
    pitch_tolerance: float = 0.01
    # |d gamma/dt| = g |n - cos(gamma)| / V <= 2.5 g / 50 m/s: limit load factor 2.5 (FAR 25) at
    # the lowest airspeed of the gain schedule [rad/s]
    max_path_rate: float = 0.5
    # |d2V/dt2|: thrust from idle to full in 1 s (4.4 m/s3 at 22 kN, 5000 kg), gravity along a
    # path turning at max_path_rate (4.9 m/s3), drag changing with the angle of attack; twice their sum [m/s3]
    max_airspeed_jerk: float = 20.0
    # |dq/dt|: the pitch rate of the limit load at 50 m/s (0.5 rad/s) reached in a quarter second [rad/s2]
    max_pitch_acceleration: float = 2.0
    # |d elevator/dt|: beyond any servo's rate (the Citation's: 0.35 rad/s) [rad/s]
    max_elevator_rate: float = 1.0
    # |d throttle/dt| and |d thrust/dt| / max_thrust: idle to full thrust in no less than 1 s [1/s]
    max_spool_rate: float = 1.0
    # thrust against throttle x max_thrust (the contract defines throttle = thrust / max_thrust),
    # and the largest step of max_thrust, as a share of max_thrust [1]
    thrust_tolerance: float = 0.02
    # the speed of sound true_airspeed / mach per step [m/s]: a Mach error of 0.0017 at Mach 0.54
    sound_speed_tolerance: float = 1.0
    # the largest step of the measured mass [kg] (fuel burns at 0.34 kg/s at most here)
    mass_tolerance: float = 10.0


class Commands(NamedTuple):
    """The autopilot's two commands (a NamedTuple: one per step)."""

    elevator: float  # elevator command [rad]
    throttle: float  # throttle command [1]


class Guidance(NamedTuple):
    """What the outer loop asks of the TECS core, after the envelope protection."""

    flight_path_angle: float  # gamma_c [rad]
    acceleration: float  # (dV/dt / g)_c [1]
    energy_rate: float  # the thrust channel's command, (dV/dt / g)_c + gamma_c as protected [1]
    path_floor: float  # the lowest flight path angle speed priority may give away to [rad] (-inf: none)
    altitude_protection: bool  # the altitude protection is engaged (envelope.py)


class CoreOutput(NamedTuple):
    """What the outer loop and the TECS core give the inner loops, with the errors behind it; kept
    as it is while the core is held."""

    flight_path_angle: float  # gamma_c [rad]
    acceleration: float  # (dV/dt / g)_c [1]
    pitch: float  # theta_c [rad]
    thrust: float  # T_c [N]
    airspeed: float  # airspeed command after envelope protection [m/s]
    energy_rate_error: float  # E_dot - E_dot_c [1]
    distribution_rate_error: float  # L_dot - L_dot_c [1]


class Diagnostics(NamedTuple):
    """Why the commands are what they are: the core's output and the autopilot's state."""

    flight_path_angle: float  # gamma_c [rad]
    acceleration: float  # (dV/dt / g)_c [1]
    pitch: float  # theta_c [rad]
    thrust: float  # T_c [N]
    airspeed: float  # airspeed command after envelope protection [m/s]
    energy_rate_error: float  # E_dot - E_dot_c [1]
    distribution_rate_error: float  # L_dot - L_dot_c [1]
    priority: int  # NORMAL, SPEED_ON_ELEVATOR, PATH_ON_ELEVATOR or ALTITUDE_PROTECTION
    thrust_limited: bool  # the thrust integrator is at its upper or lower clamp
    holding: bool  # the TECS core is held (no valid measurement yet, or a sensor fault it needs)
    sensor_fault: int  # bitmask of the faulted measured signals (FAULT_BIT)


# The FMU's outputs, in the order of the Commands fields and then the Diagnostics fields.
OUTPUTS = (
    "elevator_command",
    "throttle_command",
    "flight_path_angle_command",
    "acceleration_command",
    "pitch_command",
    "thrust_command",
    "airspeed_command",
    "energy_rate_error",
    "distribution_rate_error",
    "control_priority",
    "thrust_limited",
    "holding",
    "sensor_fault",
)
assert len(OUTPUTS) == len(Commands._fields) + len(Diagnostics._fields)
assert Diagnostics._fields[: len(CoreOutput._fields)] == CoreOutput._fields
