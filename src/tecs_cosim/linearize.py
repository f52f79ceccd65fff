"""Linear models of a plant about a trim point (design time: numpy, scipy and python-control).

The names of the inputs and outputs every linear model of the design uses, the longitudinal modes
of a model, and the identification of a model from a plant's sampled pulse responses (the route of
a plant known only as an FMU): the Eigensystem Realization Algorithm (Juang and Pappa, 1985) on
the Markov parameters, then the exact inverse of the zero-order-hold discretization.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

INPUTS = ("elevator_command", "throttle_command")
OUTPUTS = ("true_airspeed", "angle_of_attack", "flight_path_angle", "pitch_angle", "pitch_rate", "altitude", "thrust")


@dataclass(frozen=True)
class Mode:
    """An oscillatory mode of the linear model."""

    natural_frequency: float  # [rad/s]
    damping_ratio: float  # [1]

    @property
    def period(self) -> float:
        """Damped period [s]."""
        return 2.0 * np.pi / (self.natural_frequency * np.sqrt(max(1e-12, 1.0 - self.damping_ratio**2)))


def longitudinal_modes(system: control.StateSpace) -> tuple[Mode, Mode]:
    """Short-period and phugoid modes: the fastest and the slowest oscillatory pole pairs."""
    poles = [p for p in np.linalg.eigvals(system.A) if p.imag > 1e-9]
    if len(poles) < 2:
        raise ValueError(f"expected two oscillatory modes, found poles {np.linalg.eigvals(system.A)}")
    modes = sorted((Mode(abs(p), -p.real / abs(p)) for p in poles), key=lambda mode: mode.natural_frequency)
    return modes[-1], modes[0]


def realize(
    markov: np.ndarray, sample_time: float, max_order: int, tolerance: float, fastest: float = 0.05
) -> tuple[control.StateSpace, np.ndarray]:
    """A continuous-time state-space model from sampled pulse responses (ERA).

    Parameters
    ----------
    markov : ndarray, shape (N, p, m)
        markov[k] = the outputs at t = (k + 1) sample_time after a unit pulse of each input held over
        the first sample (k = 0 .. N-1), deviations from trim, in the outputs' and inputs' units.
    sample_time : float
        The sample interval [s]; the inputs are held constant over each (zero-order hold).
    max_order : int
        Largest model order kept.
    tolerance : float
        Singular values of the (scaled) Hankel matrix below tolerance x the largest are noise: the
        order is the number above it (at most max_order).
    fastest : float
        A mode that decays to less than this share within one sample (a discrete eigenvalue below
        it in magnitude: at 0.1 s, a pole faster than ln(20) / 0.1 s = 30 rad/s) cannot be
        resolved at this sample rate; such eigenvalues, which noise and the plant's own internal
        rate put anywhere near zero (JSBSim's: -4e-8 to -0.012), are set to `fastest` (a real pole
        at ln(fastest) / sample_time, well above the inner loops' 2 rad/s).

    Returns
    -------
    (StateSpace, ndarray)
        The model (no direct feedthrough) and the Hankel matrix's singular values, largest first.

    Raises
    ------
    ValueError
        If the discrete model has an eigenvalue on the negative real axis or at zero (no
        continuous-time model samples to it), or the record is too short for the order.
    """
    n_samples, p, m = markov.shape
    # scale every output and input to unit peak: the SVD then weighs them alike
    y_scale = np.abs(markov).max(axis=(0, 2))
    u_scale = np.abs(markov).max(axis=(0, 1))
    y_scale[y_scale == 0.0] = 1.0
    u_scale[u_scale == 0.0] = 1.0
    scaled = markov / y_scale[None, :, None] / u_scale[None, None, :]
    rows = (n_samples - 1) // 2
    cols = n_samples - 1 - rows
    if min(rows, cols) < max_order:
        raise ValueError(f"{n_samples} samples are too few for a model of order {max_order}")
    h0 = np.block([[scaled[i + j] for j in range(cols)] for i in range(rows)])
    h1 = np.block([[scaled[i + j + 1] for j in range(cols)] for i in range(rows)])
    u, s, vt = np.linalg.svd(h0, full_matrices=False)
    order = int(min(max_order, np.count_nonzero(s > tolerance * s[0])))
    root = np.sqrt(s[:order])
    ad = (u[:, :order].T @ h1 @ vt[:order].T) / root[:, None] / root[None, :]
    bd = (root[:, None] * vt[:order, :m]) * u_scale[None, :]
    c = (u[:p, :order] * root[None, :]) * y_scale[:, None]
    ad = _resolvable(ad, fastest)
    # the exact inverse of the zero-order hold: expm([[A, B], [0, 0]] T) = [[Ad, Bd], [0, I]]
    eig = np.linalg.eigvals(ad)
    if np.any((np.abs(eig.imag) < 1e-9 * np.abs(eig)) & (eig.real <= 0.0)):
        raise ValueError(f"the identified discrete model has eigenvalues on the negative real axis: {eig}")
    aug = np.block([[ad, bd], [np.zeros((m, order)), np.eye(m)]])
    log = scipy.linalg.logm(aug) / sample_time
    a, b = np.real(log[:order, :order]), np.real(log[:order, order:])
    system = control.ss(a, b, c, np.zeros((p, m)), inputs=list(INPUTS), outputs=list(OUTPUTS))
    return system, s


def _resolvable(ad: np.ndarray, fastest: float) -> np.ndarray:
    """The discrete state matrix with the eigenvalues below `fastest` in magnitude set to it."""
    eig, vectors = np.linalg.eig(ad)
    fast = np.abs(eig) < fastest
    if not fast.any():
        return ad
    eig = np.where(fast, fastest, eig)
    return np.real(vectors @ np.diag(eig) @ np.linalg.inv(vectors))
