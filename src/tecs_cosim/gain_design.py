"""Design of the scheduled inner loops (design time: numpy, scipy, python-control).

At every point of a grid over true airspeed and altitude the plant is trimmed in level flight at
the reference mass and linearized; the two inner loops are tuned on that linear model:

- throttle: a PI on the thrust error whose zero cancels the engine lag read off the linear model
  (the derivative gain of the paper's PID is zero: the engine is first order), its proportional
  gain set for the target crossover;
- pitch: a pitch-rate damper K_q that gives the short period the target damping, then a PI on the
  pitch error with its zero a fixed factor below crossover and its gain set for the target
  crossover; the crossover is lowered in steps until the margins hold (phase >= 45 deg, gain
  >= 6 dB);
- pitch normalization: the static gain that makes the pitch channel move gamma - V_dot/g per
  radian of pitch command as much as the thrust channel moves E_dot per unit of T_c/W, at the
  TECS core's frequency, so both energy channels have the same loop gain (the paper asks for
  identical dynamics of the two).

The result is a JSON table (see `tecs_autopilot.schedule`) committed in
`fmus/tecs_controller/gains/` and bundled into the FMU, with the margins and closed-loop figures
achieved at every point.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np

from citation_plant import CITATION_II, TrimError, trim
from citation_plant.atmosphere import G0
from citation_plant.data import AircraftData
from citation_plant.performance import stall_speed

from .linearize import LINEAR_STATES, OUTPUTS, linearize

REFERENCE_MASS = 6000.0  # [kg]
ALTITUDES = tuple(float(h) for h in range(0, 12001, 1000))  # [m]
AIRSPEEDS = tuple(float(v) for v in range(50, 251, 10))  # true airspeed [m/s]
STALL_MASSES = (4073.0, 5126.0, 6000.0, 6713.0)  # BEW, MZFW, mid, MTOW [kg]
STALL_ALTITUDES = tuple(float(h) for h in range(0, 20001, 1000))  # [m]

TARGET_CROSSOVER = 2.0  # open-loop crossover of both inner loops [rad/s]
SHORT_PERIOD_DAMPING = 0.7  # with the pitch-rate damper [1]
PITCH_PI_ZERO_RATIO = 4.0  # pitch PI zero = crossover / this
MIN_PHASE_MARGIN = 45.0  # [deg]
MIN_GAIN_MARGIN = 6.0  # [dB]
TECS_FREQUENCY = 0.125  # where the two energy channels' gains are matched [rad/s]

_I = {name: i for i, name in enumerate(OUTPUTS)}


@dataclass(frozen=True)
class PointDesign:
    """Inner-loop gains at one operating point and what they achieve."""

    throttle_kp: float  # [1/N]
    throttle_ki: float  # [1/(N s)]
    pitch_kp: float  # [rad/rad]
    pitch_ki: float  # [1/s]
    pitch_kq: float  # [s]
    pitch_gain: float  # [1]
    throttle_phase_margin: float  # [deg]
    throttle_gain_margin: float  # [dB], inf when the phase never reaches -180 deg
    throttle_bandwidth: float  # closed loop T/T_c, -3 dB [rad/s]
    pitch_phase_margin: float  # [deg]
    pitch_gain_margin: float  # [dB]
    pitch_bandwidth: float  # closed loop theta/theta_c, -3 dB [rad/s]
    short_period_damping: float  # with the damper [1]


def _crossover_gain(loop_at_unit_gain, omega: float) -> float:
    """The gain k that puts |k L(j omega)| = 1."""
    return 1.0 / abs(complex(loop_at_unit_gain(1j * omega)))


def _margins(loop) -> tuple[float, float]:
    gm, pm, _, _ = control.margin(loop)
    gm_db = 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    return float(pm), float(gm_db)


def short_period_pole(system: control.StateSpace, k_q: float, step: float = 0.005) -> complex:
    """The short-period pole with elevator_command = k_q q added, followed by continuity from the
    open loop (where it is the fastest oscillatory pole): with more damping it meets the servo's
    pole and another pair becomes the fastest."""
    b, c = system.B[:, 0], system.C[_I["pitch_rate"]]
    poles = [p for p in np.linalg.eigvals(system.A) if p.imag > 1e-9]
    pole = max(poles, key=abs)
    n = max(1, int(math.ceil(k_q / step)))
    for i in range(1, n + 1):
        candidates = np.linalg.eigvals(system.A + (k_q * i / n) * np.outer(b, c))
        pole = min(candidates, key=lambda p: abs(p - pole))
    return complex(pole.real, abs(pole.imag))


def short_period_damping(system: control.StateSpace, k_q: float) -> float:
    """Damping ratio of the short-period pole with the pitch-rate damper k_q."""
    pole = short_period_pole(system, k_q)
    return -pole.real / abs(pole)


def _damper_gain(system: control.StateSpace, step: float = 0.005) -> float:
    """Smallest K_q >= 0 giving the short period the target damping (continuation, then linear
    interpolation between the two bracketing steps). Where the damping peaks below the target
    (fast and low, beyond the envelope, where the short period nears the servo), the K_q of the
    peak."""
    b, c = system.B[:, 0], system.C[_I["pitch_rate"]]
    pole = max((p for p in np.linalg.eigvals(system.A) if p.imag > 1e-9), key=abs)
    zeta = -pole.real / abs(pole)
    k = 0.0
    while zeta < SHORT_PERIOD_DAMPING:
        candidates = np.linalg.eigvals(system.A + (k + step) * np.outer(b, c))
        pole = min(candidates, key=lambda p: abs(p - pole))
        new_zeta = -pole.real / abs(pole) if abs(pole.imag) > 1e-9 else 1.0
        if new_zeta >= SHORT_PERIOD_DAMPING:
            return k + step * (SHORT_PERIOD_DAMPING - zeta) / (new_zeta - zeta)
        if new_zeta <= zeta:
            return k
        k, zeta = k + step, new_zeta
    return k


def _pitch_loop(plant_theta, omega: float):
    """PI loop on theta with crossover omega and its zero PITCH_PI_ZERO_RATIO below: (loop, kp)."""
    s = control.tf("s")
    pi_shape = (s + omega / PITCH_PI_ZERO_RATIO) / s
    kp = _crossover_gain(pi_shape * plant_theta, omega)
    return kp * pi_shape * plant_theta, kp


_OMEGA = np.logspace(-2, 2, 3000)


def _bandwidth(loop, above: float = 0.5) -> float:
    """Closed-loop bandwidth [rad/s]: the first frequency above `above` at which |T| = |L / (1 + L)|
    falls below 1/sqrt(2). Starting above the phugoid keeps its dip (near 0.1 rad/s in the pitch
    loop) from being taken for the bandwidth."""
    omega = _OMEGA[np.greater_equal(_OMEGA, above)]
    response = np.asarray(loop(1j * omega)).ravel()
    below = np.nonzero(np.abs(response / (1.0 + response)) < 1.0 / math.sqrt(2.0))[0]
    return float(omega[below[0]]) if len(below) else float(omega[-1])


def design_point(system: control.StateSpace) -> PointDesign:
    """Tune both inner loops on one linear model (see the module docstring)."""
    s = control.tf("s")
    # Throttle loop: T / throttle_command, PI zero at the engine pole (a first-order loop).
    engine_pole = -system.A[LINEAR_STATES.index("power"), LINEAR_STATES.index("power")]
    plant_t = system[_I["thrust"], 1]
    pi_shape_t = (s + engine_pole) / s
    kp_t = _crossover_gain(pi_shape_t * plant_t, TARGET_CROSSOVER)
    loop_t = kp_t * pi_shape_t * plant_t
    pm_t, gm_t = _margins(loop_t)

    # Pitch loop: damper, then PI on theta; elevator = -(PI)(theta_c - theta) + k_q q. The same
    # crossover as the throttle loop (matched dynamics), lowered until the margins hold. Matching
    # the closed-loop -3 dB bandwidths instead is ill-conditioned here: with phase margins near
    # 90 deg, |T| stays close to 1/sqrt(2) over a wide band.
    bandwidth_t = _bandwidth(loop_t)
    k_q = _damper_gain(system)
    damped = control.feedback(system[:, 0], k_q * np.eye(1, len(OUTPUTS), _I["pitch_rate"]), sign=+1)
    plant_theta = -damped[_I["pitch_angle"], 0]
    omega = TARGET_CROSSOVER
    for _ in range(40):
        loop_theta, kp = _pitch_loop(plant_theta, omega)
        pm, gm = _margins(loop_theta)
        if pm >= MIN_PHASE_MARGIN and gm >= MIN_GAIN_MARGIN:
            break
        omega *= 0.9
    ki = kp * omega / PITCH_PI_ZERO_RATIO

    gains = {
        "throttle_kp": float(kp_t),
        "throttle_ki": float(kp_t * engine_pole),
        "pitch_kp": float(kp),
        "pitch_ki": float(ki),
        "pitch_kq": float(k_q),
    }
    gains["pitch_gain"] = pitch_normalization(system, gains)
    return PointDesign(
        **gains,
        throttle_phase_margin=pm_t,
        throttle_gain_margin=gm_t,
        throttle_bandwidth=bandwidth_t,
        pitch_phase_margin=pm,
        pitch_gain_margin=gm,
        pitch_bandwidth=_bandwidth(loop_theta),
        short_period_damping=float(short_period_damping(system, k_q)),
    )


def closed_inner_loops(system: control.StateSpace, gains: dict, omega: float) -> np.ndarray:
    """Frequency response at `omega` of [gamma, V] to [theta_c, T_c] with both inner loops closed.

    Solves u = K (r - y) at one frequency: elevator = -C_theta (theta_c - theta) + k_q q,
    throttle = C_T (T_c - T), y = G(j omega) u.
    """
    jw = 1j * omega
    g = np.asarray(system(jw)).reshape(len(OUTPUTS), 2)
    c_theta = gains["pitch_kp"] + gains["pitch_ki"] / jw
    c_t = gains["throttle_kp"] + gains["throttle_ki"] / jw
    # rows: elevator, throttle; u = M u + R r
    m = np.vstack([c_theta * g[_I["pitch_angle"]] + gains["pitch_kq"] * g[_I["pitch_rate"]], -c_t * g[_I["thrust"]]])
    r = np.array([[-c_theta, 0.0], [0.0, c_t]])
    u = np.linalg.solve(np.eye(2) - m, r)
    return g[[_I["flight_path_angle"], _I["true_airspeed"]]] @ u


def pitch_normalization(system: control.StateSpace, gains: dict) -> float:
    """|E_dot per T_c/W| / |(gamma - V_dot/g) per theta_c| at the TECS frequency (with gains)."""
    jw = 1j * TECS_FREQUENCY
    response = closed_inner_loops(system, gains, TECS_FREQUENCY)
    gamma, speed = response
    accel = jw * speed / G0
    energy_per_thrust = abs((gamma[1] + accel[1]) * REFERENCE_MASS * G0)  # per unit of T_c / W
    distribution_per_pitch = abs(gamma[0] - accel[0])
    return float(energy_per_thrust / distribution_per_pitch)


def _trim_for_design(data: AircraftData, altitude: float, airspeed: float):
    """Level trim at the reference mass; beyond the thrust available the throttle may exceed 1
    (the linear model is still needed to keep the table rectangular)."""
    return trim(data, altitude, airspeed, REFERENCE_MASS, within_limits=False)


def design_schedule(data: AircraftData = CITATION_II, progress=None) -> dict:
    """The whole table: gains per (altitude, airspeed), the figures achieved, stall speeds."""
    names = ("throttle_kp", "throttle_ki", "pitch_kp", "pitch_ki", "pitch_kq", "pitch_gain")
    figures = (
        "throttle_phase_margin",
        "throttle_gain_margin",
        "throttle_bandwidth",
        "pitch_phase_margin",
        "pitch_gain_margin",
        "pitch_bandwidth",
        "short_period_damping",
    )
    gains = {n: [] for n in names}
    achieved = {n: [] for n in figures}
    status = []
    for altitude in ALTITUDES:
        row: list[PointDesign | None] = []
        row_status = []
        for airspeed in AIRSPEEDS:
            if progress:
                progress()
            try:
                point = _trim_for_design(data, altitude, airspeed)
            except TrimError:
                row.append(None)
                row_status.append("below stall: gains of the slowest trimmable speed")
                continue
            row.append(design_point(linearize(data, point)))
            row_status.append("trimmed" if point.throttle <= 1.0 else "beyond the thrust available (throttle > 1)")
        first = next(p for p in row if p is not None)
        row = [p if p is not None else first for p in row]
        for n in names:
            gains[n].append([getattr(p, n) for p in row])
        for n in figures:
            achieved[n].append([_finite(getattr(p, n)) for p in row])
        status.append(row_status)
    stall = [[stall_speed(data, h, m) for h in STALL_ALTITUDES] for m in STALL_MASSES]
    return {
        "description": "TECS inner-loop gain schedule for the Citation II plant; written by tecs-cosim design-gains",
        "reference_mass": REFERENCE_MASS,
        "targets": {
            "crossover_rad_s": TARGET_CROSSOVER,
            "short_period_damping": SHORT_PERIOD_DAMPING,
            "min_phase_margin_deg": MIN_PHASE_MARGIN,
            "min_gain_margin_db": MIN_GAIN_MARGIN,
            "tecs_frequency_rad_s": TECS_FREQUENCY,
        },
        "airspeeds": list(AIRSPEEDS),
        "altitudes": list(ALTITUDES),
        "gains": gains,
        "achieved": achieved,
        "status": status,
        "stall": {"masses": list(STALL_MASSES), "altitudes": list(STALL_ALTITUDES), "speeds": stall},
    }


def _finite(x: float) -> float | None:
    """JSON has no infinity: an infinite gain margin is written as null."""
    return x if math.isfinite(x) else None


def write_schedule(table: dict, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(table, indent=1) + "\n")
