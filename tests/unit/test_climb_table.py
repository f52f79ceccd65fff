"""The committed best-rate-of-climb table is what the plant's performance model gives."""

import json

import pytest

from citation_plant import CITATION_II
from citation_plant.performance import best_climb
from tecs_cosim.climb_design import CLIMB_TABLE_PATH

TABLE = json.loads(CLIMB_TABLE_PATH.read_text())


@pytest.mark.parametrize(("i", "j"), [(0, 0), (12, 1), (24, 2)])
def test_committed_climb_table_is_current(i, j):
    altitude, mass = TABLE["altitudes"][i], TABLE["masses"][j]
    point = best_climb(CITATION_II, altitude, mass)
    assert TABLE["speeds"][j][i] == pytest.approx(point.true_airspeed, rel=1e-9)
    assert TABLE["climb_rates"][j][i] == pytest.approx(point.climb_rate, rel=1e-9)


def test_best_climb_speed_rises_with_altitude():
    for row in TABLE["speeds"]:
        assert row == sorted(row)
