"""TECS autopilot (standard library only): the paper's pilot behavioural model.

`controller.Autopilot` composes `tecs_core` (outer loop, energy channels), `priority` (SoECP and
PoECP), `inner_loops` (scheduled throttle and pitch controllers) and `schedule` (the gain table).
"""

from .controller import Autopilot
from .schedule import GainSchedule
from .signals import (
    NORMAL,
    PATH_ON_ELEVATOR,
    SPEED_ON_ELEVATOR,
    Commands,
    Limits,
    Measurement,
    Setpoint,
    TecsGains,
)

__all__ = [
    "NORMAL",
    "PATH_ON_ELEVATOR",
    "SPEED_ON_ELEVATOR",
    "Autopilot",
    "Commands",
    "GainSchedule",
    "Limits",
    "Measurement",
    "Setpoint",
    "TecsGains",
]
