"""The lowest ratio of airspeed to the 1-g stall speed over a run's sampled rows, the figure of the
scenarios' and the hostile flights' stall rule.

The figure is the least `v / stall_speed(h, m)` over the sampled rows (the first such row on a
tie), exactly as computing it at every sampled row gives it, but found computing it at few of
them: `stall_speed` is a fixed point of eight golden-section searches of the lift curve (about
2 ms), so 2000 rows of a hostile flight cost it seconds. Each row gets a lower bound of its ratio
first, and the rows are computed in increasing order of their bound until the bound passes the
least ratio found.

The bound: with q = v sqrt(rho S / (2 m g)), a row's ratio is r = q sqrt(CL_max(M_s)), where
M_s = M / r is the Mach number of its stall speed (M the row's Mach number). A table of the maximum
lift coefficient `max_lift` gives over a Mach interval a range of CL_max that holds its values
between the table's Mach numbers as well: the entries' range widened by twice the largest step
between neighbouring entries in and next to the interval, more than a smooth curve can bulge
between two entries (at the curve's minimum, where the steps vanish, it bulges by about an eighth
of its neighbours' step). A range of r gives one of M_s, that a narrower range of CL_max and so of
r: three rounds bring the bound within 0.1 % of the ratio (0.03 % in the median). Rows the table
cannot bound (a stall Mach number beyond it, a non-positive speed or mass, non-finite values) are
computed as they are.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from citation_plant import CITATION_II
from citation_plant.aerodynamics import max_lift
from citation_plant.atmosphere import G0, density_and_sound_speed
from citation_plant.performance import stall_speed

_MACH_STEP = 1e-3  # the lift table's spacing in Mach number [1]
_TABLE_MACH = 0.75  # the table's last Mach number (the plant's stall speeds stay below M 0.7) [1]
_ROUNDS = 3  # rounds narrowing each row's range of stall Mach number
_ROUNDING = 1e-12  # the bound lowered by this fraction, for the rounding of q against the ratio [1]


@functools.cache
def _lift_table() -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """CL_max at every `_MACH_STEP` from 0 to `_TABLE_MACH`, the slack of each entry (twice the
    largest step to its neighbours and theirs: `_ratio_floor` widens a range read off the table by
    the largest slack of its entries), and the range of the whole table so widened."""
    machs = np.arange(round(_TABLE_MACH / _MACH_STEP) + 1) * _MACH_STEP
    lift = np.array([max_lift(CITATION_II, float(x))[1] for x in machs])
    steps = np.abs(np.diff(lift))
    near = np.concatenate(([steps[0], steps[0]], steps, [steps[-1], steps[-1]]))  # steps j-2 .. j+1 of entry j
    slack = 2.0 * np.max([near[:-3], near[1:-2], near[2:-1], near[3:]], axis=0)
    widest = float(slack.max())
    return lift, slack, (float(lift.min()) - widest, float(lift.max()) + widest)


def _ratio_floor(q: float, mach: float, lift: np.ndarray, slack: np.ndarray, whole: tuple[float, float]) -> float:
    """A lower bound of a row's ratio from its q and Mach number (see the module), starting from the
    table's whole range `whole`; -inf where the table cannot bound it."""
    low, high = whole
    for _ in range(_ROUNDS):
        first = math.floor(mach / (q * math.sqrt(high)) / _MACH_STEP)
        last = math.ceil(mach / (q * math.sqrt(low)) / _MACH_STEP)
        if last >= len(lift):
            return -math.inf
        cells, margin = lift[first : last + 1], float(slack[first : last + 1].max())
        low, high = float(cells.min()) - margin, float(cells.max()) + margin
    return q * math.sqrt(low) * (1.0 - _ROUNDING)


def _sampled(result, samples: int):
    """(altitude, airspeed, mass columns, the sampled rows: every len // samples-th from the first,
    the (ratio, row) pair of a row)."""
    h, v, m = result["aircraft.altitude"], result["aircraft.true_airspeed"], result["aircraft.mass"]

    def ratio(i: int) -> tuple[float, int]:
        return v[i] / stall_speed(CITATION_II, h[i], m[i]), i

    return h, v, m, range(0, len(h), max(1, len(h) // samples)), ratio


def every_row(result, samples: int = 400) -> tuple[float, int]:
    """The figure by its definition: the ratio computed at every sampled row (every
    len // samples-th row from the first), the least (ratio, row) pair."""
    *_, rows, ratio = _sampled(result, samples)
    return min(ratio(i) for i in rows)


def lowest_stall_ratio(result, samples: int = 400) -> tuple[float, int]:
    """The lowest airspeed / 1-g stall speed of a run over about `samples` rows and its row:
    `every_row`'s pair, found from the rows' bounds."""
    h, v, m, rows, ratio = _sampled(result, samples)
    sampled = np.array([h[rows], v[rows], m[rows]])
    if not (np.all(np.isfinite(sampled)) and np.all(sampled[1:] > 0.0)):
        return min(ratio(i) for i in rows)  # every_row's: no bound is sure here
    lift, slack, whole = _lift_table()
    bounds = []
    for i in rows:
        rho, sound_speed = density_and_sound_speed(h[i])
        q = v[i] * math.sqrt(rho * CITATION_II.wing_area / (2.0 * m[i] * G0))
        bounds.append((_ratio_floor(q, v[i] / sound_speed, lift, slack, whole), i))
    bounds.sort()
    best = ratio(bounds[0][1])
    for floor, i in bounds[1:]:
        if floor > best[0]:
            break
        best = min(best, ratio(i))
    return best
