"""The lowest airspeed / stall speed ratio of a run (tecs_cosim.stall_ratio): its bound of each row
holds, and the figure and its row are exactly those of computing the ratio at every sampled row."""

import functools
import math

import numpy as np
import pytest

from citation_plant import CITATION_II
from citation_plant.atmosphere import G0, density_and_sound_speed
from citation_plant.performance import stall_speed
from tecs_cosim.stall_ratio import _lift_table, _ratio_floor, every_row, lowest_stall_ratio


def run(h, v, m) -> dict:
    return {"aircraft.altitude": np.asarray(h), "aircraft.true_airspeed": np.asarray(v), "aircraft.mass": np.asarray(m)}


def test_bound_below_every_ratio_and_close():
    """Over the valid domain of the plant and beyond it in speed, the bound never exceeds the ratio."""
    lift, slack, whole = _lift_table()
    rng = np.random.default_rng(11)
    gaps = []
    for h, m, v in zip(rng.uniform(0.0, 20000.0, 400), rng.uniform(3000.0, 8000.0, 400), rng.uniform(20.0, 320.0, 400)):
        rho, sound_speed = density_and_sound_speed(h)
        q = v * math.sqrt(rho * CITATION_II.wing_area / (2.0 * m * G0))
        floor = _ratio_floor(q, v / sound_speed, lift, slack, whole)
        ratio = v / stall_speed(CITATION_II, h, m)
        assert floor <= ratio, f"h {h:.0f} m, m {m:.0f} kg, v {v:.1f} m/s: bound {floor!r} above the ratio {ratio!r}"
        if floor > -math.inf:  # -inf: a stall Mach number beyond the table (near 20 km, heavy)
            gaps.append(1.0 - floor / ratio)
    # the bound's purpose: within a few tenths of a percent, so that few rows are computed
    # (measured: 0.09 % at most)
    assert max(gaps) < 0.005, f"bound up to {max(gaps):.2%} below the ratio"
    # all but the few points beyond the table are bounded (measured: 399 of 400)
    assert len(gaps) >= 390, f"{len(gaps)} of 400 bounded"


@functools.cache
def flights() -> dict[str, dict]:
    """Runs that make the search work: a slow oscillation about 1.3 V_s (many rows close to the
    least), a plateau of equal rows (ties, the first one wins), a climb with fuel burn."""
    t = np.arange(0.0, 600.0, 0.02)
    h = 3000.0 + 2000.0 * np.sin(t / 190.0)
    m = 6000.0 - 0.05 * t
    v_s = np.array([stall_speed(CITATION_II, a, b) for a, b in zip(h[::50], m[::50])]).repeat(50)[: len(t)]
    plateau = np.where((t > 200.0) & (t < 300.0), 1.3, 1.3 + 0.002 * np.abs(np.sin(t / 7.0)) + 0.001 * (t > 300.0))
    return {
        "oscillation": run(h, v_s * (1.32 + 0.02 * np.cos(t / 23.0)), m),
        "plateau": run(np.full_like(t, 4000.0), 70.0 * plateau, np.full_like(t, 6000.0)),
        "climb": run(np.linspace(100.0, 12000.0, len(t)), np.linspace(90.0, 180.0, len(t)), m),
    }


@pytest.mark.parametrize("name", ["oscillation", "plateau", "climb"])
@pytest.mark.parametrize("samples", [150, 400])
def test_figure_and_row_those_of_every_row(name, samples):
    result = flights()[name]
    assert lowest_stall_ratio(result, samples) == every_row(result, samples)


@pytest.mark.parametrize(
    "bad", [{"aircraft.true_airspeed": math.nan}, {"aircraft.true_airspeed": -5.0}, {"aircraft.true_airspeed": 0.0}]
)
def test_rows_it_cannot_bound_computed_as_they_are(bad):
    """A non-finite, zero or negative value in a sampled row: every row computed, as before."""
    result = run(np.full(40, 2000.0), np.linspace(80.0, 120.0, 40), np.full(40, 6000.0))
    ((column, value),) = bad.items()
    result[column] = result[column].copy()
    result[column][10] = value
    got, want = lowest_stall_ratio(result, 40), every_row(result, 40)
    assert repr(got) == repr(want)  # repr: NaN equals itself
