"""Design of the scheduled inner loops over an altitude-airspeed grid, and of the aircraft profile
that carries them (design time: numpy, scipy, python-control): at every node the plant (through
`design_plant`) is trimmed and linearized, the throttle and pitch loops are tuned on that model and
the pitch normalization matched (kept as the table `matched_pitch_gain`, which the path modes
fly) and checked (`decoupling`); the profile (`tecs_autopilot.profile`,
JSON) keeps the margins achieved, the stall table and the airframe's limits. The method and its
figures: the controller README, "The gain design (`tecs-cosim design-gains`)".
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from pathlib import Path

import control
import numpy as np
from threadpoolctl import threadpool_limits

from tecs_autopilot.numerics import bilinear
from tecs_autopilot.profile import FORMAT
from tecs_autopilot.schedule import GAIN_NAMES
from tecs_autopilot.signals import G0, PHYSICAL_RANGES, Limits, SensorLimits

from .decoupling import DEVIATION_TARGET, FACTOR_RANGE, decoupled_pitch_gain
from .design_plant import DesignPlant, IdentificationFailure, LocalDynamics, TrimFailure, isa
from .linearize import OUTPUTS

ALTITUDES = tuple(float(h) for h in range(0, 12001, 1000))  # [m]
AIRSPEEDS = tuple(float(v) for v in range(50, 251, 10))  # true airspeed [m/s]
STALL_ALTITUDES = tuple(float(h) for h in range(0, 20001, 1000))  # [m]

TARGET_CROSSOVER = 2.0  # open-loop crossover of both inner loops [rad/s]
SHORT_PERIOD_DAMPING = 0.7  # with the pitch-rate damper [1]
PITCH_PI_ZERO_RATIO = 4.0  # pitch PI zero = crossover / this
MIN_PHASE_MARGIN = 45.0  # [deg]
MIN_GAIN_MARGIN = 6.0  # [dB]
TECS_FREQUENCY = 0.125  # where the two energy channels' gains are matched [rad/s]
DECOUPLING_NUDGE = 0.001  # a design mass the plant cannot trim at moves this share of the range in [1]
# the autopilot parameters that belong to the airframe: a profile states them (defaults: the law's)
AIRFRAME_PARAMETERS = (
    "max_operating_mach",
    "mach_margin",
    "stall_margin",
    "elevator_min",
    "elevator_max",
    "max_elevator_rate",
    "max_spool_rate",
    "mass_tolerance",
)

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
    pitch_crossover: float  # open-loop crossover of the pitch loop [rad/s]
    # k_n matching the channels' loop gains, before `decoupling`: a table of the schedule, flown in
    # the path modes (PoECP, the altitude protection; `priority.pitch_normalization`) [1]
    matched_pitch_gain: float = math.nan
    # the +2 m/s step's worst altitude deviation predicted over the design masses, with pitch_gain [m]
    predicted_altitude_deviation: float = math.nan


def _crossover_gain(loop_at_unit_gain, omega: float) -> float:
    """The gain k that puts |k L(j omega)| = 1."""
    return 1.0 / abs(complex(loop_at_unit_gain(1j * omega)))


def _margins(loop) -> tuple[float, float]:
    gm, pm, _, _ = control.margin(loop)
    gm_db = 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    return float(pm), float(gm_db)


def _short_period_path(system: control.StateSpace, gains):
    """The short-period pole followed by continuity as the pitch-rate damper's gain goes through
    `gains` (elevator_command = k_q q, each k_q [s] in turn): at each gain the pole of the closed
    loop nearest to the previous one, from the open loop's fastest oscillatory pole (with more
    damping it meets the servo's pole and another pair becomes the fastest). Yields (k_q, pole),
    the open loop's (0.0, pole) first."""
    b, c = system.B[:, 0], system.C[_I["pitch_rate"]]
    pole = max((p for p in np.linalg.eigvals(system.A) if p.imag > 1e-9), key=abs)
    yield 0.0, pole
    for k_q in gains:
        candidates = np.linalg.eigvals(system.A + k_q * np.outer(b, c))
        pole = min(candidates, key=lambda p: abs(p - pole))
        yield k_q, pole


def short_period_pole(system: control.StateSpace, k_q: float, step: float = 0.005) -> complex:
    """The short-period pole with elevator_command = k_q q added (k_q [s]), followed by continuity
    from the open loop in equal steps of at most `step` [s] (`_short_period_path`)."""
    n = max(1, int(math.ceil(k_q / step)))
    *_, (_, pole) = _short_period_path(system, (k_q * i / n for i in range(1, n + 1)))
    return complex(pole.real, abs(pole.imag))


