"""The committed gain schedule: what the design tool produces, with the margins it promises."""

import json

import numpy as np
import pytest

from tecs_cosim import gain_design
from tecs_cosim.closed_loop import PROFILE_PATH
from tecs_cosim.plant_python import PythonModelPlant

TABLE = json.loads(PROFILE_PATH.read_text())
NODES = [(0, 3), (4, 9), (7, 12), (12, 8)]  # (altitude index, airspeed index), inside the envelope


@pytest.mark.parametrize(("i", "j"), NODES)
def test_committed_schedule_is_what_the_design_tool_gives(i, j):
    altitude, airspeed = TABLE["altitudes"][i], TABLE["airspeeds"][j]
    assert TABLE["status"][i][j] == "trimmed"
    plant = PythonModelPlant()
    assert TABLE["reference_mass"] == plant.reference_mass
    point = gain_design.design_point(plant.local_dynamics(plant.trim(altitude, airspeed, plant.reference_mass)), 6000.0)
    for name in TABLE["gains"]:
        assert TABLE["gains"][name][i][j] == pytest.approx(getattr(point, name), rel=1e-9), (name, altitude, airspeed)


def _inside():
    return [(i, j) for i, row in enumerate(TABLE["status"]) for j, s in enumerate(row) if s == "trimmed"]


def test_margins_hold_at_every_point_inside_the_envelope():
    achieved = TABLE["achieved"]
    inside = _inside()
    assert len(inside) > 100
    for i, j in inside:
        for loop in ("throttle", "pitch"):
            pm = achieved[f"{loop}_phase_margin"][i][j]
            gm = achieved[f"{loop}_gain_margin"][i][j]
            assert pm >= gain_design.MIN_PHASE_MARGIN, (loop, i, j, pm)
            assert gm is None or gm >= gain_design.MIN_GAIN_MARGIN, (loop, i, j, gm)  # None: infinite
        assert achieved["short_period_damping"][i][j] == pytest.approx(gain_design.SHORT_PERIOD_DAMPING, abs=0.01)


def test_both_loops_have_matched_dynamics():
    achieved = TABLE["achieved"]
    ratio = np.array([achieved["pitch_bandwidth"][i][j] / achieved["throttle_bandwidth"][i][j] for i, j in _inside()])
    print(f"\npitch / throttle closed-loop bandwidth over the envelope: {ratio.min():.2f} .. {ratio.max():.2f}")
    assert ratio.min() >= 1.0 and ratio.max() <= 3.0


def test_pitch_normalization_is_near_the_energy_exchange_factor():
    # A pitch change at fixed thrust moves gamma and V_dot/g by equal and opposite amounts, so
    # gamma - V_dot/g moves twice as much as E_dot per unit command: the normalization is near 1/2.
    values = np.array([TABLE["gains"]["pitch_gain"][i][j] for i, j in _inside()])
    assert values.min() > 0.35 and values.max() < 0.65
