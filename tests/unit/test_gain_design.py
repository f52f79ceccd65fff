"""The committed gain schedule: what the design tool produces, with the margins it promises."""

import json

import numpy as np
import pytest

from tecs_cosim import gain_design
from tecs_cosim.build import profile_path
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
    speeds = TABLE["airspeeds"]
    above = speeds[j + 1] if j + 1 < len(speeds) else float("inf")
    margin = TABLE["parameters"]["stall_margin"]
    checked = gain_design.served_speeds(TABLE["stall"], margin, altitude, airspeed, above)
    at_v_min = gain_design.mass_at_protection_minimum(TABLE["stall"], margin, altitude, airspeed, plant.mass_range)
    point, status, _ = gain_design.design_node(plant, altitude, airspeed, checked, at_v_min)
    assert status == "trimmed"
    for name in TABLE["gains"]:
        # round-off headroom: the committed table is this node's design (measured 1.7e-13 relative)
        assert TABLE["gains"][name][i][j] == pytest.approx(getattr(point, name), rel=1e-9), (name, altitude, airspeed)
    # the inner loops are designed at the reference mass alone; k_n before the +2 m/s step's check too
    dynamics = plant.local_dynamics(plant.trim(altitude, airspeed, plant.reference_mass))
    matched = gain_design.design_point(dynamics, plant.reference_mass).pitch_gain
    # round-off headroom, as above (measured 1.9e-14 relative)
    assert TABLE["gains"]["matched_pitch_gain"][i][j] == pytest.approx(matched, rel=1e-9), (altitude, airspeed)


def _inside(table=TABLE):
    return [(i, j) for i, row in enumerate(table["status"]) for j, s in enumerate(row) if s == "trimmed"]


def test_margins_hold_at_every_point_inside_the_envelope():
    achieved = TABLE["achieved"]
    inside = _inside()
    assert len(inside) > 100  # a guard against an empty check: measured 149 nodes
    for i, j in inside:
        for loop in ("throttle", "pitch"):
            pm = achieved[f"{loop}_phase_margin"][i][j]
            gm = achieved[f"{loop}_gain_margin"][i][j]
            assert pm >= gain_design.MIN_PHASE_MARGIN, (loop, i, j, pm)
            assert gm is None or gm >= gain_design.MIN_GAIN_MARGIN, (loop, i, j, gm)  # None: infinite
        # K_q interpolated between continuation steps: measured at most 2.3e-5 off; 1e-4 leaves 4x (was 0.01)
        assert achieved["short_period_damping"][i][j] == pytest.approx(gain_design.SHORT_PERIOD_DAMPING, abs=1e-4)


def test_both_loops_have_matched_dynamics():
    # What the design matches is the crossover (a closed-loop bandwidth target is ill-conditioned
    # with phase margins near 90 deg: controller README): the pitch loop's is the throttle loop's,
    # TARGET_CROSSOVER, lowered by factors of 0.9 only as far as its margins need.
    achieved, target = TABLE["achieved"], gain_design.TARGET_CROSSOVER
    crossover = np.array([achieved["pitch_crossover"][i][j] for i, j in _inside()])
    steps = np.log(crossover / target) / np.log(0.9)
    # whole steps to the round-off of the logarithms
    assert np.allclose(steps, np.round(steps), atol=1e-9) and steps.min() == 0.0, sorted(set(np.round(steps, 6)))
    throttle = np.array([achieved["throttle_bandwidth"][i][j] for i, j in _inside()])
    # The throttle loop is first order (its PI zero cancels the engine pole): its closed-loop
    # bandwidth is its crossover. Measured 1.9988-2.0049 rad/s (0.25 % off); bound 1 %, 4x that.
    assert np.abs(throttle / target - 1.0).max() < 0.01
    pitch = np.array([achieved["pitch_bandwidth"][i][j] for i, j in _inside()])
    margin = np.array([achieved["pitch_phase_margin"][i][j] for i, j in _inside()])
    # A loop whose phase margin is at most 90 deg has |T| >= 1/sqrt(2) at its crossover, so its
    # -3 dB bandwidth is above it (measured: 1.03-2.58 times the crossover, phase margins 46-89.6 deg).
    assert np.all(margin <= 90.0) and np.all(pitch >= crossover)
    ratio = pitch / throttle
    print(f"\npitch / throttle closed-loop bandwidth over the envelope: {ratio.min():.2f} .. {ratio.max():.2f}")


