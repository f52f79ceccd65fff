"""TECS autopilot (standard library only): the paper's pilot behavioural model.

`controller.Autopilot` composes `tecs_core` (outer loop, energy channels), `priority` (SoECP and
PoECP), `inner_loops` (scheduled throttle and pitch controllers), `schedule` (the gain table),
`monitor` (sensor fault detection) and `profile` (an airframe's data); `fast_law`, when selected,
replaces the paper's outer loop and core gains (the compensator-prefilter law).
"""

from .controller import Autopilot
from .monitor import SensorMonitor
from .profile import AircraftProfile
from .schedule import GainSchedule
from .signals import (
    ALTITUDE_PROTECTION,
    FAULT_BIT,
    NORMAL,
    PATH_ON_ELEVATOR,
    SPEED_ON_ELEVATOR,
    Commands,
    Limits,
    Measurement,
    SensorLimits,
    Setpoint,
    TecsGains,
    fault_names,
)

__all__ = [
    "ALTITUDE_PROTECTION",
    "FAULT_BIT",
    "NORMAL",
    "PATH_ON_ELEVATOR",
    "SPEED_ON_ELEVATOR",
    "AircraftProfile",
    "Autopilot",
    "Commands",
    "GainSchedule",
    "Limits",
    "Measurement",
    "SensorLimits",
    "SensorMonitor",
    "Setpoint",
    "TecsGains",
    "fault_names",
]
