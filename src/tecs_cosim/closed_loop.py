"""The plant and the autopilot flown together in-process, without FMI (fast; for design checks
and the control-law tests). The co-simulation of the FMUs lives in the runner.

Each step: the autopilot reads the plant's outputs at t, its commands are held over [t, t + dt].
A sensor fault is injected with `corrupt(t, measurement) -> measurement`, between the plant and the
autopilot; the trace keeps the plant's true outputs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from operator import itemgetter

import numpy as np

from citation_plant import Aircraft
from tecs_autopilot import (
    AircraftProfile,
    Autopilot,
    Commands,
    Diagnostics,
    GainSchedule,
    Limits,
    Measurement,
    Setpoint,
    TecsGains,
)
from tecs_autopilot.fast_law import PAPER, CompensatorPrefilter

from .package_data import fmu_sources

PROFILE_PATH = (
    fmu_sources() / "tecs_controller" / "profiles" / "citation2.json"
)  # the Citation's, which the FMU bundles
_MEASURED = itemgetter(*Measurement._fields)  # the plant's outputs that the autopilot measures, in order
_TRACED = Commands._fields + Diagnostics._fields  # the autopilot's signals in a Trace


def measurement(outputs: dict[str, float]) -> Measurement:
    """The autopilot's sensor view of the plant's outputs (the contract's connection names)."""
    return tuple.__new__(Measurement, _MEASURED(outputs))  # as Measurement._make, without its length check


@dataclass
class Trace:
    """Time histories of a closed-loop flight: plant outputs and autopilot commands."""

    time: np.ndarray
    plant: dict[str, np.ndarray]
    autopilot: dict[str, np.ndarray]
    setpoint: dict[str, np.ndarray]


def fly(
    aircraft: Aircraft,
    setpoints: Callable[[float], Setpoint],
    duration: float,
    dt: float = 0.02,
    gains: TecsGains | None = None,
    limits: Limits | None = None,
    schedule: GainSchedule | None = None,
    corrupt: Callable[[float, Measurement], Measurement] | None = None,
    law: str = PAPER,
) -> Trace:
    """Fly `aircraft` under the autopilot for `duration` [s] following `setpoints(t)`; `corrupt`
    changes what the autopilot measures; `law`: the TecsController parameter of that name (the
    compensator-prefilter law takes its gains from the Citation's profile)."""
    fast = None if law == PAPER else CompensatorPrefilter(AircraftProfile.load(PROFILE_PATH).fast_law)
    schedule = schedule or GainSchedule.load(PROFILE_PATH)
    autopilot = Autopilot(schedule, gains or TecsGains(), limits or Limits(), law=fast)
    n = int(round(duration / dt))
    plant_rows, ap_rows, sp_rows = [], [], []
    for i in range(n + 1):
        t = i * dt
        outputs = aircraft.outputs()
        sp = setpoints(t)
        measured = measurement(outputs)
        commands = autopilot.update(dt, sp, corrupt(t, measured) if corrupt else measured)
        plant_rows.append(list(outputs.values()))
        ap_rows.append([float(x) for x in (*commands, *autopilot.diagnostics)])
        sp_rows.append([sp.altitude, sp.airspeed])
        if i < n:
            aircraft.step(dt, commands.elevator, commands.throttle)
    plant = np.array(plant_rows)
    ap = np.array(ap_rows)
    sps = np.array(sp_rows)
    return Trace(
        time=np.arange(n + 1) * dt,
        plant={name: plant[:, k] for k, name in enumerate(aircraft.outputs())},
        autopilot={name: ap[:, k] for k, name in enumerate(_TRACED)},
        setpoint={"altitude": sps[:, 0], "airspeed": sps[:, 1]},
    )
