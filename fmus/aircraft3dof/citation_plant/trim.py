"""Trim: the angle of attack, elevator and throttle of steady flight (pure Python).

For a given altitude, true airspeed, mass and flight path angle, Newton's method drives the three
accelerations (du/dt, dw/dt, dq/dt) to zero with q = 0, theta = alpha + gamma and the actuators at
their commands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .aerodynamics import max_lift
from .atmosphere import density_and_sound_speed
from .data import AircraftData
from .dynamics import Dynamics


class TrimError(ValueError):
    """No steady flight exists (or none was found) at the requested condition."""


@dataclass(frozen=True)
class TrimPoint:
    """A trimmed flight condition and the state that realises it."""

    altitude: float  # [m]
    true_airspeed: float  # [m/s]
    mass: float  # [kg]
    flight_path_angle: float  # [rad]
    angle_of_attack: float  # [rad]
    elevator: float  # [rad]
    throttle: float  # [1]
    thrust: float  # [N]
    max_thrust: float  # [N]
    residual: float  # largest |acceleration| left, [m/s2] or [rad/s2]
    state: tuple  # plant state, see dynamics.STATE_NAMES


def _solve3(a: list[list[float]], b: list[float]) -> list[float]:
    """Solve a 3x3 linear system by Gaussian elimination with partial pivoting."""
    m = [row[:] + [bi] for row, bi in zip(a, b)]
    for col in range(3):
        pivot = max(range(col, 3), key=lambda r: abs(m[r][col]))
        if m[pivot][col] == 0.0:
            raise TrimError("singular trim Jacobian")
        m[col], m[pivot] = m[pivot], m[col]
        for r in range(col + 1, 3):
            f = m[r][col] / m[col][col]
            for c in range(col, 4):
                m[r][c] -= f * m[col][c]
    x = [0.0, 0.0, 0.0]
    for r in (2, 1, 0):
        x[r] = (m[r][3] - sum(m[r][c] * x[c] for c in range(r + 1, 3))) / m[r][r]
    return x


def trim(
    data: AircraftData,
    altitude: float,
    true_airspeed: float,
    mass: float,
    flight_path_angle: float = 0.0,
    throttle: float | None = None,
    within_limits: bool = True,
    tolerance: float = 1e-11,
    max_iterations: int = 50,
) -> TrimPoint:
    """Trim the aircraft in steady straight flight.

    Parameters
    ----------
    data : AircraftData
        The aircraft.
    altitude : float
        Geopotential altitude [m].
    true_airspeed : float
        True airspeed [m/s].
    mass : float
        Gross mass [kg]; split into zero-fuel and fuel mass by `AircraftData.zero_fuel_and_fuel`.
    flight_path_angle : float
        Flight path angle [rad], positive climbing; ignored when `throttle` is given.
    throttle : float, optional
        Throttle setting [1]. When given, the flight path angle is solved for instead (steady
        climb or descent at that throttle).
    within_limits : bool
        Refuse a trim whose elevator or throttle lies beyond its travel (default). Design tools
        that only need a linear model at a point beyond the thrust available pass False.

    Raises
    ------
    TrimError
        If Newton's method does not converge, or the solution needs an elevator beyond its
        limits, a throttle outside [0, 1] or an angle of attack past the stall.
    """
    zero_fuel, fuel = data.zero_fuel_and_fuel(mass)
    dynamics = Dynamics(data, zero_fuel, fuel_burn=False)
    v, z = true_airspeed, -altitude
    fixed_throttle = throttle

    def unknowns(x: list[float]) -> tuple[float, float, float, float]:
        """(alpha, elevator, throttle, gamma) from the three unknowns being solved for."""
        if fixed_throttle is None:
            return x[0], x[1], x[2], flight_path_angle
        return x[0], x[1], fixed_throttle, x[2]

    def state(x: list[float]) -> list[float]:
        alpha, elevator, throttle, gamma = unknowns(x)
        return [v * math.cos(alpha), v * math.sin(alpha), 0.0, 0.0, z, alpha + gamma, fuel, elevator, throttle]

    def residual(x: list[float]) -> list[float]:
        s = state(x)
        d = dynamics.derivative(s, s[7], s[8])
        return [d[0], d[1], d[2]]

    x = [0.05, 0.0, 0.5 if fixed_throttle is None else 0.0]
    r = residual(x)
    for _ in range(max_iterations):
        if max(abs(ri) for ri in r) < tolerance:
            break
        jac = [[0.0] * 3 for _ in range(3)]
        for j in range(3):
            step = 1e-7
            xp = x[:]
            xp[j] += step
            rp = residual(xp)
            for i in range(3):
                jac[i][j] = (rp[i] - r[i]) / step
        dx = _solve3(jac, [-ri for ri in r])
        x = [xi + dxi for xi, dxi in zip(x, dx)]
        if not all(math.isfinite(xi) for xi in x) or abs(x[0]) > 1.0:
            raise TrimError(f"trim diverged at h={altitude} m, V={true_airspeed} m/s, m={mass} kg")
        r = residual(x)
    res = max(abs(ri) for ri in r)
    if res > 1e3 * tolerance:
        raise TrimError(f"trim did not converge at h={altitude} m, V={v} m/s (residual {res:.3g})")

    alpha, elevator, throttle, gamma = unknowns(x)
    _, sound_speed = density_and_sound_speed(altitude)
    alpha_stall, _ = max_lift(data, v / sound_speed)
    if alpha > alpha_stall:
        raise TrimError(f"no trim below the stall at V={v} m/s, h={altitude} m (alpha {math.degrees(alpha):.1f} deg)")
    if within_limits and not data.elevator_min <= elevator <= data.elevator_max:
        raise TrimError(f"trim elevator {math.degrees(elevator):.2f} deg is beyond its limits")
    if within_limits and not 0.0 <= throttle <= 1.0:
        raise TrimError(f"trim throttle {throttle:.3f} is outside [0, 1] at h={altitude} m, V={v} m/s")
    s = state(x)
    _, condition = dynamics.evaluate(s, elevator, throttle)
    return TrimPoint(
        altitude=altitude,
        true_airspeed=v,
        mass=mass,
        flight_path_angle=gamma,
        angle_of_attack=alpha,
        elevator=elevator,
        throttle=throttle,
        thrust=condition.thrust,
        max_thrust=condition.max_thrust,
        residual=res,
        state=tuple(s),
    )
