"""The paper's four cases (section 4) and an engine failure in a climb as co-simulation scenarios:
parameter sets and requirements.

Each scenario is a parameter set for the SSP system (component names `setpoints`, `autopilot`,
`aircraft`), a stop time, the requirement checks its results must pass, its plot (drawn by
`plots.py`) and any further figures of its results. `ssp.py` writes the parameter sets as .ssv
files and names the scenario in each package it packs, so that its runs are judged by these
requirements whatever the file is called.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass

import numpy as np

from citation_plant import CITATION_II
from citation_plant.aircraft import DEFAULT_AIRSPEED, DEFAULT_ALTITUDE, DEFAULT_MASS
from citation_plant.performance import climb_rate
from setpoint_program import ClimbSpeeds
from tecs_autopilot import PATH_ON_ELEVATOR, SPEED_ON_ELEVATOR, Limits

from .climb_design import CLIMB_TABLE_PATH, ideal_time_to_climb
from .stall_ratio import lowest_stall_ratio

STEP_TIME = 1.0  # the steps of the tuning cases start at 1 s [s]
CLIMB_TOP = 12000.0  # [m]
CLIMB_MEASURED_TO = CLIMB_TOP - 100.0  # the last 100 m are the altitude capture [m]
CLIMB_TIME_RATIO = 1.03  # at most this times the ideal minimum time to climb (issue 14 §2; it was 1.05) [1]


@dataclass(frozen=True)
class Requirement:
    """A scenario's requirement and the figure a run measured for it.

    Parameters
    ----------
    name : str
        What is required.
    value : float
        The measured figure, in `unit` (NaN: not measured, fails).
    limit : float
        The bound, in `unit`.
    comparison : str
        ``"<="`` or ``">="``: how `value` must compare with `limit`.
    unit : str
        The unit of `value` and `limit`.
    """

    name: str
    value: float
    limit: float
    comparison: str  # "<=" or ">="
    unit: str

    @property
    def passed(self) -> bool:
        """Whether the measured value is finite and within its limit."""
        if not math.isfinite(self.value):
            return False
        return bool(self.value <= self.limit if self.comparison == "<=" else self.value >= self.limit)

    def as_dict(self) -> dict:
        """The requirement as written to `<scenario>.json` (a value that is not finite as null)."""
        return {
            "name": self.name,
            "value": float(self.value) if math.isfinite(self.value) else None,
            "limit": float(self.limit),
            "comparison": self.comparison,
            "unit": self.unit,
            "passed": self.passed,
        }


def _no_figures(result) -> dict:
    return {}


@dataclass(frozen=True)
class Scenario:
    """One of the paper's cases.

    `requirements(result)` lists its requirements with their measured values; `plot(result, path,
    title)` draws its figure; `figures(result)` gives further figures of a complete run for its
    JSON summary (name -> value)."""

    name: str
    description: str
    stop_time: float  # [s]
    parameters: dict  # "component.variable" -> value
    requirements: Callable  # (Result) -> list[Requirement]
    figure: str  # which of the paper's figures the plot reproduces
    plot: Callable  # (Result, Path, title) -> None
    figures: Callable = _no_figures  # (Result) -> dict
    plant: str = "Aircraft3DoF"  # the plant FMU's model (a model of contract.FMUS)
    profile: str | None = None  # the aircraft profile the autopilot is built with (None: the default FMU's)
    judged_from: float = 0.0  # the shortest run its requirements judge: their windows end there [s]

    @property
    def title(self) -> str:
        """The title of its plot."""
        return f"{self.name}: {self.description}"

    def unjudgeable(self, result) -> str:
        """Why its requirements cannot judge the complete run `result` ("" if they can): a run
        shorter than their windows (`judged_from`)."""
        end = float(result["time"][-1])
        if end < self.judged_from - 1e-9:
            return f"the requirements of {self.name} judge runs of at least {self.judged_from:g} s, not of {end:g} s"
        return ""


def _plot_step(result, path, title: str) -> None:
    from .plots import plot_step

    plot_step(result, path, title)


def _plot_climb(result, path, title: str) -> None:
    from .plant_performance import flight_envelope
    from .plant_python import PythonModelPlant
    from .plots import plot_climb

    plot_climb(result, flight_envelope(PythonModelPlant(), float(result["aircraft.mass"].mean())), path, title)


def _plot_resilience(result, path, title: str) -> None:
    from .plots import plot_resilience

    plot_resilience(result, path, title)


def settling_time(t: np.ndarray, y: np.ndarray, target: float, band: float, start: float) -> float:
    """Time after `start` from which |y - target| <= band to the end (inf if not settled)."""
    outside = np.nonzero(np.abs(y - target) > band)[0]
    if len(outside) == 0:
        return 0.0
    last = outside[-1]
    return math.inf if last == len(t) - 1 else float(t[last + 1] - start)


STALL_TOLERANCE = 0.05  # how far below the autopilot's stall margin a transient may go [1]


def _envelope_requirements(result) -> list[Requirement]:
    """Never below the stall margin, never above M_MO."""
    ratio, _ = lowest_stall_ratio(result)
    return [
        Requirement("lowest airspeed / 1-g stall speed", ratio, Limits().stall_margin - STALL_TOLERANCE, ">=", "1"),
        Requirement("highest Mach number", float(result["aircraft.mach"].max()), 0.72, "<=", "1"),
    ]


def _step_requirements(stepped: str, held: str, step: float, limit: float, unit: str):
    """Requirements of a tuning step: the held variable stays within `limit` of trim, the stepped
    one settles within 5 % of the step before the last 30 s. Both are relative to the run's own trim
    (the held variable's value at t = 0, the stepped one's final setpoint), so that they hold for a
    run moved to another trim point with `--set` (the campaigns do that)."""
    names = {"altitude": "aircraft.altitude", "airspeed": "aircraft.true_airspeed"}

    def requirements(result) -> list[Requirement]:
        t, y, x = result["time"], result[names[stepped]], result[names[held]]
        target = float(result[f"setpoints.{stepped}_setpoint"][-1])
        settling = settling_time(t, y, target, 0.05 * step, STEP_TIME)
        return [
            Requirement(f"worst {held} deviation from trim", float(np.abs(x - x[0]).max()), limit, "<=", unit),
            Requirement(f"{stepped} settling time (5 % of the step)", settling, t[-1] - STEP_TIME - 30.0, "<=", "s"),
        ]

    return requirements


def climb_figures(result) -> dict:
    """Time to climb to CLIMB_MEASURED_TO and the ideal minimum time of the same plant."""
    t, h, m = result["time"], result["aircraft.altitude"], result["aircraft.mass"]
    reached = np.nonzero(h >= CLIMB_MEASURED_TO)[0]
    flown = float(t[reached[0]]) if len(reached) else math.inf
    upto = reached[0] + 1 if len(reached) else len(h)
    if len(reached):
        from .plant_python import PythonModelPlant

        ideal = ideal_time_to_climb(PythonModelPlant(), h[:upto], m[:upto], CLIMB_MEASURED_TO)
    else:
        ideal = math.nan
    return {"time_to_climb": flown, "ideal_time_to_climb": ideal}


def _max_climb_requirements(result) -> list[Requirement]:
    figures = climb_figures(result)
    ratio = figures["time_to_climb"] / figures["ideal_time_to_climb"]
    burnt = float(result["aircraft.mass"][0] - result["aircraft.mass"][-1])
    return [
        Requirement(
            f"time to climb to {CLIMB_MEASURED_TO:.0f} m", figures["time_to_climb"], result["time"][-1], "<=", "s"
        ),
        Requirement("time to climb / ideal minimum time to climb", ratio, CLIMB_TIME_RATIO, "<=", "1"),
        Requirement("fuel burnt in the climb", burnt, 1.0, ">=", "kg"),
        *_envelope_requirements(result),
    ]


# The resilience sequence (paper Fig. 7). It starts at 3000 m / 130 m/s rather than at the tuning
# point: at 7000 m / Mach 0.54 the thrust left for climbing while accelerating is so small that
# speed priority would hold the aircraft nearly level for the whole climb.
RESILIENCE_START = (3000.0, 130.0)  # altitude [m], true airspeed [m/s]
RESILIENCE_PHASES = {  # name: (start [s], altitude setpoint [m], airspeed setpoint [m/s])
    "accelerated climb": (10.0, 4000.0, 150.0),
    "steep climb while accelerating": (250.0, 6000.0, 165.0),
    "constant-airspeed descent": (800.0, 4500.0, 165.0),
    "steep descent while decelerating": (1100.0, 2000.0, 140.0),
}
RESILIENCE_END = 1500.0
UNDERSHOOT_LIMIT = 30.0  # [m]; see the README (PoECP holds the path while thrust is at idle)


def _phase_mask(t: np.ndarray, phase: str) -> np.ndarray:
    starts = sorted(v[0] for v in RESILIENCE_PHASES.values())
    start = RESILIENCE_PHASES[phase][0]
    later = [s for s in starts if s > start]
    end = later[0] if later else RESILIENCE_END
    return (t >= start) & (t < end)


def _resilience_requirements(result) -> list[Requirement]:
    t = result["time"]
    prio = result["autopilot.control_priority"]
    limited = result["autopilot.thrust_limited"] > 0.5
    throttle = result["aircraft.throttle"]
    climb = _phase_mask(t, "steep climb while accelerating")
    descent = _phase_mask(t, "steep descent while decelerating")
    soecp_at_max = float(np.sum((prio == SPEED_ON_ELEVATOR) & limited & (throttle > 0.95) & climb) * (t[1] - t[0]))
    poecp_at_idle = float(np.sum((prio == PATH_ON_ELEVATOR) & limited & (throttle < 0.05) & descent) * (t[1] - t[0]))
    final = RESILIENCE_PHASES["steep descent while decelerating"][1]
    undershoot = float(final - result["aircraft.altitude"][descent].min())
    return [
        Requirement("SoECP with thrust at maximum in the steep climb", soecp_at_max, 10.0, ">=", "s"),
        Requirement("PoECP with thrust at idle in the steep descent", poecp_at_idle, 10.0, ">=", "s"),
        Requirement("altitude undershoot at the end of the descent", undershoot, UNDERSHOOT_LIMIT, "<=", "m"),
        *_envelope_requirements(result),
    ]


# The engine failure in a climb (issue 13 §1): from 1000 m / 100 m/s the aircraft climbs to 3000 m,
# one engine fails 40 s into the climb. SoECP must hold the speed and the climb fall to the steady
# climb of one engine at full throttle.
ENGINE_FAILURE_START = (1000.0, 100.0, DEFAULT_MASS)  # altitude [m], true airspeed [m/s], mass [kg]
ENGINE_FAILURE_TOP = 3000.0  # [m]
ENGINE_FAILURE_TIME = 40.0  # [s]
ENGINE_FAILURE_END = 900.0  # [s]
ENGINE_FAILURE_RECOVERY = 120.0  # the airspeed is back within 1 m/s of its setpoint this long after the failure [s]
ENGINE_FAILURE_SPEED_LOSS = 0.1  # the largest airspeed loss after the failure, share of the setpoint [1]
ENGINE_FAILURE_CLIMB = 0.05  # climb rate within this share of one engine's steady climb rate [1]


def _engine_failure_phase(result) -> np.ndarray:
    """The one-engine climb, recovered: from ENGINE_FAILURE_RECOVERY after the failure until the
    altitude capture (the last 100 m)."""
    t, h = result["time"], result["aircraft.altitude"]
    return (t >= ENGINE_FAILURE_TIME + ENGINE_FAILURE_RECOVERY) & (h < ENGINE_FAILURE_TOP - 100.0)


def engine_failure_figures(result) -> dict:
    """The flown climb rate against the steady climb rate of one engine at full throttle at the same
    altitude, airspeed and mass (`performance.climb_rate`), every 1 s of the recovered one-engine
    climb: the worst ratio either side, and the largest airspeed loss after the failure [m/s]."""
    from dataclasses import replace

    t = result["time"]
    one = replace(CITATION_II, engines_operating=1)
    phase = np.nonzero(_engine_failure_phase(result))[0]
    every = max(1, int(round(1.0 / (t[1] - t[0]))))
    ratios = [
        result["aircraft.climb_rate"][i]
        / climb_rate(
            one, result["aircraft.altitude"][i], result["aircraft.true_airspeed"][i], result["aircraft.mass"][i]
        )
        for i in phase[::every]
    ]
    after = t >= ENGINE_FAILURE_TIME
    loss = float(np.max(result["setpoints.airspeed_setpoint"][after] - result["aircraft.true_airspeed"][after]))
    return {
        "lowest_climb_ratio": min(ratios) if ratios else math.nan,
        "highest_climb_ratio": max(ratios) if ratios else math.nan,
        "one_engine_climb_samples": len(ratios),
        "airspeed_loss": loss,
    }


def _engine_failure_requirements(result) -> list[Requirement]:
    t, v = result["time"], result["aircraft.true_airspeed"]
    target = result["setpoints.airspeed_setpoint"]
    figures = engine_failure_figures(result)
    phase = _engine_failure_phase(result)
    soecp = (result["autopilot.control_priority"] == SPEED_ON_ELEVATOR) & (result["autopilot.thrust_limited"] > 0.5)
    share = float(soecp[phase].mean()) if phase.any() else math.nan
    recovered = t >= ENGINE_FAILURE_TIME + ENGINE_FAILURE_RECOVERY
    settled = float(np.abs(v - target)[recovered].max())
    final = float(abs(result["aircraft.altitude"][-1] - ENGINE_FAILURE_TOP))
    worst_climb = max(1.0 - figures["lowest_climb_ratio"], figures["highest_climb_ratio"] - 1.0)
    return [
        Requirement(
            "largest airspeed loss after the failure / setpoint",
            figures["airspeed_loss"] / ENGINE_FAILURE_START[1],
            ENGINE_FAILURE_SPEED_LOSS,
            "<=",
            "1",
        ),
        Requirement(
            f"worst airspeed deviation from {ENGINE_FAILURE_RECOVERY:.0f} s after the failure",
            settled,
            1.0,
            "<=",
            "m/s",
        ),
        Requirement("SoECP with thrust at maximum in the one-engine climb (share)", share, 0.95, ">=", "1"),
        Requirement(
            "worst climb rate / one engine's steady climb rate, off 1", worst_climb, ENGINE_FAILURE_CLIMB, "<=", "1"
        ),
        Requirement("altitude at the end from the setpoint", final, 2.0, "<=", "m"),
        # the failure is the aircraft's, not a sensor's: the monitor must not take it for one
        Requirement(
            "samples with a sensor fault flagged", float(np.sum(result["autopilot.sensor_fault"] != 0)), 0.0, "<=", "1"
        ),
        *_envelope_requirements(result),
    ]


def _engine_failure_parameters() -> dict:
    altitude, airspeed, mass = ENGINE_FAILURE_START
    return _trim_point(altitude, airspeed, mass, **{"aircraft.engine_failure_time": ENGINE_FAILURE_TIME}) | _step(
        "altitude", 1, STEP_TIME, ENGINE_FAILURE_TOP
    )


def _step(channel: str, k: int, time: float, value: float, ramp: float = 0.0) -> dict:
    return {
        f"setpoints.{channel}_time_{k}": time,
        f"setpoints.{channel}_value_{k}": value,
        f"setpoints.{channel}_ramp_{k}": ramp,
    }


def _trim_point(altitude=DEFAULT_ALTITUDE, airspeed=DEFAULT_AIRSPEED, mass=DEFAULT_MASS, **extra) -> dict:
    return {
        "aircraft.initial_altitude": altitude,
        "aircraft.initial_airspeed": airspeed,
        "aircraft.initial_mass": mass,
        "setpoints.altitude_initial": altitude,
        "setpoints.airspeed_initial": airspeed,
        **extra,
    }


def _max_climb_parameters() -> dict:
    """From sea level, trimmed in a steady climb at the best-climb speed just under full throttle."""
    v = ClimbSpeeds.load(CLIMB_TABLE_PATH).speed(0.0, DEFAULT_MASS)
    gamma = 0.98 * math.asin(climb_rate(CITATION_II, 0.0, v, DEFAULT_MASS) / v)
    return {
        **_trim_point(0.0, v, DEFAULT_MASS),
        "aircraft.initial_flight_path_angle": gamma,
        "aircraft.fuel_burn": True,
        "setpoints.climb_mode": True,
        "setpoints.altitude_initial": CLIMB_TOP,
        # the sea-level climb angle (0.18 rad) exceeds the default path limit (0.15 rad): lift it so
        # that the climb is flown on speed priority, at the best-climb speed, with all the energy
        "autopilot.max_flight_path_angle": 0.3,
    }


def _resilience_parameters() -> dict:
    parameters = _trim_point(*RESILIENCE_START)
    for k, (start, altitude, airspeed) in enumerate(RESILIENCE_PHASES.values(), start=1):
        parameters |= _step("altitude", k, start, altitude) | _step("airspeed", k, start, airspeed)
    return parameters


# The JSBSim jets' reference points: 7000 m, the mass their aircraft profile was designed at and a
# cruise speed of the type there: aircraft -> (true airspeed [m/s], mass [kg]).
JET_ALTITUDE = 7000.0  # [m]
JET_REFERENCES = {"global5000": (200.0, 32000.0), "737": (210.0, 48000.0)}


def _jet_steps(jet: str) -> tuple[Scenario, ...]:
    """The paper's two tuning steps flown by JSBSimAircraft as `jet` at its reference point, with
    an autopilot built from the jet's own aircraft profile; judged by the paper's requirements."""
    airspeed, mass = JET_REFERENCES[jet]
    where = f"at {JET_ALTITUDE:.0f} m / {airspeed:g} m/s, {mass / 1000:g} t, its own profile"
    trim = _trim_point(JET_ALTITUDE, airspeed, mass) | {"aircraft.aircraft": jet}
    return (
        Scenario(
            f"{jet}-airspeed-step",
            f"JSBSim {jet}: +2 m/s airspeed step {where} (the paper's Fig. 4 case, left)",
            300.0,
            trim | _step("airspeed", 1, STEP_TIME, airspeed + 2.0),
            _step_requirements("airspeed", "altitude", 2.0, 1.6, "m"),
            "Fig. 4",
            _plot_step,
            plant="JSBSimAircraft",
            profile=jet,
        ),
        Scenario(
            f"{jet}-altitude-step",
            f"JSBSim {jet}: +10 m altitude step {where} (the paper's Fig. 4 case, right)",
            300.0,
            trim | _step("altitude", 1, STEP_TIME, JET_ALTITUDE + 10.0),
            _step_requirements("altitude", "airspeed", 10.0, 0.2, "m/s"),
            "Fig. 4",
            _plot_step,
            plant="JSBSimAircraft",
            profile=jet,
        ),
    )


@functools.cache
def _scenarios() -> dict[str, Scenario]:
    """The scenarios by name, made on first use: max-climb's start reads the climb table and trims
    the plant, which importing this module must not do."""
    made = (
        Scenario(
            "airspeed-step",
            "+2 m/s airspeed step at 7000 m / Mach 0.54, altitude setpoint fixed (paper Fig. 4, left)",
            300.0,
            _trim_point() | _step("airspeed", 1, STEP_TIME, DEFAULT_AIRSPEED + 2.0),
            _step_requirements("airspeed", "altitude", 2.0, 1.6, "m"),
            "Fig. 4",
            _plot_step,
        ),
        Scenario(
            "altitude-step",
            "+10 m altitude step at 7000 m / Mach 0.54, airspeed setpoint fixed (paper Fig. 4, right)",
            300.0,
            _trim_point() | _step("altitude", 1, STEP_TIME, DEFAULT_ALTITUDE + 10.0),
            _step_requirements("altitude", "airspeed", 10.0, 0.2, "m/s"),
            "Fig. 4",
            _plot_step,
        ),
        Scenario(
            "max-climb",
            "sea level to 12 km at the best rate of climb, with fuel burn (paper Figs. 5 and 6)",
            2100.0,
            _max_climb_parameters(),
            _max_climb_requirements,
            "Figs. 5 and 6",
            _plot_climb,
            climb_figures,
        ),
        Scenario(
            "resilience",
            "anomalous setpoint sequence: thrust saturation, SoECP and PoECP (paper Fig. 7)",
            RESILIENCE_END,
            _resilience_parameters(),
            _resilience_requirements,
            "Fig. 7",
            _plot_resilience,
            judged_from=RESILIENCE_END,  # the four phases, the last one's undershoot
        ),
        Scenario(
            "engine-failure",
            "climb from 1000 m to 3000 m at 100 m/s, one engine fails at 40 s: SoECP holds the speed",
            ENGINE_FAILURE_END,
            _engine_failure_parameters(),
            _engine_failure_requirements,
            "none",
            _plot_resilience,
            engine_failure_figures,
            judged_from=ENGINE_FAILURE_END,  # the recovered climb and the altitude at the end
        ),
        *(step for jet in JET_REFERENCES for step in _jet_steps(jet)),
    )
    return {s.name: s for s in made}


class _Scenarios(Mapping):
    """A read-only mapping name -> Scenario whose scenarios are made the first time it is read."""

    def __getitem__(self, name: str) -> Scenario:
        return _scenarios()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(_scenarios())

    def __len__(self) -> int:
        return len(_scenarios())


SCENARIOS: Mapping[str, Scenario] = _Scenarios()
