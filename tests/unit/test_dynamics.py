"""Energy bookkeeping of the nonlinear equations of motion."""

import dataclasses
import math
import random

import pytest

from citation_plant import CITATION_II
from citation_plant.atmosphere import G0
from citation_plant.dynamics import Dynamics


def _energy_height(state, condition):
    return condition.altitude + condition.true_airspeed**2 / (2.0 * G0)


@pytest.mark.parametrize("seed", range(5))
def test_specific_energy_rate_equals_excess_thrust_power_over_weight(seed):
    rng = random.Random(seed)
    data = CITATION_II
    fuel = rng.uniform(100.0, data.max_fuel_mass)
    dynamics = Dynamics(data, 4073.0, fuel_burn=True)
    speed, alpha = rng.uniform(80.0, 200.0), rng.uniform(-0.05, 0.2)
    state = [
        speed * math.cos(alpha),
        speed * math.sin(alpha),
        rng.uniform(-0.2, 0.2),  # q
        0.0,
        -rng.uniform(0.0, 11000.0),  # z
        alpha + rng.uniform(-0.2, 0.2),  # theta
        fuel,
        rng.uniform(-0.3, 0.2),  # elevator
        rng.uniform(0.0, 1.0),  # power
    ]
    derivative, c = dynamics.evaluate(state, rng.uniform(-0.3, 0.2), rng.uniform(0.0, 1.0))
    energy_rate = c.climb_rate + c.true_airspeed * c.airspeed_rate / G0
    expected = (
        (c.thrust * math.cos(c.angle_of_attack + data.thrust_line_angle) - c.drag) * c.true_airspeed / (c.mass * G0)
    )
    # round-off of the same identity in two forms (measured 5.7e-16 relative)
    assert energy_rate == pytest.approx(expected, rel=1e-10, abs=1e-10)


def test_total_energy_conserved_without_thrust_and_drag(monkeypatch):
    """The equations conserve the energy height with no thrust and no drag, integrated finely
    enough that the integration's own drift stays far below the bound (Heun's method drifts as
    its substep squared or faster: measured 6.2e-5 m in 60 s on the plant's 0.02 s substeps; here
    2 ms)."""
    import citation_plant.dynamics as dynamics_module

    monkeypatch.setattr(dynamics_module, "MAX_SUBSTEP", 0.002)
    data = dataclasses.replace(CITATION_II, cd0=0.0, induced_drag_factor=0.0, cd_elevator=0.0, drag_rise_gain=0.0)
    dynamics = Dynamics(data, 4073.0, fuel_burn=False)
    # Start off trim (pitched up, pitch rate) so that energy is exchanged between speed and height.
    state = [150.0, 5.0, 0.05, 0.0, -5000.0, 0.15, 1500.0, -0.02, 0.0]
    _, start = dynamics.evaluate(state, -0.02, 0.0)
    e0 = _energy_height(state, start)
    worst = 0.0
    for _ in range(int(60.0 / 0.02)):
        state = dynamics.step(state, 0.02, -0.02, 0.0)
        _, c = dynamics.evaluate(state, -0.02, 0.0)
        worst = max(worst, abs(_energy_height(state, c) - e0))
    # a guard, not a tolerance: measured 539 m exchanged
    assert abs(c.altitude - start.altitude) > 50.0, "the test must exchange energy, not sit still"
    # measured 5.9e-8 m of 6148 m in 60 s on 2 ms substeps (9.6e-12 of it); bound 1e-9 (a sign or term
    # wrong in the equations drifts by metres)
    assert worst < 1e-9 * e0, f"energy height drifted by {worst:.3e} m of {e0:.1f} m"
