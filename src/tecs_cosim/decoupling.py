"""The pitch normalization checked against the paper's airspeed step (design time: numpy, scipy).

The inner-loop design sets the pitch normalization k_n so that both energy channels have the same
loop gain at the TECS core's frequency (`gain_design.pitch_normalization`). That matching is the
paper's rule, and at its point it meets the paper's first requirement (the altitude within 1.6 m
in a +2 m/s airspeed step) with 15 % to spare; away from it the two channels' slow dynamics differ
(the drag's rise with speed takes energy from the thrust channel at high speed, the lift's rise
with speed feeds the path at low speed), and the step's altitude deviation exceeds the
requirement at both ends of the speed range.

Here the paper's law (outer loop, TECS core, both inner loops, in its NORMAL mode) is closed
around a linear model at a mass and the +2 m/s step flown on it (`airspeed_step_deviation`,
within 0.03 m of the nonlinear flights measured at nodes). `decoupled_pitch_gain` keeps the matched k_n where
the predicted deviation at every design mass stays within DEVIATION_TARGET, and elsewhere moves it
(up or down, by a factor within FACTOR_RANGE) only as far as it takes to reach the target, or to
the smallest deviation the factor range allows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
from scipy.optimize import brentq, minimize_scalar

from tecs_autopilot.signals import G0, TecsGains

from .linearize import OUTPUTS

ALTITUDE_REQUIREMENT = 1.6  # the paper's: worst altitude deviation in the +2 m/s step [m]
SPEED_STEP = 2.0  # the paper's airspeed step [m/s]
DEVIATION_TARGET = 0.95 * ALTITUDE_REQUIREMENT  # 5 % margin: interpolation between nodes, the model [m]
FACTOR_RANGE = (0.25, 4.0)  # how far k_n may move from the matched value [1]
SCAN_STEPS = 4  # factors tried per octave before the crossing is refined [1]
HORIZON = 300.0  # the step's length, as the scenario's [s]
SAMPLE = 0.5  # the step response's sample time (the peak within 1e-4 m of a 0.2 s sampling's) [s]

_I = {name: i for i, name in enumerate(OUTPUTS)}
PAPER_GAINS = TecsGains()  # the paper's outer-loop and core gains


def paper_law_closed_loop(
    system: control.StateSpace, gains: dict, mass: float, speed: float, tecs: TecsGains = PAPER_GAINS
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The paper's law (NORMAL mode, no limit reached) closed around a linear model.

    States: the model's, then the integrals of the thrust channel, the pitch channel, the throttle
    loop and the pitch loop; inputs: the altitude and airspeed setpoints' changes [m], [m/s];
    outputs: `linearize.OUTPUTS`. The controller is the autopilot's (`tecs_autopilot`), with the
    measured airspeed rate the model's, taken in continuous time.

    Parameters
    ----------
    system : control.StateSpace
        The local dynamics (`design_plant.LocalDynamics.system`): inputs elevator [rad] and
        throttle [1] commands, outputs `linearize.OUTPUTS`, deviations from a level trim.
    gains : dict
        The inner-loop gains and k_n by `schedule.InnerGains` names.
    mass : float
        Mass [kg].
    speed : float
        The speed gamma_c divides by, max(V_c, V) [m/s].
    tecs : TecsGains
        The outer-loop and core gains (the paper's).
    """
    a, b, c, d = (np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D))
    if d.any():
        raise ValueError("the linear model has a direct feedthrough; the closed loop assumes none")
    nx, nz, nr = a.shape[0], 4, 2
    n = nx + nz + nr + 1  # the columns of every signal: x, the integrals, the setpoints, dV/dt
    x, z, r = np.eye(nx, n), np.eye(nz, n, nx), np.eye(nr, n, nx + nz)
    vdot = np.eye(1, n, n - 1)[0]

    def y(name: str) -> np.ndarray:
        return c[_I[name]] @ x

    gamma_c = tecs.k_h * (r[0] - y("altitude")) / speed
    accel_c = tecs.k_v * (r[1] - y("true_airspeed")) / G0
    energy_rate = vdot / G0 + y("flight_path_angle")
    distribution = y("flight_path_angle") - vdot / G0
    thrust_c = mass * G0 * (tecs.k_tp * energy_rate + z[0])
    pitch_c = gains["pitch_gain"] * (tecs.k_ep * distribution + z[1])
    throttle = gains["throttle_kp"] * (thrust_c - y("thrust")) + z[2]
    elevator = -(gains["pitch_kp"] * (pitch_c - y("pitch_angle")) + z[3]) + gains["pitch_kq"] * y("pitch_rate")
    state_rate = a @ x + b @ np.vstack([elevator, throttle])
    # dV/dt is measured: it is the model's, which depends on the commands, which depend on it
    measured = c[_I["true_airspeed"]] @ state_rate
    solved = measured / (1.0 - measured[-1])
    solved[-1] = 0.0
    integrals = np.vstack(
        [
            tecs.k_ti * (accel_c + gamma_c - energy_rate),
            tecs.k_ei * (gamma_c - accel_c - distribution),
            gains["throttle_ki"] * (thrust_c - y("thrust")),
            gains["pitch_ki"] * (pitch_c - y("pitch_angle")),
        ]
    )
    rows = np.vstack([state_rate, integrals])
    rows = rows[:, :-1] + np.outer(rows[:, -1], solved[:-1])
    return rows[:, : nx + nz], rows[:, nx + nz :], np.hstack([c, np.zeros((c.shape[0], nz))])