def short_period_damping(system: control.StateSpace, k_q: float) -> float:
    """Damping ratio of the short-period pole with the pitch-rate damper k_q."""
    pole = short_period_pole(system, k_q)
    return -pole.real / abs(pole)


def _damper_gain(system: control.StateSpace, step: float = 0.005) -> float:
    """Smallest K_q >= 0 giving the short period the target damping (continuation in steps of
    `step` [s], then linear interpolation between the two bracketing steps). Where the damping
    peaks below the target (fast and low, beyond the envelope, where the short period nears the
    servo), the K_q of the peak."""
    path = _short_period_path(system, itertools.accumulate(itertools.repeat(step), initial=step))
    k, pole = next(path)
    zeta = -pole.real / abs(pole)
    if zeta >= SHORT_PERIOD_DAMPING:
        return k
    for k_next, pole in path:
        new_zeta = -pole.real / abs(pole) if abs(pole.imag) > 1e-9 else 1.0
        if new_zeta >= SHORT_PERIOD_DAMPING:
            return k + step * (SHORT_PERIOD_DAMPING - zeta) / (new_zeta - zeta)
        if new_zeta <= zeta:
            return k
        k, zeta = k_next, new_zeta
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


def design_point(dynamics: LocalDynamics, mass: float) -> PointDesign:
    """Tune both inner loops on one linear model at a mass [kg].

    - throttle: a PI on the thrust error whose zero cancels the engine lag (the derivative gain of
      the paper's PID is zero: the engine is first order), its proportional gain set for the
      target crossover;
    - pitch: a pitch-rate damper K_q that gives the short period the target damping, then a PI on
      the pitch error with its zero a fixed factor below crossover and its gain set for the target
      crossover; the crossover is lowered in steps until the margins hold (phase >= 45 deg, gain
      >= 6 dB);
    - pitch normalization (`pitch_normalization`): the static gain that makes the pitch channel
      move gamma - V_dot/g per radian of pitch command as much as the thrust channel moves E_dot
      per unit of T_c/W, at the TECS core's frequency, so both energy channels have the same loop
      gain (the paper asks for identical dynamics of the two).
    """
    s = control.tf("s")
    system = dynamics.system
    # Throttle loop: T / throttle_command, PI zero at the engine pole (a first-order loop).
    engine_pole = dynamics.engine_pole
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
    gains["pitch_gain"] = pitch_normalization(system, gains, mass)
    return PointDesign(
        **gains,
        throttle_phase_margin=pm_t,
        throttle_gain_margin=gm_t,
        throttle_bandwidth=bandwidth_t,
        pitch_phase_margin=pm,
        pitch_gain_margin=gm,
        pitch_bandwidth=_bandwidth(loop_theta),
        short_period_damping=float(short_period_damping(system, k_q)),
        pitch_crossover=float(omega),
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


def pitch_normalization(system: control.StateSpace, gains: dict, mass: float) -> float:
    """|E_dot per T_c/W| / |(gamma - V_dot/g) per theta_c| at the TECS frequency (with gains), at a
    mass [kg]."""
    jw = 1j * TECS_FREQUENCY
    response = closed_inner_loops(system, gains, TECS_FREQUENCY)
    gamma, speed = response
    accel = jw * speed / G0
    energy_per_thrust = abs((gamma[1] + accel[1]) * mass * G0)  # per unit of T_c / W
    distribution_per_pitch = abs(gamma[0] - accel[0])
    return float(energy_per_thrust / distribution_per_pitch)


@dataclass(frozen=True)
class Grid:
    """Where the profile is designed: the schedule's nodes and the stall table's."""

    altitudes: tuple[float, ...] = ALTITUDES  # [m]
    airspeeds: tuple[float, ...] = AIRSPEEDS  # true airspeed [m/s]
    stall_altitudes: tuple[float, ...] = STALL_ALTITUDES  # [m]
    stall_masses: tuple[float, ...] | None = None  # [kg]; None: the plant's


@dataclass(frozen=True)
class Progress:
    """One designed point, for a progress report."""

    done: int
    total: int
    altitude: float  # [m]
    airspeed: float  # [m/s]
    status: str  # "trimmed", or why the point took another's gains
    design: PointDesign | None


_FIGURES = tuple(f.name for f in fields(PointDesign) if f.name not in GAIN_NAMES)
TRIMMED = "trimmed"


def design_node(
    plant: DesignPlant,
    altitude: float,
    airspeed: float,
    checked: Callable[[float], float | None],
    at_v_min: float | None = None,
) -> tuple[PointDesign | None, str, float]:
    """(design or None, status, max_thrust of the trim or 0) at one node: the inner loops at the
    reference mass, then k_n checked against the +2 m/s step (`decoupling`) at the design masses
    (the lightest, the reference and the heaviest, and the one flown at its protection minimum at
    the node's speed) whose flights the node's gains serve.

    Parameters
    ----------
    plant : DesignPlant
        The plant.
    altitude, airspeed : float
        The node [m], [m/s] (true airspeed).
    checked : callable
        The true airspeed [m/s] at which a mass [kg] is checked at this node (None: not checked).
    at_v_min : float, optional
        The mass whose protection minimum is the node's speed [kg] (`mass_at_protection_minimum`),
        checked there too; None: none in the mass range.
    """
    try:
        trim = plant.trim(altitude, airspeed, plant.reference_mass)
    except TrimFailure as error:
        return None, f"not trimmed ({error})", 0.0
    try:
        dynamics = plant.local_dynamics(trim)
    except IdentificationFailure as error:
        return None, f"not identified ({error})", trim.max_thrust
    status = TRIMMED if trim.throttle <= 1.0 else "beyond the thrust available (throttle > 1)"
    if dynamics.note:
        status += f"; {dynamics.note}"
    point = design_point(dynamics, plant.reference_mass)
    models = _checked_models(plant, altitude, checked, (dynamics.system, plant.reference_mass, airspeed))
    if at_v_min is not None:  # left out, as a design mass, if it does not trim or identify
        with contextlib.suppress(TrimFailure, IdentificationFailure):
            models.append((plant.local_dynamics(plant.trim(altitude, airspeed, at_v_min)).system, at_v_min, airspeed))
    if not models:  # no design mass flies with these gains: nothing to check
        return replace(point, matched_pitch_gain=point.pitch_gain), status, trim.max_thrust
    chosen = decoupled_pitch_gain(models, {n: getattr(point, n) for n in GAIN_NAMES})
    point = replace(
        point,
        pitch_gain=chosen.pitch_gain,
        matched_pitch_gain=point.pitch_gain,
        predicted_altitude_deviation=chosen.deviation,
    )
    return point, status, trim.max_thrust


def served_speeds(
    stall: dict, stall_margin: float, altitude: float, airspeed: float, above: float
) -> Callable[[float], float | None]:
    """Where a node's gains fly a mass: the true airspeed [m/s] at which `design_node` checks it,
    the node's speed or the mass's protection minimum if that lies between it and the next node
    up; None for a mass whose protection minimum is at or above the next node.

    Parameters
    ----------
    stall : dict
        The stall table (`stall_table`): altitudes [m], masses [kg], speeds [m/s].
    stall_margin : float
        V_min / V_s [1].
    altitude, airspeed : float
        The node [m], [m/s].
    above : float
        The next node's speed [m/s] (inf for the fastest).
    """

    def speed(mass: float) -> float | None:
        v_min = protection_minimum(stall, stall_margin, altitude, mass)
        return max(airspeed, v_min) if v_min < above else None

    return speed


def protection_minimum(stall: dict, stall_margin: float, altitude: float, mass: float) -> float:
    """The autopilot's V_min [m/s] at an altitude [m] and mass [kg], from a stall table
    (`stall_table`) and V_min / V_s `stall_margin` [1]."""
    return stall_margin * bilinear(stall["altitudes"], stall["masses"], stall["speeds"], altitude, mass)


def mass_at_protection_minimum(
    stall: dict, stall_margin: float, altitude: float, airspeed: float, mass_range: tuple[float, float]
) -> float | None:
    """The mass [kg] whose protection minimum at `altitude` [m] is `airspeed` [m/s] (bisection: V_min
    rises with the mass), or None if it lies outside `mass_range` [kg]: the mass a node is flown at
    at its protection minimum, the slowest it is flown at that speed."""
    lo, hi = mass_range
    if (
        not protection_minimum(stall, stall_margin, altitude, lo)
        <= airspeed
        <= protection_minimum(stall, stall_margin, altitude, hi)
    ):
        return None
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if protection_minimum(stall, stall_margin, altitude, mid) < airspeed:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _checked_models(plant: DesignPlant, altitude: float, checked: Callable, reference: tuple) -> list:
    """The linear models a node's k_n is checked on, (system, mass [kg], true airspeed [m/s]): at
    the lightest, the reference and the heaviest mass, each at the speed `checked` gives. Where a
    plant cannot trim at an end of its mass range (the Python model at its empty mass, with no
    fuel, has a singular trim Jacobian), DECOUPLING_NUDGE of the range further in; a mass that
    still does not trim or identify is left out."""
    lo, hi = plant.mass_range
    models = []
    for mass, inward in ((lo, 1.0), (plant.reference_mass, 0.0), (hi, -1.0)):
        for trial in (mass, mass + inward * DECOUPLING_NUDGE * (hi - lo)) if inward else (mass,):
            speed = checked(trial)
            if speed is None:
                break
            if trial == reference[1] and speed == reference[2]:
                models.append(reference)
                break
            try:
                models.append((plant.local_dynamics(plant.trim(altitude, speed, trial)).system, trial, speed))
                break
            except (TrimFailure, IdentificationFailure):
                continue
    return models


def _nearest(row: list, j: int):
    """The designed point of the row nearest to index j (the slower one on a tie)."""
    candidates = [k for k, p in enumerate(row) if p is not None]
    return row[min(candidates, key=lambda k: (abs(k - j), k))] if candidates else None


def design_schedule(
    plant: DesignPlant,
    grid: Grid = Grid(),
    name: str = "",
    description: str = "",
    parameters: dict[str, float] | None = None,
    progress: Callable[[Progress], None] | None = None,
) -> dict:
    """The aircraft profile of a plant: gains per (altitude, airspeed), the figures achieved, the
    stall speeds, the airframe's parameters (the law's defaults, then the plant's, then
    `parameters`).

    A node that cannot be trimmed or identified takes the gains of the nearest designed speed of
    its altitude (of the nearest altitude with one if none), and its status says why; ValueError
    if no node at all could be designed. Linear algebra runs on one thread: its matrices are small,
    and a threaded BLAS on a busy machine made one SVD of the identification 50 times slower.
    """
    with threadpool_limits(1):
        return _design_schedule(plant, grid, name, description, parameters, progress)


def _design_schedule(plant, grid, name, description, parameters, progress) -> dict:
    stall, stall_status = stall_table(plant, grid)
    margin = airframe_parameters(plant, parameters)["stall_margin"]

    rows: list[list[PointDesign | None]] = []
    status: list[list[str]] = []
    total = len(grid.altitudes) * len(grid.airspeeds)
    thrust = 0.0
    for altitude in grid.altitudes:
        row, row_status = [], []
        speeds = list(grid.airspeeds)
        for k, airspeed in enumerate(speeds):
            above = speeds[k + 1] if k + 1 < len(speeds) else math.inf
            checked = served_speeds(stall, margin, altitude, airspeed, above)
            at_v_min = mass_at_protection_minimum(stall, margin, altitude, airspeed, plant.mass_range)
            point, why, max_thrust = design_node(plant, altitude, airspeed, checked, at_v_min)
            thrust = max(thrust, max_thrust)
            row.append(point)
            row_status.append(why)
            if progress:
                progress(Progress(len(status) * len(grid.airspeeds) + len(row), total, altitude, airspeed, why, point))
        rows.append(row)
        status.append(row_status)
    designed = [i for i, row in enumerate(rows) if any(p is not None for p in row)]
    if not designed:
        raise ValueError(f"no node of the grid could be trimmed and identified: {status[0][0]}")
    filled = []
    for i, row in enumerate(rows):
        source = rows[min(designed, key=lambda k: (abs(k - i), k))]
        filled.append(
            [p if p is not None else _nearest(row if i in designed else source, j) for j, p in enumerate(row)]
        )
    for i, row in enumerate(status):
        for j, why in enumerate(row):
            if rows[i][j] is None:
                row[j] = f"{why}: gains of the nearest designed point"
    gains = {n: [[getattr(p, n) for p in row] for row in filled] for n in GAIN_NAMES}
    achieved = {n: [[_finite(getattr(p, n)) for p in row] for row in filled] for n in _FIGURES}
    lo, hi = plant.mass_range
    return {
        "format": FORMAT,
        "name": name,
        "description": description or f"{plant.name}; written by tecs-cosim design-gains",
        "plant": plant.name,
        "reference_mass": plant.reference_mass,
        "mass_range": [lo, hi],
        "parameters": airframe_parameters(plant, parameters),
        "physical_ranges": physical_ranges(hi, thrust),
        "targets": {
            "crossover_rad_s": TARGET_CROSSOVER,
            "short_period_damping": SHORT_PERIOD_DAMPING,
            "min_phase_margin_deg": MIN_PHASE_MARGIN,
            "min_gain_margin_db": MIN_GAIN_MARGIN,
            "tecs_frequency_rad_s": TECS_FREQUENCY,
            "airspeed_step_altitude_deviation_m": DEVIATION_TARGET,
            "pitch_gain_factor_range": list(FACTOR_RANGE),
        },
        "airspeeds": list(grid.airspeeds),
        "altitudes": list(grid.altitudes),
        "gains": gains,
        "achieved": achieved,
        "status": status,
        "stall": {**stall, "status": stall_status},
    }


def stall_table(plant: DesignPlant, grid: Grid) -> tuple[dict, list[list[str]]]:
    """The 1-g stall speeds per (mass, altitude), and per cell how it was found. Where the plant
    gives none (no level flight there), the speed of the nearest altitude that has one, scaled by
    the ISA density ratio (constant CL_max S); a mass at which it gives none at all is left out of
    the table and listed under "dropped" (ValueError if fewer than two masses are left)."""
    masses, speeds, status, dropped = [], [], [], []
    for mass in grid.stall_masses or plant.stall_masses:
        found = {}
        reasons = {}
        for h in grid.stall_altitudes:
            try:
                found[h] = plant.stall_speed(h, mass)
            except TrimFailure as error:
                reasons[h] = str(error)
        if not found:
            dropped.append({"mass": mass, "reason": f"no level trim at any altitude: {next(iter(reasons.values()))}"})
            continue
        masses.append(mass)
        row, row_status = [], []
        for h in grid.stall_altitudes:
            if h in found:
                row.append(found[h])
                row_status.append("found")
                continue
            near = min(found, key=lambda k: (abs(k - h), k))
            row.append(found[near] * math.sqrt(isa(near)[0] / isa(h)[0]))
            row_status.append(f"from {near:g} m by the ISA density ratio ({reasons[h]})")
        speeds.append(row)
        status.append(row_status)
    if len(masses) < 2:
        raise ValueError(f"the stall table needs two masses with a stall speed; left out: {dropped}")
    return {"masses": masses, "altitudes": list(grid.stall_altitudes), "speeds": speeds, "dropped": dropped}, status


def airframe_parameters(plant: DesignPlant, overrides: dict[str, float] | None = None) -> dict[str, float]:
    """The profile's parameters: the law's defaults of `AIRFRAME_PARAMETERS`, then what the plant
    knows of its airframe, then `overrides` (any autopilot limit or sensor bound)."""
    defaults = {**{f.name: getattr(Limits(), f.name) for f in fields(Limits)}}
    defaults.update({f.name: getattr(SensorLimits(), f.name) for f in fields(SensorLimits)})
    values = {n: defaults[n] for n in AIRFRAME_PARAMETERS}
    values.update(plant.airframe_parameters())
    for n, v in (overrides or {}).items():
        if n not in defaults:
            raise ValueError(f"{n} is not an autopilot limit or sensor bound ({', '.join(defaults)})")
        values[n] = float(v)
    return values


def physical_ranges(max_mass: float, max_thrust: float) -> dict[str, list[float]]:
    """The airframe's physical ranges of mass [kg] and thrust [N]: the law's defaults, widened to
    three times the heaviest mass and the largest max_thrust seen where the airframe needs it."""
    mass, thrust, maximum = PHYSICAL_RANGES["mass"], PHYSICAL_RANGES["thrust"], PHYSICAL_RANGES["max_thrust"]
    return {
        "mass": [mass[0], max(mass[1], 3.0 * max_mass)],
        "thrust": [min(thrust[0], -0.05 * max_thrust), max(thrust[1], 3.0 * max_thrust)],
        "max_thrust": [maximum[0], max(maximum[1], 3.0 * max_thrust)],
    }


def _finite(x: float) -> float | None:
    """JSON has no infinity: an infinite gain margin is written as null."""
    return x if math.isfinite(x) else None


def write_profile(table: dict, path: Path) -> None:
    """Write a profile as JSON (floats exact: they round-trip)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(table, indent=1) + "\n")
