"""FMI 2.0 co-simulation wrapper of the TECS autopilot. Thin: the control law is in
tecs_autopilot, the FMI plumbing and the variables in the generated `tecs_controller_interface`.

The aircraft profile (gain schedule, stall speeds, the airframe's limits and physical ranges) is
read once per instance, at instantiation, from the FMU's own resources: a second TecsController
built with another profile shares this code in a Python host, never its data. The autopilot engages
on its first valid measurement (at initialization if the master sets its inputs then) and holds
its commands until it has one. A sensor fault's onset and end are logged once each (warning),
naming the signal.
"""

from dataclasses import fields
from pathlib import Path

from tecs_autopilot import (
    Autopilot,
    Commands,
    Limits,
    Measurement,
    SensorLimits,
    Setpoint,
    TecsGains,
    fault_names,
)
from tecs_autopilot.fast_law import COMPENSATOR_PREFILTER, LAWS, PAPER, CompensatorPrefilter
from tecs_autopilot.monitor import FLOWN_ON
from tecs_autopilot.profile import PROFILE_FILE, AircraftProfile
from tecs_controller_interface import VARIABLES, InterfaceSlave

_GAIN_FIELDS = [f.name for f in fields(TecsGains)]
_LIMIT_FIELDS = [f.name for f in fields(Limits)]
_SENSOR_FIELDS = [f.name for f in fields(SensorLimits)]
_MEASURED = Measurement._fields
_COMMANDS = {  # output name: Commands field, in the order of the Commands fields
    "elevator_command": "elevator",
    "throttle_command": "throttle",
    "flight_path_angle_command": "flight_path_angle",
    "acceleration_command": "acceleration",
    "pitch_command": "pitch",
    "thrust_command": "thrust",
    "airspeed_command": "airspeed",
    "energy_rate_error": "energy_rate_error",
    "distribution_rate_error": "distribution_rate_error",
    "control_priority": "priority",
    "thrust_limited": "thrust_limited",
    "holding": "holding",
    "sensor_fault": "sensor_fault",
}
assert list(_COMMANDS.values()) == list(Commands._fields), "outputs must follow the Commands fields"
# Parameters that must be in this order, the first below the last (each is also within its own range
# of the contract, which the FMI plumbing checks).
_ORDERED = (
    ("elevator_min", "hold_elevator_command", "elevator_max"),
    ("min_pitch", "max_pitch"),
    ("mach_margin", "max_operating_mach"),
)


class TecsController(InterfaceSlave):
    """Total Energy Control System autopilot with gain-scheduled inner loops."""

    author = "TECS co-simulation project"
    description = "TECS autopilot (pilot behavioural model) with gain-scheduled throttle and pitch loops"
    version = "0.1.0"
    license = "MIT"
    variables = VARIABLES
    expected_errors = (ValueError,)

    def start_values(self) -> dict:
        self.profile = AircraftProfile.load(Path(self.resources) / PROFILE_FILE)
        return dict(self.profile.parameters)

    def start(self) -> None:
        p = self.values
        for names in _ORDERED:
            if not (p[names[0]] < p[names[-1]] and all(p[a] <= p[b] for a, b in zip(names, names[1:]))):
                have = ", ".join(f"{n} = {p[n]!r}" for n in names)
                raise ValueError(f"parameters out of order (need {' <= '.join(names)}, the ends unequal): {have}")
        law = p["law"]
        if law not in LAWS:
            raise ValueError(f"law = {law!r}: it must be one of {', '.join(LAWS)}")
        if law == COMPENSATOR_PREFILTER and self.profile.fast_law is None:
            raise ValueError(f"law = {law!r}: the aircraft profile {self.profile.name!r} has no fast_law gains")
        self.autopilot = Autopilot(
            self.profile.schedule,
            TecsGains(**{k: float(p[k]) for k in _GAIN_FIELDS}),
            Limits(**{k: float(p[k]) for k in _LIMIT_FIELDS}),
            hold=(float(p["hold_elevator_command"]), float(p["hold_throttle_command"])),
            sensor_limits=SensorLimits(**{k: float(p[k]) for k in _SENSOR_FIELDS}),
            physical_ranges=self.profile.physical_ranges,
            law=None if law == PAPER else CompensatorPrefilter(self.profile.fast_law),
        )
        self.autopilot.engage(self._measurement())
        self._publish()

    def _measurement(self) -> Measurement:
        values = self.values
        return Measurement._make([values[name] for name in _MEASURED])  # Reals from fmi2SetReal

    def _publish(self) -> None:
        self.outputs = dict(zip(_COMMANDS, self.autopilot.last))

    def advance(self, current_time: float, step_size: float) -> list:
        p = self.values
        measurement = self._measurement()
        autopilot = self.autopilot
        engaged, before = autopilot.engaged, autopilot.last
        autopilot.update(step_size, Setpoint(p["altitude_setpoint"], p["airspeed_setpoint"]), measurement)
        self._publish()
        after = autopilot.last
        if not engaged:  # before the first valid measurement: said when the commands start or stop being held
            if after.holding == before.holding:
                return []
            return (
                [f"commands held: {measurement.problem(autopilot.monitor.ranges)}"]
                if after.holding
                else ["valid measurement: the autopilot flies"]
            )
        notes = []
        if after.sensor_fault != before.sensor_fault:
            reasons = autopilot.monitor.reasons()
            for name in fault_names(after.sensor_fault & ~before.sensor_fault):
                notes.append(f"sensor fault of {name}: {reasons[name]}; {FLOWN_ON[name]}")
            for name in fault_names(before.sensor_fault & ~after.sensor_fault):
                notes.append(f"sensor fault of {name} ended: valid again, flown on its measurement")
        if after.holding != before.holding:
            held = "TECS core held: the pitch loop holds pitch_command, the throttle loop thrust_command"
            notes.append(held if after.holding else "TECS core resumes, bumpless")
        return notes

    def model_state(self) -> dict:
        return self.autopilot.get_state()

    def restore_model_state(self, state: dict) -> None:
        self.autopilot.set_state(state)
        self._publish()
