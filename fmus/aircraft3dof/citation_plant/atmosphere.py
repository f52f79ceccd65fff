"""International Standard Atmosphere (ICAO Doc 7488 / US Standard Atmosphere 1976).

Geopotential altitude, three layers: troposphere (0-11 km, -6.5 K/km), tropopause (11-20 km,
isothermal) and lower stratosphere (20-32 km, +1.0 K/km). Standard library only: this module runs
inside the FMU.
"""

from __future__ import annotations

import math

G0 = 9.80665  # standard gravity [m/s2]
R_AIR = 287.05287  # specific gas constant of dry air [J/(kg K)]
GAMMA_AIR = 1.4  # ratio of specific heats [1]

T0 = 288.15  # sea-level temperature [K]
P0 = 101325.0  # sea-level pressure [Pa]
RHO0 = P0 / (R_AIR * T0)  # sea-level density [kg/m3], 1.225
A0 = math.sqrt(GAMMA_AIR * R_AIR * T0)  # sea-level speed of sound [m/s]

# Layer bases: (base altitude [m], base temperature [K], lapse rate [K/m]); base pressures follow.
_H1, _H2, _H3 = 11000.0, 20000.0, 32000.0
_LAPSE0, _LAPSE2 = -0.0065, 0.001
_T1 = T0 + _LAPSE0 * _H1  # 216.65 K
_EXP0 = -G0 / (_LAPSE0 * R_AIR)
_EXP2 = -G0 / (_LAPSE2 * R_AIR)
_P1 = P0 * (_T1 / T0) ** _EXP0
_P2 = _P1 * math.exp(-G0 * (_H2 - _H1) / (R_AIR * _T1))

MAX_ALTITUDE = _H3  # upper end of the model [m]


def temperature_pressure(altitude: float) -> tuple[float, float]:
    """Static temperature [K] and pressure [Pa] at a geopotential altitude [m] (-1 km to 32 km)."""
    if altitude <= _H1:
        t = T0 + _LAPSE0 * altitude
        return t, P0 * (t / T0) ** _EXP0
    if altitude <= _H2:
        return _T1, _P1 * math.exp(-G0 * (altitude - _H1) / (R_AIR * _T1))
    t = _T1 + _LAPSE2 * (altitude - _H2)
    return t, _P2 * (t / _T1) ** _EXP2


def isa(altitude: float) -> tuple[float, float, float, float]:
    """Standard atmosphere at a geopotential altitude.

    Parameters
    ----------
    altitude : float
        Geopotential altitude [m], valid from -1000 m to 32000 m.

    Returns
    -------
    tuple
        Temperature [K], pressure [Pa], density [kg/m3], speed of sound [m/s].
    """
    t, p = temperature_pressure(altitude)
    return t, p, p / (R_AIR * t), math.sqrt(GAMMA_AIR * R_AIR * t)


def density_and_sound_speed(altitude: float) -> tuple[float, float]:
    """Density [kg/m3] and speed of sound [m/s]: the two quantities the flight model needs."""
    t, p = temperature_pressure(altitude)
    return p / (R_AIR * t), math.sqrt(GAMMA_AIR * R_AIR * t)
