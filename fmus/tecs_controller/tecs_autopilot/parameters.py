"""The autopilot built from the FMU's parameter values: the gains, the limits and the sensor-fault
bounds by name (the fields of `TecsGains`, `Limits` and `SensorLimits`), the commands held before
engagement, and the checks across parameters the contract's ranges cannot make."""

from __future__ import annotations

from dataclasses import fields

from .controller import Autopilot
from .fast_law import LAWS, PAPER, CompensatorPrefilter
from .profile import AircraftProfile
from .signals import Limits, SensorLimits, TecsGains

# Parameters that must be in this order, the first below the last (each is also within its own range
# of the contract, which the FMI plumbing checks).
ORDERED = (
    ("elevator_min", "hold_elevator_command", "elevator_max"),
    ("min_pitch", "max_pitch"),
    ("mach_margin", "max_operating_mach"),
)


def _of(kind, values: dict):
    return kind(**{f.name: float(values[f.name]) for f in fields(kind)})


def check_order(values: dict) -> None:
    """ValueError naming the parameters out of order (`ORDERED`). `values`: name -> value, SI."""
    for names in ORDERED:
        if not (values[names[0]] < values[names[-1]] and all(values[a] <= values[b] for a, b in zip(names, names[1:]))):
            have = ", ".join(f"{n} = {values[n]!r}" for n in names)
            raise ValueError(f"parameters out of order (need {' <= '.join(names)}, the ends unequal): {have}")


def autopilot_from_parameters(profile: AircraftProfile, values: dict) -> Autopilot:
    """The autopilot of an aircraft profile with the FMU's parameter values (name -> value, SI and
    radians; every field of `TecsGains`, `Limits`, `SensorLimits`, and `hold_elevator_command` [rad],
    `hold_throttle_command` [1], and `law`, one of `fast_law.LAWS`). ValueError if they are out of
    order, or the law is unknown or needs gains the profile does not have."""
    check_order(values)
    return Autopilot(
        profile.schedule,
        _of(TecsGains, values),
        _of(Limits, values),
        hold=(float(values["hold_elevator_command"]), float(values["hold_throttle_command"])),
        sensor_limits=_of(SensorLimits, values),
        physical_ranges=profile.physical_ranges,
        law=_law(profile, values.get("law", PAPER)),
    )


def _law(profile: AircraftProfile, law: str) -> CompensatorPrefilter | None:
    """The law of the parameter `law`: None for the paper's."""
    if law not in LAWS:
        raise ValueError(f"law = {law!r}: it must be one of {', '.join(LAWS)}")
    if law == PAPER:
        return None
    if profile.fast_law is None:
        raise ValueError(f"law = {law!r}: the aircraft profile {profile.name!r} has no fast_law gains")
    return CompensatorPrefilter(profile.fast_law)
