"""What the autopilot FMU logs: a sensor fault's onset and its end, the TECS core held and resumed,
and, before the first valid measurement, the commands held and the autopilot engaging. Each change
once, when it happens."""

from __future__ import annotations

from .monitor import FLOWN_ON, SensorMonitor
from .signals import Diagnostics, Measurement, fault_names


def step_notes(
    engaged: bool, before: Diagnostics, after: Diagnostics, m: Measurement, monitor: SensorMonitor
) -> list[str]:
    """The log messages of one step.

    Parameters
    ----------
    engaged : bool
        The autopilot was engaged before the step.
    before, after : Diagnostics
        The diagnostics before and after the step.
    m : Measurement
        The step's measurement, as the sensors gave it.
    monitor : SensorMonitor
        The autopilot's monitor, after the step (why a signal is faulted).
    """
    if not engaged:  # before the first valid measurement: said when the commands start or stop being held
        if after.holding == before.holding:
            return []
        return (
            [f"commands held: {m.problem(monitor.ranges)}"]
            if after.holding
            else ["valid measurement: the autopilot flies"]
        )
    notes = []
    if after.sensor_fault != before.sensor_fault:
        reasons = monitor.reasons()
        for name in fault_names(after.sensor_fault & ~before.sensor_fault):
            notes.append(f"sensor fault of {name}: {reasons[name]}; {FLOWN_ON[name]}")
        for name in fault_names(before.sensor_fault & ~after.sensor_fault):
            notes.append(f"sensor fault of {name} ended: valid again, flown on its measurement")
    if after.holding != before.holding:
        held = "TECS core held: the pitch loop holds pitch_command, the throttle loop thrust_command"
        notes.append(held if after.holding else "TECS core resumes, bumpless")
    return notes
