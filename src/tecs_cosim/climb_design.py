"""Design time: the best-rate-of-climb table of the SetpointSchedule's climb mode, the ideal
minimum time to climb and the flight envelope of a plant (numpy allowed). The plant is taken
through `design_plant.ClimbPlant`; the default is our Python model (`plant_python`)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .design_plant import ClimbPlant
from .package_data import fmu_sources

CLIMB_TABLE_PATH = fmu_sources() / "setpoint_schedule" / "tables" / "best_climb.json"  # the one the FMU bundles
CLIMB_ALTITUDES = tuple(float(h) for h in range(0, 14001, 500))  # [m]


def _default(plant: ClimbPlant | None) -> ClimbPlant:
    if plant is not None:
        return plant
    from .plant_python import PythonModelPlant

    return PythonModelPlant()


def design_climb_table(plant: ClimbPlant | None = None) -> dict:
    """Best-rate-of-climb true airspeed per altitude and mass of the plant's `climb_masses`:
    full-throttle steady climbs (default plant: our Python model, the Citation II)."""
    plant = _default(plant)
    points = [[plant.best_climb(h, m) for h in CLIMB_ALTITUDES] for m in plant.climb_masses]
    return {
        "description": f"Best-rate-of-climb speed of {plant.name}; written by tecs-cosim design-climb",
        "altitudes": list(CLIMB_ALTITUDES),
        "masses": list(plant.climb_masses),
        "speeds": [[v for v, _ in row] for row in points],
        "climb_rates": [[rate for _, rate in row] for row in points],
    }


def write_table(table: dict, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(table, indent=1) + "\n")


def ideal_time_to_climb(
    altitude: np.ndarray, mass: np.ndarray, top: float, plant: ClimbPlant | None = None, step: float = 250.0
) -> float:
    """Minimum time [s] to climb from altitude[0] to `top` [m]: the integral of dh / ROC_max(h, m),
    with the mass [kg] the flown climb had when it passed each altitude [m] (trapezoidal, every
    `step` m)."""
    plant = _default(plant)
    heights = np.append(np.arange(altitude[0], top, step), top)
    order = np.argsort(altitude, kind="stable")
    masses = np.interp(heights, altitude[order], mass[order])
    rates = np.array([plant.best_climb(h, m)[1] for h, m in zip(heights, masses)])
    if rates.min() <= 0.0:
        raise ValueError(f"{top} m is above the ceiling at these masses")
    return float(np.trapezoid(1.0 / rates, heights))


def flight_envelope(mass: float, plant: ClimbPlant | None = None) -> dict:
    """Boundaries of the plant's envelope at a mass [kg]: 1-g stall speed and the M_MO speed per
    altitude [m/s], and the service ceiling [m] (100 ft/min)."""
    plant = _default(plant)
    altitudes = np.arange(0.0, 14001.0, 500.0)
    return {
        "mass": mass,
        "altitudes": altitudes.tolist(),
        "stall": [plant.stall_speed(h, mass) for h in altitudes],
        "mmo": [plant.max_operating_speed(h) for h in altitudes],
        "ceiling": plant.service_ceiling(mass),
    }