def test_pitch_normalization_is_near_the_energy_exchange_factor():
    values = np.array([TABLE["gains"]["matched_pitch_gain"][i][j] for i, j in _inside()])
    # A pitch change at fixed thrust moves gamma and V_dot/g by equal and opposite amounts, so
    # gamma - V_dot/g moves twice as much as E_dot per unit command: the matched normalization is
    # near 1/2 (before the +2 m/s step's check, which moves it where the step needs it). Measured
    # 0.456-0.596 over the nodes inside the envelope (at most 0.096 from 1/2); bound 1/2 +- 0.15, a
    # margin of 0.054 over the farthest.
    assert values.min() > 0.35 and values.max() < 0.65


def _moved_only_where_the_airspeed_step_needs_it(table: dict) -> int:
    """Assert that a profile's k_n is the matched one wherever the +2 m/s step's predicted altitude
    deviation meets the check's target, and elsewhere moved within the factor range only as far as
    the target takes (or to the least deviation); the number of nodes moved."""
    achieved, target = table["achieved"], table["targets"]["airspeed_step_altitude_deviation_m"]
    lo, hi = table["targets"]["pitch_gain_factor_range"]
    assert target == pytest.approx(0.95 * 1.6)
    moved = 0
    for i, j in _inside(table):
        k_n, matched = table["gains"]["pitch_gain"][i][j], table["gains"]["matched_pitch_gain"][i][j]
        predicted = achieved["predicted_altitude_deviation"][i][j]
        assert lo - 1e-12 <= k_n / matched <= hi + 1e-12  # the range, to round-off
        if predicted is None:  # no design mass flies the node's gains: nothing checked, nothing moved
            assert k_n == matched, (i, j)
        elif k_n == matched:
            assert predicted <= target, (i, j, predicted)
        else:  # moved: as far as the target takes (brentq's tolerance), or to the least deviation
            moved += 1
            # brentq's xtol 1e-10 on the log factor: measured 2.6e-11 m; 1e-6 m (was 1e-3 m)
            assert predicted == pytest.approx(target, abs=1e-6) or predicted > target, (i, j, predicted)
    return moved


def test_k_n_is_moved_only_where_the_airspeed_step_needs_it():
    moved = _moved_only_where_the_airspeed_step_needs_it(TABLE)
    # the paper's point (7000 m, 168.6 m/s) lies between the nodes 160 and 170 m/s of 7000 m: unchanged
    row, columns = TABLE["altitudes"].index(7000.0), [TABLE["airspeeds"].index(v) for v in (160.0, 170.0)]
    for j in columns:
        assert TABLE["gains"]["pitch_gain"][row][j] == TABLE["gains"]["matched_pitch_gain"][row][j]
    print(f"\nk_n moved at {moved} of {len(_inside())} nodes inside the envelope")
    assert moved > 0


@pytest.mark.parametrize("jet", ["global5000", "737"])
def test_the_jets_profiles_are_designed_with_the_airspeed_steps_check(jet):
    """The JSBSim jets' profiles (designed on JSBSimAircraft.fmu) carry the +2 m/s step's check of
    k_n as the Citation's does; measured: moved at 43 of 58 nodes (global5000) and 31 of 51 (737)."""
    table = json.loads(profile_path(jet).read_text())
    moved = _moved_only_where_the_airspeed_step_needs_it(table)
    print(f"\n{jet}: k_n moved at {moved} of {len(_inside(table))} nodes")
    assert moved > 0
