"""TECS autopilot (standard library only): the paper's pilot behavioural model.

`controller.Autopilot` composes `monitor` (sensor fault detection), `envelope` (envelope
protection), `tecs_core` (outer loop, the core with its energy channels), `priority` (SoECP, PoECP,
altitude protection), `inner_loops` (scheduled throttle and pitch controllers), `schedule` (the gain
table) and `profile` (an airframe's data); `parameters` builds it from the FMU's parameters,
`notes` says what the FMU logs; `fast_law`, when selected, replaces the paper's outer loop and core
gains (the compensator-prefilter law).
"""

from .controller import Autopilot, Holds
from .envelope import Envelope, EnvelopeProtection
from .monitor import SensorMonitor
from .profile import AircraftProfile
from .schedule import GainSchedule, InnerGains
from .signals import (
    ALTITUDE_PROTECTION,
    FAULT_BIT,
    NORMAL,
    PATH_ON_ELEVATOR,
    SPEED_ON_ELEVATOR,
    Commands,
    CoreOutput,
    Diagnostics,
    Guidance,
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
    "CoreOutput",
    "Diagnostics",
    "Envelope",
    "EnvelopeProtection",
    "GainSchedule",
    "Guidance",
    "Holds",
    "InnerGains",
    "Limits",
    "Measurement",
    "SensorLimits",
    "SensorMonitor",
    "Setpoint",
    "TecsGains",
    "fault_names",
]
