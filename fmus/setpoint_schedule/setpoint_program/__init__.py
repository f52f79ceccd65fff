"""Setpoint source of the TECS system (standard library only): timed step-and-ramp programs for
altitude and airspeed, and a climb mode that follows the minimum-time-to-climb speed."""

from .climb import ClimbSpeeds
from .program import Program, Segment

__all__ = ["ClimbSpeeds", "Program", "Segment"]
