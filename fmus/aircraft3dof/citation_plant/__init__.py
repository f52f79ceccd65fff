"""Nonlinear 3-DoF longitudinal model of the Cessna Citation II (standard library only).

Modules: `atmosphere` (ISA), `aerodynamics`, `propulsion`, `dynamics` (the paper's equations
(1)-(4) with actuators and fuel burn, and their integration), `trim`, `performance`, and
`aircraft`, the stepping object the FMU wraps.
"""

from .aircraft import Aircraft, EnvelopeError, InputError, PlantError
from .data import CITATION_II, AircraftData
from .trim import TrimError, TrimPoint, trim

__all__ = [
    "CITATION_II",
    "Aircraft",
    "AircraftData",
    "EnvelopeError",
    "InputError",
    "PlantError",
    "TrimError",
    "TrimPoint",
    "trim",
]