def step_peak(a: np.ndarray, b: np.ndarray, c: np.ndarray, step: tuple, output: str) -> float:
    """The largest |output| of a closed loop (`paper_law_closed_loop`) over HORIZON after a step of
    its inputs; inf if the loop is unstable.

    Parameters
    ----------
    a, b, c : numpy.ndarray
        The closed loop.
    step : tuple
        The setpoints' changes (altitude [m], airspeed [m/s]).
    output : str
        A name of `linearize.OUTPUTS`.
    """
    if np.linalg.eigvals(a).real.max() >= 0.0:
        return math.inf
    n = a.shape[0]
    augmented = np.zeros((n + b.shape[1], n + b.shape[1]))
    augmented[:n, :n], augmented[:n, n:] = a * SAMPLE, b * SAMPLE
    discrete = scipy.linalg.expm(augmented)
    transition, forced = discrete[:n, :n], discrete[:n, n:] @ np.asarray(step, dtype=float)
    row = c[_I[output]]
    state, peak = np.zeros(n), 0.0
    for _ in range(int(round(HORIZON / SAMPLE))):
        state = transition @ state + forced
        peak = max(peak, abs(float(row @ state)))
    return peak


def airspeed_step_deviation(system: control.StateSpace, gains: dict, mass: float, airspeed: float) -> float:
    """The worst altitude deviation [m] of the paper's +2 m/s step on a linear model (the paper's
    law, `paper_law_closed_loop`); inf if that loop is unstable.

    Parameters
    ----------
    system : control.StateSpace
        The local dynamics at a level trim.
    gains : dict
        The inner-loop gains and k_n.
    mass : float
        Mass [kg].
    airspeed : float
        The trim's true airspeed [m/s].
    """
    a, b, c = paper_law_closed_loop(system, gains, mass, airspeed + SPEED_STEP)
    return step_peak(a, b, c, (0.0, SPEED_STEP), "altitude")


@dataclass(frozen=True)
class Decoupling:
    """The pitch normalization chosen at a node, and the deviations predicted with it.

    Parameters
    ----------
    pitch_gain : float
        k_n [rad].
    factor : float
        k_n over the matched value [1].
    matched_deviation, deviation : float
        The worst predicted altitude deviation over the design masses in the +2 m/s step with the
        matched k_n and with `pitch_gain` [m].
    """

    pitch_gain: float
    factor: float
    matched_deviation: float
    deviation: float


def decoupled_pitch_gain(models: list[tuple[control.StateSpace, float, float]], gains: dict) -> Decoupling:
    """k_n at a node: the matched one (in `gains`) unless the +2 m/s step's predicted altitude
    deviation at some design mass exceeds DEVIATION_TARGET; then the nearest factor of it that
    meets the target (scanned SCAN_STEPS per octave outward, the crossing refined; where the target
    is met only inside a window narrower than the scan's step, the window's edge nearer the
    matched value), or, if none in FACTOR_RANGE does, the one with the smallest deviation.

    Parameters
    ----------
    models : list of (control.StateSpace, float, float)
        The linear models the node's gains serve: each with its mass [kg] and the true airspeed
        of its trim [m/s].
    gains : dict
        The node's inner-loop gains with the matched k_n, by `schedule.InnerGains` names.
    """
    matched = gains["pitch_gain"]

    def worst(log_factor: float) -> float:
        trial = dict(gains, pitch_gain=matched * math.exp(log_factor))
        return max(airspeed_step_deviation(system, trial, mass, speed) for system, mass, speed in models)

    def edge(failing: float, meeting: float) -> Decoupling:
        """The factor where the deviation crosses the target between two log factors."""
        found = brentq(lambda f: worst(f) - DEVIATION_TARGET, failing, meeting, xtol=1e-10)
        return Decoupling(matched * math.exp(found), math.exp(found), at_matched, worst(found))

    at_matched = worst(0.0)
    if at_matched <= DEVIATION_TARGET:
        return Decoupling(matched, 1.0, at_matched, at_matched)
    lo, hi = (math.log(f) for f in FACTOR_RANGE)
    octave = math.log(2.0) / SCAN_STEPS
    for k in range(1, int(max(-lo, hi) / octave) + 1):  # outward from the matched value, both ways
        for sign in (1.0, -1.0):
            log_factor = sign * k * octave
            if not lo <= log_factor <= hi:
                continue
            if worst(log_factor) <= DEVIATION_TARGET:
                return edge(sign * (k - 1) * octave, log_factor)
    best = minimize_scalar(worst, bounds=(lo, hi), method="bounded", options={"xatol": 1e-4})
    if best.fun <= DEVIATION_TARGET:
        # a window narrower than the scan's step (the masses pull k_n opposite ways): its edge
        # nearer the matched value lies between the minimum and the last scanned factor before it,
        # which fails (every scanned factor failed)
        return edge(math.copysign(math.ceil(abs(best.x) / octave - 1.0) * octave, best.x), best.x)
    return Decoupling(matched * math.exp(best.x), math.exp(best.x), at_matched, float(best.fun))
