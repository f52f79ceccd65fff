"""Linearization of the plant about a trim point (design time: numpy and python-control).

The linear model keeps the states that shape the response (u, w, q, theta, z and the two
actuator states); ground distance and fuel mass do not feed back on the short time scales of
interest and are left out. Inputs: elevator and throttle commands.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from citation_plant.data import AircraftData
from citation_plant.dynamics import STATE_NAMES, Dynamics
from citation_plant.trim import TrimPoint

LINEAR_STATES = ("u", "w", "q", "theta", "z", "elevator", "power")
INPUTS = ("elevator_command", "throttle_command")
OUTPUTS = ("true_airspeed", "angle_of_attack", "flight_path_angle", "pitch_angle", "pitch_rate", "altitude", "thrust")
_INDEX = [STATE_NAMES.index(n) for n in LINEAR_STATES]


@dataclass(frozen=True)
class Mode:
    """An oscillatory mode of the linear model."""

    natural_frequency: float  # [rad/s]
    damping_ratio: float  # [1]

    @property
    def period(self) -> float:
        """Damped period [s]."""
        return 2.0 * np.pi / (self.natural_frequency * np.sqrt(max(1e-12, 1.0 - self.damping_ratio**2)))


def _outputs(dynamics: Dynamics, s, inputs) -> np.ndarray:
    _, c = dynamics.evaluate(list(s), *inputs)
    return np.array(
        [c.true_airspeed, c.angle_of_attack, c.flight_path_angle, s[5], s[2], c.altitude, c.thrust], dtype=float
    )


def linearize(data: AircraftData, point: TrimPoint, relative_step: float = 1e-6) -> control.StateSpace:
    """Central-difference Jacobians of the nonlinear plant about a trim point, as a StateSpace.

    States `LINEAR_STATES`, inputs `INPUTS`, outputs `OUTPUTS`, all in SI units and radians.
    """
    zero_fuel, _ = data.zero_fuel_and_fuel(point.mass)
    dynamics = Dynamics(data, zero_fuel, fuel_burn=False)
    x0 = np.array(point.state, dtype=float)
    u0 = np.array([point.elevator, point.throttle])

    def f(x, u):
        return np.array(dynamics.derivative(list(x), u[0], u[1]))[_INDEX]

    def g(x, u):
        return _outputs(dynamics, x, u)

    n, m = len(_INDEX), 2
    a = np.zeros((n, n))
    b = np.zeros((n, m))
    c = np.zeros((len(OUTPUTS), n))
    d = np.zeros((len(OUTPUTS), m))
    for j, k in enumerate(_INDEX):
        h = relative_step * max(1.0, abs(x0[k]))
        xp, xm = x0.copy(), x0.copy()
        xp[k] += h
        xm[k] -= h
        a[:, j] = (f(xp, u0) - f(xm, u0)) / (2 * h)
        c[:, j] = (g(xp, u0) - g(xm, u0)) / (2 * h)
    for j in range(m):
        h = relative_step
        up, um = u0.copy(), u0.copy()
        up[j] += h
        um[j] -= h
        b[:, j] = (f(x0, up) - f(x0, um)) / (2 * h)
        d[:, j] = (g(x0, up) - g(x0, um)) / (2 * h)
    return control.ss(a, b, c, d, states=list(LINEAR_STATES), inputs=list(INPUTS), outputs=list(OUTPUTS))


def longitudinal_modes(system: control.StateSpace) -> tuple[Mode, Mode]:
    """Short-period and phugoid modes: the fastest and the slowest oscillatory pole pairs."""
    poles = [p for p in np.linalg.eigvals(system.A) if p.imag > 1e-9]
    if len(poles) < 2:
        raise ValueError(f"expected two oscillatory modes, found poles {np.linalg.eigvals(system.A)}")
    modes = sorted((Mode(abs(p), -p.real / abs(p)) for p in poles), key=lambda mode: mode.natural_frequency)
    return modes[-1], modes[0]
