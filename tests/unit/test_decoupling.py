"""The +2 m/s step predicted on a node's linear model with the paper's law in the loop
(`decoupling.py`), against the nonlinear flight, and the pitch normalization chosen from it."""

import json

import numpy as np
import pytest

from citation_plant import Aircraft
from citation_plant.data import CITATION_II
from citation_plant.performance import stall_speed
from tecs_autopilot import GainSchedule, Setpoint
from tecs_cosim import decoupling
from tecs_cosim.closed_loop import PROFILE_PATH, fly
from tecs_cosim.plant_python import PythonModelPlant

TABLE = json.loads(PROFILE_PATH.read_text())
SCHEDULE = GainSchedule(TABLE)
PLANT = PythonModelPlant()


def _matched(altitude, airspeed):
    """k_n of a node before the step's check."""
    i, j = TABLE["altitudes"].index(altitude), TABLE["airspeeds"].index(airspeed)
    return TABLE["gains"]["matched_pitch_gain"][i][j]


def _flown(altitude, airspeed, mass, schedule=SCHEDULE):
    trace = fly(
        Aircraft(altitude=altitude, true_airspeed=airspeed, mass=mass),
        lambda t: Setpoint(altitude, airspeed + 2.0 if t >= 1.0 else airspeed),
        300.0,
        schedule=schedule,
    )
    assert trace.autopilot["priority"].max() == 0  # NORMAL throughout: what the prediction models
    return float(np.abs(trace.plant["altitude"] - altitude).max())


def _predicted(altitude, airspeed, mass, schedule=SCHEDULE):
    dynamics = PLANT.local_dynamics(PLANT.trim(altitude, airspeed, mass))
    gains = schedule.at(airspeed, altitude)._asdict()
    return decoupling.airspeed_step_deviation(dynamics.system, gains, mass, airspeed)


@pytest.mark.parametrize(
    "altitude, airspeed, mass",
    [(7000.0, 168.6276827937255, 6000.0), (100.0, 168.0, 4500.0), (12000.0, "v_min", 6000.0)],
    ids=["papers-point", "fast-and-light", "v_min-at-12-km"],
)
def test_the_linear_prediction_is_the_flight(altitude, airspeed, mass):
    """Measured with the committed profile: flown 1.364 / 1.437 / 1.488 m, predicted 1.364 / 1.449 /
    1.504 m (with the matched k_n everywhere: flown 1.364 / 1.742 / 1.972 m, predicted 1.364 /
    1.739 / 1.996 m). 0.03 m allows about twice the largest difference (0.016 m); between nodes
    whose k_n differ much the flight's gains move with its speed, which the prediction holds
    fixed."""
    if airspeed == "v_min":
        airspeed = 1.3 * stall_speed(CITATION_II, altitude, mass)
    flown, predicted = _flown(altitude, airspeed, mass), _predicted(altitude, airspeed, mass)
    print(f"\n{altitude:g} m, {airspeed:.1f} m/s, {mass:g} kg: flown {flown:.3f} m, predicted {predicted:.3f} m")
    assert predicted == pytest.approx(flown, abs=0.03)  # the docstring's: twice the largest difference, 0.016 m


def test_the_matched_normalization_is_kept_where_the_step_meets_its_target():
    dynamics = PLANT.local_dynamics(PLANT.trim(7000.0, 170.0, 6000.0))
    gains = SCHEDULE.at(170.0, 7000.0)._asdict()
    chosen = decoupling.decoupled_pitch_gain([(dynamics.system, 6000.0, 170.0)], gains)
    assert chosen.factor == 1.0 and chosen.pitch_gain == gains["pitch_gain"]
    assert chosen.deviation == chosen.matched_deviation <= decoupling.DEVIATION_TARGET


@pytest.mark.parametrize("altitude, airspeed, way", [(12000.0, 130.0, "up"), (0.0, 170.0, "down")])
def test_the_normalization_moves_as_far_as_the_target_needs(altitude, airspeed, way):
    """Slow and high: the lift's rise with speed feeds the path, the pitch channel needs more gain;
    fast and low: the drag's rise starves the thrust channel, the pitch channel needs less."""
    masses = (4500.0, 6000.0, 6713.0)
    models = [(PLANT.local_dynamics(PLANT.trim(altitude, airspeed, m)).system, m, airspeed) for m in masses]
    gains = SCHEDULE.at(airspeed, altitude)._asdict()
    gains["pitch_gain"] = _matched(altitude, airspeed)
    chosen = decoupling.decoupled_pitch_gain(models, gains)
    assert chosen.matched_deviation > decoupling.DEVIATION_TARGET
    assert (chosen.factor > 1.0) if way == "up" else (chosen.factor < 1.0)  # 1: the matched k_n, unmoved
    # brentq's xtol 1e-10 on the log factor: measured 3.9e-12 m; 1e-6 m (was 1e-3 m)
    assert chosen.deviation == pytest.approx(decoupling.DEVIATION_TARGET, abs=1e-6)
    moved = dict(gains, pitch_gain=chosen.pitch_gain)
    worst = max(decoupling.airspeed_step_deviation(system, moved, m, v) for system, m, v in models)
    assert worst == pytest.approx(chosen.deviation, abs=1e-9)  # round-off: the same deviation, evaluated again


def test_a_target_met_only_between_two_scanned_factors_is_found_at_its_near_edge(monkeypatch):
    """The masses pull k_n opposite ways (the global5000 at 9000 m, 200 m/s: the lightest needs it
    lower, the heaviest higher), so the target is met only in a window narrower than the scan's
    step, × 0.775-0.82 there: the factor should be the window's edge nearer the matched value, not
    the least deviation inside it."""
    import math

    target, low_edge, high_edge = decoupling.DEVIATION_TARGET, 0.76, 0.82  # between the scan's × 0.707 and × 0.841
    centre = math.sqrt(low_edge * high_edge)
    slope = 0.05 / math.log(high_edge / centre)  # 0.05 m below the target at the centre

    def v_shaped(system, gains, mass, airspeed):
        return target - 0.05 + slope * abs(math.log(gains["pitch_gain"] / centre))

    monkeypatch.setattr(decoupling, "airspeed_step_deviation", v_shaped)
    chosen = decoupling.decoupled_pitch_gain([(None, 6000.0, 170.0)], {"pitch_gain": 1.0})
    assert chosen.matched_deviation > target
    # brentq's tolerance on the factor, and the V's deviation there to round-off
    assert chosen.factor == pytest.approx(high_edge, rel=1e-8)
    assert chosen.deviation == pytest.approx(target, abs=1e-9)
