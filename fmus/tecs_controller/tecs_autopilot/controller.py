"""The TECS autopilot: outer loop, TECS core, control priority, envelope protection and the
scheduled inner loops, composed. `Autopilot.update(dt, setpoint, measurement) -> Commands`; the
diagnostics of the step in `Autopilot.diagnostics`.

A step is five named steps: measure (the sensor-fault monitor: what to fly on), protect the
envelope (`envelope.py`: the airspeed range, the altitude floor), the outer loop (gamma_c and
(V_dot/g)_c, with the altitude protection), the core with its control priority (`tecs_core.py`,
`priority.py`: T_c and theta_c) and the inner loops (`inner_loops.py`: throttle and elevator).

What a sensor fault holds and how a held loop resumes (bumpless) is the monitor's (`monitor.py`)
and `Holds`'; the controller README's "Sensor faults" says it for the user.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .envelope import Envelope, EnvelopeProtection, energy_rate_command
from .fast_law import CompensatorPrefilter
from .inner_loops import PitchLoop, ThrottleLoop
from .monitor import SensorMonitor
from .notes import step_notes
from .numerics import not_finite, not_positive
from .schedule import GainSchedule, InnerGains
from .signals import (
    FAULT_BIT,
    NORMAL,
    OUTPUTS,
    Commands,
    CoreOutput,
    Diagnostics,
    Guidance,
    Limits,
    Measurement,
    SensorLimits,
    Setpoint,
    TecsGains,
)
from .tecs_core import TecsCore, outer_loop

# the estimated signals that switch an inner loop's feedback (max_thrust: the thrust command's clamp)
_PITCH_FEEDBACK = FAULT_BIT["pitch_angle"] | FAULT_BIT["pitch_rate"]
_THRUST_FEEDBACK = FAULT_BIT["thrust"] | FAULT_BIT["max_thrust"]
_ESTIMATED_INNER = _PITCH_FEEDBACK | _THRUST_FEEDBACK
# NamedTuples built every step: tuple.__new__ spares them their keyword-handling constructor (half the cost)
_new = tuple.__new__


@dataclass(slots=True)
class Holds:
    """Which loops hold their output (each holds its last one, which it keeps itself). A held loop
    resumes bumpless the next time it runs."""

    core: bool = False  # the TECS core (TecsCore.output)
    pitch: bool = False  # the pitch loop (PitchLoop.elevator)
    throttle: bool = False  # the throttle loop (ThrottleLoop.throttle)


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
        The compensator-prefilter law (`fast_law.py`): its outer loop replaces the paper's and its
        core gains the paper's (`gains` then gives K_ECP only); None: the paper's law.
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
        self.schedule, self.gains, self.limits = schedule, gains, limits
        self.law = law
        self.monitor = SensorMonitor(sensor_limits or SensorLimits(), physical_ranges)
        self.protection = EnvelopeProtection(schedule, limits)
        if law is None:
            self.core = TecsCore(gains, limits)
        else:
            self.core = TecsCore(law.gains.core(gains), limits, law.gains.protection(gains))
        self.throttle_loop = ThrottleLoop(hold[1])
        self.pitch_loop = PitchLoop(hold[0])
        self.holds = Holds()
        self.sources = 0  # which of the signals in _ESTIMATED_INNER are flown on estimates
        self.spacing = None  # time from the previous measurement to the next one [s]; None: same instant
        self.engaged = False
        self.commands = Commands(hold[0], hold[1])
        self._diagnostics = Diagnostics(*self.core.output, NORMAL, False, True, 0)  # None: to be read off

    @property
    def diagnostics(self) -> Diagnostics:
        """The diagnostics of the last step (read off the core, the holds and the monitor when asked)."""
        if self._diagnostics is None:
            core = self.core
            self._diagnostics = _new(
                Diagnostics, (*core.output, core.mode, core.thrust_limited, self.holds.core, self.monitor.faults)
            )
        return self._diagnostics

    def engage(self, m: Measurement) -> bool:
        """Engage on a measurement without stepping (at initialization): the commands become the
        measured elevator and throttle. False if the measurement is not valid."""
        if m.problem(self.monitor.ranges):
            self._diagnostics = self.diagnostics._replace(sensor_fault=self.monitor.invalid(m))
            return False
        self._engage(m)
        self.spacing = None  # the first step's measurement is taken at this same instant
        self._publish()
        return True

    def _engage(self, m: Measurement) -> None:
        self.core.engage(m)
        self._start_law(m)
        self.throttle_loop.engage(m.throttle)
        self.pitch_loop.engage(m.elevator)
        self.protection.floor_engaged_at = None
        self.engaged = True
        self.holds = Holds()
        self.sources = 0
        self.monitor.start(m)

    def _start_law(self, m: Measurement) -> None:
        """The compensator-prefilter law's references start at the aircraft's state."""
        if self.law is not None:
            climb_rate = m.true_airspeed * math.sin(m.flight_path_angle)
            self.law.start(m.altitude, m.true_airspeed, climb_rate, m.airspeed_rate)

    def update(self, dt: float, setpoint: Setpoint, m: Measurement) -> Commands:
        """One control step of `dt` [s] on the setpoints and a measurement; the commands (the
        diagnostics in `diagnostics`).

        Raises ValueError (and changes nothing) for a step size that is not finite and positive or a
        setpoint that is not finite. Before the first valid measurement the commands are held; after
        it, sensor faults are handled as the module says.
        """
        _check(dt, setpoint)
        m = self._measure(dt, m)
        if m is None:  # no valid measurement yet
            return self.commands
        gains = self.schedule.at(m.true_airspeed, m.altitude)
        if self.monitor.core_ok:
            envelope = self.protection.envelope(setpoint, m)
            core = self._core(dt, m, envelope, self._outer_loop(dt, m, envelope), gains)
        else:  # hold the core: the inner loops fly the last pitch and thrust commands
            self.holds.core = True
            core = self.core.output
        self._inner_loops(dt, m, core, gains)
        return self._publish()

    def advance(self, dt: float, setpoint: Setpoint, m: Measurement) -> list[str]:
        """`update`, and the log messages of what it changed (`notes.step_notes`). `dt` [s]."""
        engaged, before = self.engaged, self.diagnostics
        self.update(dt, setpoint, m)
        return step_notes(engaged, before, self.diagnostics, m, self.monitor)

    def outputs(self) -> dict:
        """The commands and diagnostics by the FMU's output names (`signals.OUTPUTS`)."""
        return dict(zip(OUTPUTS, self.output_values()))

    def output_values(self) -> tuple:
        """The commands and diagnostics in the order of `signals.OUTPUTS` (the FMU's, every step)."""
        return self.commands + self.diagnostics

    def _measure(self, dt: float, m: Measurement) -> Measurement | None:
        """Measure: the sensor-fault monitor's step; the measurement to fly on (None before the
        first valid one). Engages on the first valid measurement, re-anchors an inner loop whose
        feedback switches between the measurement and its estimate.

        Parameters
        ----------
        dt : float
            Step [s].
        m : Measurement
            The measurement, as the sensors give it.
        """
        monitor = self.monitor
        if not self.engaged:
            if m.problem(monitor.ranges):
                self._diagnostics = self.diagnostics._replace(holding=True, sensor_fault=monitor.invalid(m))
                return None
            self._engage(m)
        elif self.spacing is None and not m.problem(monitor.ranges):
            monitor.start(m)  # taken at the engagement's instant: the reference again
        else:
            monitor.update(self.spacing or dt, m)
        self.spacing = dt
        sources = monitor.faults & _ESTIMATED_INNER
        if sources != self.sources:  # an inner loop's feedback switches between measured and estimated:
            switched, holds = sources ^ self.sources, self.holds  # re-anchor it
            holds.pitch = holds.pitch or bool(switched & _PITCH_FEEDBACK)
            holds.throttle = holds.throttle or bool(switched & _THRUST_FEEDBACK)
            self.sources = sources
        return monitor.used

    def _outer_loop(self, dt: float, m: Measurement, envelope: Envelope) -> Guidance:
        """The outer loop: gamma_c [rad] and (V_dot/g)_c [1] from the setpoints within the envelope,
        with the altitude protection and the energy rate command (`envelope.py`); the paper's, or
        the compensator-prefilter law's (`fast_law.py`), whose references restart at the aircraft
        after a held core.

        Parameters
        ----------
        dt : float
            Step [s].
        m : Measurement
            What the autopilot flies on.
        envelope : Envelope
            The protected envelope and setpoints.
        """
        if self.law is None:
            gamma_c, accel_c = outer_loop(
                envelope.altitude_command,
                envelope.airspeed_command,
                m.altitude,
                m.true_airspeed,
                self.gains,
                self.limits,
                envelope.airspeed_command_rate,
            )
        else:
            if self.holds.core:
                self._start_law(m)
            speed_range = (envelope.min_airspeed, envelope.max_airspeed)
            gamma_c, accel_c = self.law.outer_loop(
                dt,
                envelope.altitude_command,
                envelope.airspeed_command,
                m.altitude,
                m.true_airspeed,
                speed_range,
                self.limits,
            )
        gamma_c, protected, path_floor = self.protection.protect_path(gamma_c, envelope, m)
        energy_rate = energy_rate_command(accel_c, gamma_c, envelope)
        return _new(Guidance, (gamma_c, accel_c, energy_rate, path_floor, protected))

    def _core(self, dt: float, m: Measurement, envelope: Envelope, guidance: Guidance, gains: InnerGains) -> CoreOutput:
        """The core with its control priority: T_c [N] and theta_c [rad]; after a hold, it and the
        inner loops after it resume bumpless.

        Parameters
        ----------
        dt : float
            Step [s].
        m : Measurement
            What the autopilot flies on.
        envelope : Envelope
            The protected envelope and setpoints.
        guidance : Guidance
            The outer loop's demands.
        gains : InnerGains
            The scheduled gains (the pitch channel's scales, k_n and the matched k_n).
        """
        core, holds = self.core, self.holds
        if holds.core:
            core.resume(m, guidance, gains.pitch_gain, gains.matched_pitch_gain)
            holds.core = False
            holds.pitch = holds.throttle = True
        return core.update(
            dt,
            m,
            guidance,
            envelope.airspeed_command,
            gains.pitch_gain,
            gains.matched_pitch_gain,
            envelope.underspeed,
            envelope.overspeed,
        )

    def _inner_loops(self, dt: float, m: Measurement, core: CoreOutput, gains: InnerGains) -> None:
        """The inner loops: throttle [1] on T_c and elevator [rad] on theta_c; a loop that cannot
        run holds its command, and resumes bumpless.

        Parameters
        ----------
        dt : float
            Step [s].
        m : Measurement
            What the autopilot flies on.
        core : CoreOutput
            T_c and theta_c.
        gains : InnerGains
            The scheduled gains.
        """
        monitor, holds = self.monitor, self.holds
        if monitor.throttle_ok:
            if holds.throttle:
                self.throttle_loop.resume(core.thrust, m.thrust, gains.throttle_kp)
                holds.throttle = False
            self.throttle_loop.update(dt, core.thrust, m.thrust, gains)
        else:
            holds.throttle = True
        if monitor.pitch_ok:
            if holds.pitch:
                self.pitch_loop.resume(core.pitch, m.pitch_angle, m.pitch_rate, gains)
                holds.pitch = False
            lim = self.limits
            self.pitch_loop.update(
                dt, core.pitch, m.pitch_angle, m.pitch_rate, gains, (lim.elevator_min, lim.elevator_max)
            )
        else:
            holds.pitch = True

    def _publish(self) -> Commands:
        """The commands of the step, from the loops' outputs (the diagnostics: read off when asked)."""
        self._diagnostics = None
        self.commands = _new(Commands, (self.pitch_loop.elevator, self.throttle_loop.throttle))
        return self.commands

    def get_state(self) -> dict:
        """The autopilot's state (JSON-serializable), for `set_state`."""
        return {
            "engaged": self.engaged,
            "core": self.core.state(),
            "protect_floor": self.protection.floor_engaged_at,
            "throttle_loop": [self.throttle_loop.integral, self.throttle_loop.throttle],
            "pitch_loop": [self.pitch_loop.base, self.pitch_loop.integral, self.pitch_loop.elevator],
            "commands": list(self.commands),
            "diagnostics": list(self.diagnostics),
            "holds": [self.holds.core, self.holds.pitch, self.holds.throttle],
            "sources": self.sources,
            "spacing": self.spacing,
            "monitor": self.monitor.get_state(),
            "law": None if self.law is None else self.law.state(),
        }

    def set_state(self, s: dict) -> None:
        """Continue from a `get_state`."""
        self.engaged = s["engaged"]
        self.core.restore(s["core"])
        self.protection.floor_engaged_at = s["protect_floor"]
        self.throttle_loop.integral, self.throttle_loop.throttle = s["throttle_loop"]
        self.pitch_loop.base, self.pitch_loop.integral, self.pitch_loop.elevator = s["pitch_loop"]
        self.commands = Commands(*s["commands"])
        self._diagnostics = Diagnostics(*s["diagnostics"])
        self.holds = Holds(*s["holds"])
        self.sources, self.spacing = s["sources"], s["spacing"]
        self.monitor.set_state(s["monitor"])
        if self.law is not None:
            self.law.restore(s["law"])


def _check(dt: float, setpoint: Setpoint) -> None:
    """ValueError for a step size [s] that is not finite and positive or a setpoint that is not finite."""
    if not (dt > 0.0 and math.isfinite(dt) and math.isfinite(setpoint.altitude) and math.isfinite(setpoint.airspeed)):
        # every step passes the test above (0.2 us); only a refused one builds the reason
        names = ("altitude_setpoint", "airspeed_setpoint")
        raise ValueError(not_positive("communication step size", dt, "s") or not_finite(zip(names, setpoint)))
