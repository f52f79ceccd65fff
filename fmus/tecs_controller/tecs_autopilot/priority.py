"""Control priority at the thrust limits (paper section 4, Fig. 7; Lambregts' TECS).

When the thrust integrator sits at its upper clamp and the commanded flight path angle exceeds
the share K_ECP of the energy rate the aircraft achieves, Speed-on-Elevator Control Priority
(SoECP): the elevator holds the speed and the path takes what energy is left. At the lower clamp
(idle) with the path command below that share, Path-on-Elevator Control Priority (PoECP): the
elevator holds the path and limits the altitude undershoot, unless the speed reaches its upper
limit, where the elevator protects the speed again.

Each mode chooses the pitch channel's feedback and command; the factor 2 keeps its loop gain
(thrust fixed, a pitch change moves gamma and V_dot/g by equal and opposite amounts).
"""

from __future__ import annotations

from .signals import NORMAL, PATH_ON_ELEVATOR, SPEED_ON_ELEVATOR


def select_mode(
    thrust_at_max: bool,
    thrust_at_idle: bool,
    gamma_c: float,
    gamma: float,
    accel: float,
    k_ecp: float,
    overspeed: bool,
) -> int:
    """The priority mode for this step. accel is V_dot/g [1]."""
    available = k_ecp * (gamma + accel)
    if thrust_at_max and gamma_c > available:
        return SPEED_ON_ELEVATOR
    if thrust_at_idle and overspeed:
        return SPEED_ON_ELEVATOR
    if thrust_at_idle and gamma_c < available:
        return PATH_ON_ELEVATOR
    return NORMAL


def pitch_channel_signals(mode: int, gamma_c: float, accel_c: float, gamma: float, accel: float) -> tuple[float, float]:
    """(command, feedback) of the pitch channel in a mode."""
    if mode == SPEED_ON_ELEVATOR:
        return -2.0 * accel_c, -2.0 * accel
    if mode == PATH_ON_ELEVATOR:
        return 2.0 * gamma_c, 2.0 * gamma
    return gamma_c - accel_c, gamma - accel
