"""The TECS autopilot: outer loop, TECS core, control priority, envelope protection and the
scheduled inner loops, composed. `Autopilot.update(dt, setpoint, measurement) -> Commands`.

Sensor faults (monitor.py): every measured signal is checked each step. A faulted signal that has
an estimate (altitude, airspeed, pitch angle, Mach, thrust, mass, max_thrust) is replaced by it and
the law flies on. A loop whose own feedback is lost holds its output and the loops after it fly
on the held value:

- flight_path_angle or airspeed_rate lost: the TECS core (gamma_c, (V_dot/g)_c, theta_c, T_c) is
  held; the pitch loop holds the pitch attitude theta_c and the throttle loop the thrust T_c;
- pitch angle and pitch rate both lost: the elevator command is held, and the core;
- thrust and throttle both lost: the throttle command is held, and the core.

A held loop resumes once its signals are valid again (after the monitor's confirmation time),
bumpless: its integrator is set so that its output continues from the held value, and so are the
inner loops after it. An inner loop whose feedback switches between the measurement and its
estimate (pitch angle, pitch rate, thrust, max_thrust) is re-anchored the same way, so that its
command does not step.
"""

from __future__ import annotations

import math

from .fast_law import CompensatorPrefilter
from .inner_loops import PitchLoop, ThrottleLoop
from .monitor import SensorMonitor
from .priority import floor_protection, pitch_channel_signals, protected_path, select_mode
from .schedule import GainSchedule
from .signals import (
    ALTITUDE_PROTECTION,
    FAULT_BIT,
    G0,
    NORMAL,
    Commands,
    Limits,
    Measurement,
    SensorLimits,
    Setpoint,
    TecsGains,
)
from .tecs_core import EnergyChannel, clamp, outer_loop

