"""Two JT15D-4 turbofans: maximum thrust lapse and fuel flow (docs/aircraft-data.md, "Propulsion")."""

from __future__ import annotations

import math

from .atmosphere import A0, RHO0, density_and_sound_speed
from .data import AircraftData

# Density ratio at the tropopause (11 km, ISA), where the lapse exponent changes.
SIGMA_TROPOPAUSE = density_and_sound_speed(11000.0)[0] / RHO0


def density_lapse(sigma: float, below: float, above: float) -> float:
    """The density part of the thrust lapse: sigma^n below the tropopause, continued by
    (sigma / sigma_11)^n' above it (continuous at 11 km, ISA).

    Parameters
    ----------
    sigma : float
        Density ratio rho / rho0 [1].
    below, above : float
        The lapse exponents n below and n' above the tropopause [1]; with n' = n the lapse is
        sigma^n throughout, computed as such.
    """
    if sigma >= SIGMA_TROPOPAUSE or above == below:
        return sigma**below
    return SIGMA_TROPOPAUSE**below * (sigma / SIGMA_TROPOPAUSE) ** above


def lapse_exponents(data: AircraftData) -> tuple[float, float]:
    """The thrust lapse exponents (n below the tropopause, n' above it) of `data` [1]."""
    above = data.thrust_lapse_exponent_above_tropopause
    return data.thrust_lapse_exponent, data.thrust_lapse_exponent if above is None else above


def max_thrust_model(data: AircraftData):
    """Return `max_thrust(density, mach) -> T_max [N]`, the maximum installed thrust of the
    engines operating.

    T_max = (N / 2) eta T_max0 L(sigma) (1 + sigma^m (a1 M + a2 M^2)), sigma = rho / rho0 with
    density in kg/m3, L the density lapse (`density_lapse`: sigma^n below the tropopause,
    sigma_11^n (sigma / sigma_11)^n' above), eta the installation factor, m the fading of the
    Mach lapse with altitude and N the engines giving thrust: 2, or 1 plus the share a failing
    engine still gives.
    """
    engines = 2.0 if data.engines_operating == 2 else 1.0 + data.failing_engine_share
    t0 = 0.5 * engines * data.thrust_installation_factor * data.max_thrust_sea_level
    (n, n_above), m, a1, a2 = lapse_exponents(data), data.thrust_mach_fade, data.thrust_mach_1, data.thrust_mach_2

    uniform = n_above == n  # sigma^n throughout, as `density_lapse` computes it then (without the call)

    def max_thrust(density, mach):
        sigma = density / RHO0
        lapse = sigma**n if uniform else density_lapse(sigma, n, n_above)
        return t0 * lapse * (1.0 + sigma**m * mach * (a1 + a2 * mach))

    return max_thrust


def engine_out_drag_model(data: AircraftData):
    """Return `engine_out_drag(dynamic_pressure, thrust) -> D [N]`, the drag one engine out adds,
    or None with both engines operating (no drag added).

    With one engine operating: the dead engine's windmilling drag
    D_wm = C_wm q pi D^2 / 4 and the rudder trim drag, the induced drag of the fin carrying the side
    force that balances the yaw moment, Y = (T + D_wm) y_E / l_V, D_trim = Y^2 / (q pi A_V S_V e_V)
    (wings level, no sideslip). Dynamic pressure in Pa, thrust of the live engine in N. While a
    failed engine runs down (`failing_engine_share` s > 0) the drag is (1 - s) of that.
    """
    if data.engines_operating == 2:
        return None
    stopped = 1.0 - data.failing_engine_share
    windmill_area = data.windmill_drag_factor * math.pi * data.engine_inlet_diameter**2 / 4.0
    moment_arm = data.engine_lateral_offset / data.vertical_tail_arm
    fin = math.pi * data.vertical_tail_aspect_ratio * data.vertical_tail_area * data.vertical_tail_efficiency

    def engine_out_drag(dynamic_pressure, thrust):
        windmill = windmill_area * dynamic_pressure
        side_force = (thrust + windmill) * moment_arm
        return stopped * (windmill + side_force * side_force / (dynamic_pressure * fin))

    return engine_out_drag


def fuel_flow_model(data: AircraftData):
    """Return `fuel_flow(thrust, throttle, mach, sound_speed) -> kg/s` of both engines.

    TSFC = c0 (1 + 0.9 M) sqrt(T_static / T_SL) [1 + 0.887 (1 - throttle)^1.5], the part-power
    hook calibrated on TU Delft thrust.exe data (source S7 of docs/aircraft-data.md); sqrt(T_static / T_SL) is the
    ratio of the speeds of sound. Thrust in N, sound speed in m/s.
    """
    c0, kmach, hook = data.tsfc_sea_level_static / A0, data.tsfc_mach_factor, data.tsfc_part_power_gain

    def fuel_flow(thrust, throttle, mach, sound_speed):
        idle_share = 1.0 - throttle if throttle < 1.0 else 0.0
        return c0 * (1.0 + kmach * mach) * sound_speed * (1.0 + hook * idle_share**1.5) * thrust

    return fuel_flow
