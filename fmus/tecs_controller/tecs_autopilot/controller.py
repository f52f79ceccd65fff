"""The TECS autopilot: outer loop, TECS core, control priority, envelope protection and the
scheduled inner loops, composed. `Autopilot.update(dt, setpoint, measurement) -> Commands`.
"""

from __future__ import annotations

import math

from .inner_loops import PitchLoop, ThrottleLoop
from .priority import pitch_channel_signals, select_mode
from .schedule import GainSchedule
from .signals import G0, NORMAL, Commands, Limits, Measurement, Setpoint, TecsGains
from .tecs_core import EnergyChannel, clamp, outer_loop


class Autopilot:
    """TECS pilot model. Engages bumpless on its first valid measurement and holds its commands
    until then (and whenever a measurement is not valid).

    Parameters
    ----------
    schedule : GainSchedule
        Inner-loop gains and stall speeds of the aircraft.
    gains : TecsGains
        Outer-loop and core gains.
    limits : Limits
        Command and envelope limits.
    hold : tuple
        Elevator [rad] and throttle [1] commands held before the first valid measurement.
    """

    def __init__(self, schedule: GainSchedule, gains: TecsGains, limits: Limits, hold: tuple = (0.0, 0.0)):
        self.schedule, self.gains, self.limits = schedule, gains, limits
        self.thrust_channel = EnergyChannel()
        self.pitch_channel = EnergyChannel()
        self.throttle_loop = ThrottleLoop()
        self.pitch_loop = PitchLoop()
        self.engaged = False
        self.mode = NORMAL
        self.pitch_base = 0.0  # pitch angle at engagement [rad]
        self.last: Commands = Commands(hold[0], hold[1], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, NORMAL, False, True)

    def speed_limits(self, m: Measurement) -> tuple[float, float]:
        """Protected airspeed range [m/s]: V_min from the stall speed with a margin, V_max from M_MO."""
        lim = self.limits
        v_min = lim.stall_margin * self.schedule.stall_speed(m.altitude, m.mass)
        v_max = (lim.max_operating_mach - lim.mach_margin) * m.true_airspeed / m.mach
        return v_min, max(v_min, v_max)

    def engage(self, m: Measurement) -> bool:
        """Engage on a measurement without stepping (at initialization): the commands become the
        measured elevator and throttle. False if the measurement is not valid."""
        if m.problem():
            return False
        self._engage(m)
        self.last = self.last._replace(
            elevator=m.elevator,
            throttle=m.throttle,
            flight_path_angle=m.flight_path_angle,
            acceleration=m.airspeed_rate / G0,
            pitch=m.pitch_angle,
            thrust=m.thrust,
            airspeed=m.true_airspeed,
            holding=False,
        )
        return True

    def _engage(self, m: Measurement) -> None:
        weight = m.mass * G0
        accel = m.airspeed_rate / G0
        self.thrust_channel.engage(m.thrust / weight, accel + m.flight_path_angle, self.gains.k_tp)
        self.pitch_base = m.pitch_angle
        self.pitch_channel.engage(0.0, m.flight_path_angle - accel, self.gains.k_ep)
        self.throttle_loop.engage(m.throttle)
        self.pitch_loop.engage(m.elevator)
        self.mode = NORMAL
        self.engaged = True

    def update(self, dt: float, setpoint: Setpoint, m: Measurement) -> Commands:
        """One control step of `dt` [s].

        Raises ValueError (and changes nothing) for a step size that is not finite and positive or a
        setpoint that is not finite. A measurement that cannot be flown on holds the commands.
        """
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f"communication step size = {dt} s: it must be finite and positive")
        for name, value in (("altitude_setpoint", setpoint.altitude), ("airspeed_setpoint", setpoint.airspeed)):
            if not math.isfinite(value):
                raise ValueError(f"{name} = {value} is not finite")
        if m.problem():
            self.last = _held(self.last)
            return self.last
        if not self.engaged:
            self._engage(m)
        k, lim = self.gains, self.limits
        weight = m.mass * G0
        gamma, accel = m.flight_path_angle, m.airspeed_rate / G0

        v_min, v_max = self.speed_limits(m)
        v_c = clamp(setpoint.airspeed, v_min, v_max)
        h_c = max(setpoint.altitude, lim.min_altitude)
        gamma_c, accel_c = outer_loop(h_c, v_c, m.altitude, m.true_airspeed, k, lim)
        gamma_floor = -math.inf if m.true_airspeed < v_min else min(gamma_c, 0.0)
        inner = self.schedule.at(m.true_airspeed, m.altitude)

        mode = select_mode(
            self.thrust_channel.at_upper,
            self.thrust_channel.at_lower,
            gamma_c,
            gamma,
            accel,
            k.k_ecp,
            m.true_airspeed < v_min,
            m.true_airspeed > v_max,
        )
        if mode != self.mode:
            _, old = pitch_channel_signals(self.mode, gamma_c, accel_c, gamma, accel, gamma_floor)
            _, new = pitch_channel_signals(mode, gamma_c, accel_c, gamma, accel, gamma_floor)
            self.pitch_channel.transfer(old, new, k.k_ep)
            self.mode = mode

        energy_c = accel_c + gamma_c
        if m.true_airspeed < v_min:  # below the protected speed no energy is taken away (README)
            energy_c = max(energy_c, accel + gamma)
        thrust_c = weight * self.thrust_channel.update(
            dt, energy_c, accel + gamma, k.k_tp, k.k_ti, 0.0, m.max_thrust / weight
        )
        command, feedback = pitch_channel_signals(mode, gamma_c, accel_c, gamma, accel, gamma_floor)
        scale = inner["pitch_gain"]
        u_lo, u_hi = (lim.min_pitch - self.pitch_base) / scale, (lim.max_pitch - self.pitch_base) / scale
        pitch_c = self.pitch_base + scale * self.pitch_channel.update(
            dt, command, feedback, k.k_ep, k.k_ei, min(u_lo, u_hi), max(u_lo, u_hi)
        )
        throttle = self.throttle_loop.update(dt, thrust_c, m.thrust, inner["throttle_kp"], inner["throttle_ki"])
        elevator = self.pitch_loop.update(
            dt,
            pitch_c,
            m.pitch_angle,
            m.pitch_rate,
            inner["pitch_kp"],
            inner["pitch_ki"],
            inner["pitch_kq"],
            (lim.elevator_min, lim.elevator_max),
        )
        self.last = Commands(
            elevator=elevator,
            throttle=throttle,
            flight_path_angle=gamma_c,
            acceleration=accel_c,
            pitch=pitch_c,
            thrust=thrust_c,
            airspeed=v_c,
            energy_rate_error=(accel + gamma) - (accel_c + gamma_c),
            distribution_rate_error=(accel - gamma) - (accel_c - gamma_c),
            priority=mode,
            thrust_limited=self.thrust_channel.at_upper or self.thrust_channel.at_lower,
            holding=False,
        )
        return self.last

    def get_state(self) -> dict:
        return {
            "engaged": self.engaged,
            "mode": self.mode,
            "pitch_base": self.pitch_base,
            "thrust_channel": self.thrust_channel.state(),
            "pitch_channel": self.pitch_channel.state(),
            "throttle_integral": self.throttle_loop.integral,
            "pitch_loop": [self.pitch_loop.base, self.pitch_loop.integral],
            "last": list(self.last),
        }

    def set_state(self, s: dict) -> None:
        self.engaged, self.mode, self.pitch_base = s["engaged"], s["mode"], s["pitch_base"]
        self.thrust_channel.restore(s["thrust_channel"])
        self.pitch_channel.restore(s["pitch_channel"])
        self.throttle_loop.integral = s["throttle_integral"]
        self.pitch_loop.base, self.pitch_loop.integral = s["pitch_loop"]
        self.last = Commands(*s["last"])


def _held(last: Commands) -> Commands:
    """The last commands, marked as held."""
    return last._replace(holding=True)