# the estimated signals that switch an inner loop's feedback (max_thrust: the thrust command's clamp)
_PITCH_FEEDBACK = FAULT_BIT["pitch_angle"] | FAULT_BIT["pitch_rate"]
_THRUST_FEEDBACK = FAULT_BIT["thrust"] | FAULT_BIT["max_thrust"]
_ESTIMATED_INNER = _PITCH_FEEDBACK | _THRUST_FEEDBACK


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
    sensor_limits : SensorLimits
        Bounds of the sensor fault detection.
    physical_ranges : dict, optional
        Physical range (low, high) of each measured signal, SI (default `signals.PHYSICAL_RANGES`;
        an aircraft profile's, `AircraftProfile.physical_ranges`).
    law : CompensatorPrefilter, optional
        The compensator-prefilter law: its outer loop replaces the paper's, and its core gains the
        paper's in NORMAL (the priority modes and protections fly `gains`, with which they were
        designed); None: the paper's law.
    """

    def __init__(
        self,
        schedule: GainSchedule,
        gains: TecsGains,
        limits: Limits,
        hold: tuple = (0.0, 0.0),
        sensor_limits: SensorLimits | None = None,
        physical_ranges: dict | None = None,
        law: CompensatorPrefilter | None = None,
    ):
        self.schedule, self.limits = schedule, limits
        self.law = law  # None: the paper's outer loop; else the compensator-prefilter law (fast_law.py)
        self.gains = gains if law is None else law.gains.core(gains)  # the core's in NORMAL
        self.priority_gains = gains if law is None else law.gains.protection(gains)  # the core's in ALTITUDE_PROTECTION
        self.monitor = SensorMonitor(sensor_limits or SensorLimits(), physical_ranges)
        self.held = [False, False, False]  # the core, the pitch loop, the throttle loop; True: resume bumpless
        self.sources = 0  # which of the signals in _ESTIMATED_INNER are flown on estimates
        self.spacing = None  # time from the previous measurement to the next one [s]; None: same instant
        self.thrust_channel = EnergyChannel()
        self.pitch_channel = EnergyChannel()
        self.throttle_loop = ThrottleLoop()
        self.pitch_loop = PitchLoop()
        self.engaged = False
        self.mode = NORMAL
        self.protect_floor = False  # the altitude protection is engaged (priority.py)
        self.pitch_base = 0.0  # pitch angle at engagement [rad]
        self.last: Commands = Commands(hold[0], hold[1], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, NORMAL, False, True, 0)

    def speed_limits(self, m: Measurement) -> tuple[float, float]:
        """Protected airspeed range [m/s]: V_min from the stall speed with a margin, V_max from M_MO."""
        lim = self.limits
        v_min = lim.stall_margin * self.schedule.stall_speed(m.altitude, m.mass)
        v_max = (lim.max_operating_mach - lim.mach_margin) * m.true_airspeed / m.mach
        return v_min, max(v_min, v_max)

    def engage(self, m: Measurement) -> bool:
        """Engage on a measurement without stepping (at initialization): the commands become the
        measured elevator and throttle. False if the measurement is not valid."""
        if m.problem(self.monitor.ranges):
            self.last = self.last._replace(sensor_fault=self.monitor.invalid(m))
            return False
        self._engage(m)
        self.spacing = None  # the first step's measurement is taken at this same instant
        self.last = self.last._replace(
            elevator=m.elevator,
            throttle=m.throttle,
            flight_path_angle=m.flight_path_angle,
            acceleration=m.airspeed_rate / G0,
            pitch=m.pitch_angle,
            thrust=m.thrust,
            airspeed=m.true_airspeed,
            holding=False,
            sensor_fault=0,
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
        self._start_law(m)
        self.mode = NORMAL
        self.protect_floor = False
        self.engaged = True
        self.held = [False, False, False]
        self.sources = 0
        self.monitor.start(m)

    def core_gains(self, mode: int) -> TecsGains:
        """The TECS core's gains in a control priority mode."""
        return self.priority_gains if mode == ALTITUDE_PROTECTION else self.gains

    def _start_law(self, m: Measurement) -> None:
        """The compensator-prefilter law's references start at the aircraft's state."""
        if self.law is not None:
            climb_rate = m.true_airspeed * math.sin(m.flight_path_angle)
            self.law.start(m.altitude, m.true_airspeed, climb_rate, m.airspeed_rate)

    def update(self, dt: float, setpoint: Setpoint, m: Measurement) -> Commands:
        """One control step of `dt` [s].

        Raises ValueError (and changes nothing) for a step size that is not finite and positive or a
        setpoint that is not finite. Before the first valid measurement the commands are held; after
        it, sensor faults are handled as the module says.
        """
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f"communication step size = {dt} s: it must be finite and positive")
        for name, value in (("altitude_setpoint", setpoint.altitude), ("airspeed_setpoint", setpoint.airspeed)):
            if not math.isfinite(value):
                raise ValueError(f"{name} = {value} is not finite")
        if not self.engaged:
            if m.problem(self.monitor.ranges):
                self.last = self.last._replace(holding=True, sensor_fault=self.monitor.invalid(m))
                return self.last
            self._engage(m)
        elif self.spacing is None and not m.problem(self.monitor.ranges):
            self.monitor.start(m)  # taken at the engagement's instant: the reference again
        else:
            self.monitor.update(self.spacing or dt, m)
        self.spacing = dt
        mon = self.monitor
        m = mon.used
        k, lim, last = self.core_gains(self.mode), self.limits, self.last
        inner = self.schedule.at(m.true_airspeed, m.altitude)
        held = self.held
        sources = mon.faults & _ESTIMATED_INNER
        if sources != self.sources:  # an inner loop's feedback switches between measured and estimated:
            held[1] = held[1] or bool((sources ^ self.sources) & _PITCH_FEEDBACK)  # re-anchor it
            held[2] = held[2] or bool((sources ^ self.sources) & _THRUST_FEEDBACK)
            self.sources = sources

        if mon.core_ok:
            weight = m.mass * G0
            gamma, accel = m.flight_path_angle, m.airspeed_rate / G0
            v_min, v_max = self.speed_limits(m)
            v_c = clamp(setpoint.airspeed, v_min, v_max)
            h_c = max(setpoint.altitude, lim.min_altitude)
            if self.law is None:
                gamma_c, accel_c = outer_loop(h_c, v_c, m.altitude, m.true_airspeed, k, lim)
            else:
                if held[0]:
                    self._start_law(m)
                gamma_c, accel_c = self.law.outer_loop(dt, h_c, v_c, m.altitude, m.true_airspeed, (v_min, v_max), lim)
            self.protect_floor = floor_protection(
                self.protect_floor, m.altitude, lim.min_altitude, lim.floor_band, gamma, gamma_c
            )
            if self.protect_floor:
                speed = max(v_c, m.true_airspeed)
                gamma_c = protected_path(gamma_c, h_c, m.altitude, speed, lim.max_flight_path_angle)
            # the path speed priority may give away: below V_min all of it, except near the ground
            lifted = m.true_airspeed < v_min and not self.protect_floor
            gamma_floor = -math.inf if lifted else min(gamma_c, 0.0)
            if held[0]:  # resume bumpless: the core's outputs continue from the held T_c and theta_c
                self.thrust_channel.engage(last.thrust / weight, accel + gamma, k.k_tp, keep_flags=True)
                _, feedback = pitch_channel_signals(self.mode, gamma_c, accel_c, gamma, accel, gamma_floor)
                self.pitch_channel.engage((last.pitch - self.pitch_base) / inner["pitch_gain"], feedback, k.k_ep, True)
                held[0] = False
                held[1] = held[2] = True  # and the inner loops after it

            mode = select_mode(
                self.thrust_channel.at_upper,
                self.thrust_channel.at_lower,
                gamma_c,
                gamma,
                accel,
                k.k_ecp,
                m.true_airspeed < v_min,
                m.true_airspeed > v_max,
                self.protect_floor,
            )
            if mode != self.mode:
                _, old = pitch_channel_signals(self.mode, gamma_c, accel_c, gamma, accel, gamma_floor)
                _, new = pitch_channel_signals(mode, gamma_c, accel_c, gamma, accel, gamma_floor)
                if self.law is None:
                    self.pitch_channel.transfer(old, new, k.k_ep)
                else:  # the gains may change with the mode: u = K_P x + I continues
                    k_new = self.core_gains(mode)
                    self.pitch_channel.transfer(old, new, k.k_ep, k_new.k_ep)
                    self.thrust_channel.transfer(accel + gamma, accel + gamma, k.k_tp, k_new.k_tp)
                    k = k_new
                self.mode = mode

            energy_c = accel_c + gamma_c
            if m.true_airspeed < v_min:  # below the protected speed a descent takes no thrust away (README)
                energy_c = accel_c + max(gamma_c, 0.0)
            thrust_c = weight * self.thrust_channel.update(
                dt, energy_c, accel + gamma, k.k_tp, k.k_ti, 0.0, m.max_thrust / weight
            )
            command, feedback = pitch_channel_signals(mode, gamma_c, accel_c, gamma, accel, gamma_floor)
            scale = inner["pitch_gain"]
            u_lo, u_hi = (lim.min_pitch - self.pitch_base) / scale, (lim.max_pitch - self.pitch_base) / scale
            pitch_c = self.pitch_base + scale * self.pitch_channel.update(
                dt, command, feedback, k.k_ep, k.k_ei, min(u_lo, u_hi), max(u_lo, u_hi)
            )
            energy_error = (accel + gamma) - (accel_c + gamma_c)
            distribution_error = (accel - gamma) - (accel_c - gamma_c)
        else:  # hold the core: the inner loops fly the last pitch and thrust commands
            held[0] = True
            gamma_c, accel_c, pitch_c, thrust_c, v_c = (
                last.flight_path_angle,
                last.acceleration,
                last.pitch,
                last.thrust,
                last.airspeed,
            )
            energy_error, distribution_error = last.energy_rate_error, last.distribution_rate_error

        if mon.throttle_ok:
            if held[2]:
                self.throttle_loop.resume(last.throttle, thrust_c, m.thrust, inner["throttle_kp"])
                held[2] = False
            throttle = self.throttle_loop.update(dt, thrust_c, m.thrust, inner["throttle_kp"], inner["throttle_ki"])
        else:
            held[2] = True
            throttle = last.throttle
        if mon.pitch_ok:
            if held[1]:
                self.pitch_loop.resume(
                    last.elevator, pitch_c, m.pitch_angle, m.pitch_rate, inner["pitch_kp"], inner["pitch_kq"]
                )
                held[1] = False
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
        else:
            held[1] = True
            elevator = last.elevator
        self.last = Commands(
            elevator=elevator,
            throttle=throttle,
            flight_path_angle=gamma_c,
            acceleration=accel_c,
            pitch=pitch_c,
            thrust=thrust_c,
            airspeed=v_c,
            energy_rate_error=energy_error,
            distribution_rate_error=distribution_error,
            priority=self.mode,
            thrust_limited=self.thrust_channel.at_upper or self.thrust_channel.at_lower,
            holding=held[0],
            sensor_fault=mon.faults,
        )
        return self.last

    def get_state(self) -> dict:
        return {
            "engaged": self.engaged,
            "mode": self.mode,
            "protect_floor": self.protect_floor,
            "pitch_base": self.pitch_base,
            "thrust_channel": self.thrust_channel.state(),
            "pitch_channel": self.pitch_channel.state(),
            "throttle_integral": self.throttle_loop.integral,
            "pitch_loop": [self.pitch_loop.base, self.pitch_loop.integral],
            "last": list(self.last),
            "held": list(self.held),
            "sources": self.sources,
            "spacing": self.spacing,
            "monitor": self.monitor.get_state(),
            "law": None if self.law is None else self.law.state(),
        }

    def set_state(self, s: dict) -> None:
        self.engaged, self.mode, self.pitch_base = s["engaged"], s["mode"], s["pitch_base"]
        self.protect_floor = s["protect_floor"]
        self.thrust_channel.restore(s["thrust_channel"])
        self.pitch_channel.restore(s["pitch_channel"])
        self.throttle_loop.integral = s["throttle_integral"]
        self.pitch_loop.base, self.pitch_loop.integral = s["pitch_loop"]
        self.last = Commands(*s["last"])
        self.held, self.sources, self.spacing = list(s["held"]), s["sources"], s["spacing"]
        self.monitor.set_state(s["monitor"])
        if self.law is not None:
            self.law.restore(s["law"])
