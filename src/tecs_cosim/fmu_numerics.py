"""Numerics shared by the project's FMUs, written once: table interpolation, one-dimensional
searches, and range and finite-value checks.

Standard library only (it runs inside the FMUs). The build copies this module's source into each
FMU's Python package as `<package>.numerics` (`citation_plant.numerics`, `tecs_autopilot.numerics`,
...), a name unique to that FMU, because all pythonfmu FMUs in one process share one `sys.modules`;
the FMU's generated interface module imports the same copy. In a source checkout or an installed
wheel those `numerics` modules re-export this one, so the host's in-process models and the FMUs run
the same code.

The arithmetic of every function is the one its callers had before it was shared, so that no
result moved: the golden-section search evaluates both inner points on every iteration unless told
to reuse one, and an interpolation weight is `(x - x_i) / (x_i+1 - x_i)` applied as `a + w (b - a)`.
"""

from __future__ import annotations

import math
from bisect import bisect_right

__all__ = [
    "GOLDEN",
    "BilinearTables",
    "bilinear",
    "bilinear_tables",
    "bracket",
    "clipped",
    "golden_section",
    "not_finite",
    "not_positive",
    "out_of_range",
    "regula_falsi",
]

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0  # the golden-section ratio, 0.618... [1]


# Interpolation
def bracket(grid, x: float) -> tuple[int, float]:
    """The cell of an increasing grid that holds x, and x's place in it, clamped to the grid.

    Parameters
    ----------
    grid : sequence of float
        Increasing knots, at least two.
    x : float
        The point, in the grid's unit.

    Returns
    -------
    tuple of (int, float)
        Index i and weight w in [0, 1] so that x ~ (1 - w) grid[i] + w grid[i + 1]. Below the
        first knot (0, 0.0), above the last (len(grid) - 2, 1.0): no extrapolation. At an interior
        knot grid[k], (k, 0.0): the knot's own value, exactly. For NaN, (0, nan): an interpolation
        gives NaN.
    """
    if x <= grid[0]:
        return 0, 0.0
    if x >= grid[-1]:
        return len(grid) - 2, 1.0
    i = bisect_right(grid, x) - 1
    try:
        return i, (x - grid[i]) / (grid[i + 1] - grid[i])
    except IndexError:  # only NaN, which no comparison holds, gets past the last knot
        return 0, x


def bilinear(xs, ys, table, x: float, y: float) -> float:
    """Bilinear interpolation in a table over two increasing grids, clamped at its edges.

    Parameters
    ----------
    xs : sequence of float
        The column grid (increasing, at least two knots).
    ys : sequence of float
        The row grid (increasing, at least two knots).
    table : sequence of sequence of float
        table[j][i] is the value at (xs[i], ys[j]): one row per y.
    x : float
        The point along `xs`, in its unit.
    y : float
        The point along `ys`, in its unit.

    Returns
    -------
    float
        The interpolated value; beyond an edge, the value on that edge (no extrapolation).
    """
    return bilinear_tables(xs, ys, (table,), x, y)[0]


def bilinear_tables(xs, ys, tables, x: float, y: float) -> list:
    """`bilinear` in several tables on the same grids at once: the cell is located once.

    Parameters
    ----------
    xs, ys : sequence of float
        The column and row grids, as for `bilinear`.
    tables : sequence of tables
        Each table[j][i] the value at (xs[i], ys[j]).
    x, y : float
        The point, in the grids' units.

    Returns
    -------
    list of float
        The value of each table at (x, y), in the order of `tables`.
    """
    i, wx = bracket(xs, x)
    j, wy = bracket(ys, y)
    values = []
    for table in tables:
        row0, row1 = table[j], table[j + 1]
        low = row0[i] + wx * (row0[i + 1] - row0[i])
        values.append(low + wy * (row1[i] + wx * (row1[i + 1] - row1[i]) - low))
    return values


class BilinearTables:
    """`bilinear_tables` on fixed grids and tables, for a point that moves little between calls:
    the cell of the last call and its tables' corner values and differences are kept, so that
    inside it a call (`at`) only weighs them. The same operations on the same values as
    `bilinear_tables`: every result is the same, bit for bit.

    Parameters
    ----------
    xs, ys : sequence of float
        The column and row grids, as for `bilinear` (they and the tables must not change).
    tables : sequence of tables
        Each table[j][i] the value at (xs[i], ys[j]).
    """

    def __init__(self, xs, ys, tables):
        self.xs, self.ys, self.tables = xs, ys, tables
        # the last cell along each grid: (knot i, knot i + 1, i, their difference); none yet
        self._x = self._y = (math.inf, -math.inf, -1, 1.0)
        # the last cell (i, j) and, per table, table[j][i], its difference along x, table[j + 1][i] and
        # its difference; one attribute, read once, so that a call sees a cell and its own corners
        self._cell = (-1, -1, ())

    def at(self, x: float, y: float) -> list:
        """The value of each table at (x, y), as `bilinear_tables(xs, ys, tables, x, y)`.

        In the last call's cell, x0 <= x < x1, the weight (x - x0) / (x1 - x0) is `bracket`'s;
        at x = x0 = xs[0] too (its clamp gives the same 0.0), and any other x is bracketed anew.
        """
        x0, x1, i, dx = self._x
        if x0 <= x < x1:
            wx = (x - x0) / dx
        else:
            i, wx = self._bracket(self.xs, x, "_x")
        y0, y1, j, dy = self._y
        if y0 <= y < y1:
            wy = (y - y0) / dy
        else:
            j, wy = self._bracket(self.ys, y, "_y")
        ci, cj, corners = self._cell
        if i != ci or j != cj:
            corners = [
                (row0[i], row0[i + 1] - row0[i], row1[i], row1[i + 1] - row1[i])
                for row0, row1 in ((table[j], table[j + 1]) for table in self.tables)
            ]
            self._cell = (i, j, corners)
        return [low + wy * (b + wx * db - low) for a, da, b, db in corners for low in (a + wx * da,)]

    def _bracket(self, grid, x: float, kept: str) -> tuple[int, float]:
        """`bracket(grid, x)`, keeping the cell found (as the attribute `kept`)."""
        i, w = bracket(grid, x)
        setattr(self, kept, (grid[i], grid[i + 1], i, grid[i + 1] - grid[i]))
        return i, w


# Searches
def golden_section(
    function, low: float, high: float, iterations: int, maximize: bool = True, reuse: bool = False
) -> float:
    """Golden-section search for the extremum of a unimodal function on [low, high].

    Each iteration compares the function at the two inner points, high - 0.618 (high - low) and
    low + 0.618 (high - low), and keeps the part of the interval that holds the better one: after
    n iterations the interval is 0.618^n of the first one wide.

    Parameters
    ----------
    function : callable
        float -> float, unimodal on [low, high]. A tie keeps the lower part when maximizing and the
        upper part when minimizing.
    low, high : float
        The interval searched, low < high, in the argument's unit.
    iterations : int
        How many times the interval is narrowed.
    maximize : bool
        Search for the maximum (default) or for the minimum.
    reuse : bool
        False (default): both inner points are computed anew from the interval and evaluated on
        every iteration (two evaluations an iteration). True: the inner point that stays inside
        is kept with its value, one new evaluation an iteration (half the cost; the points then
        drift from the exact ratio by rounding, so the result differs in the last bits).

    Returns
    -------
    float
        The middle of the last interval: within 0.5 x 0.618^iterations x (high - low) of the
        extremum.
    """
    if not reuse:
        for _ in range(iterations):
            x1 = high - GOLDEN * (high - low)
            x2 = low + GOLDEN * (high - low)
            if (function(x1) < function(x2)) is maximize:
                low = x1
            else:
                high = x2
        return 0.5 * (low + high)
    x1, x2 = high - GOLDEN * (high - low), low + GOLDEN * (high - low)
    f1, f2 = function(x1), function(x2)
    for _ in range(iterations):
        if (f1 < f2) is maximize:
            low, x1, f1 = x1, x2, f2
            x2 = low + GOLDEN * (high - low)
            f2 = function(x2)
        else:
            high, x2, f2 = x2, x1, f1
            x1 = high - GOLDEN * (high - low)
            f1 = function(x1)
    return 0.5 * (low + high)


def regula_falsi(
    function, low: float, high: float, f_low: float, f_high: float, tolerance: float, iterations: int = 60
) -> float:
    """A root of a function that changes sign on [low, high]: regula falsi with the Illinois
    modification (the value kept at an end that stays is halved, so that both ends move).

    Parameters
    ----------
    function : callable
        float -> float, positive at `low`, zero or negative at `high`.
    low, high : float
        The bracket, in the argument's unit.
    f_low, f_high : float
        The function's values at `low` (> 0) and `high` (<= 0).
    tolerance : float
        The search ends once the bracket is narrower than this, in the argument's unit, or the
        function's value is within 1e-9 of zero.
    iterations : int
        The most function evaluations.

    Returns
    -------
    float
        The last secant point.
    """
    side = 0
    for _ in range(iterations):
        x = (low * f_high - high * f_low) / (f_high - f_low)
        if high - low < tolerance:
            break
        fx = function(x)
        if fx > 0.0:
            low, f_low = x, fx
            f_high = 0.5 * f_high if side == 1 else f_high
            side = 1
        else:
            high, f_high = x, fx
            f_low = 0.5 * f_low if side == -1 else f_low
            side = -1
        if abs(fx) < 1e-9:
            break
    return x


# Checks
def out_of_range(value: float, low: float, high: float, kind: str = "valid range", digits: int = 4) -> str:
    """Why a value is refused by a closed range, or "" if it is within it.

    Parameters
    ----------
    value : float
        The value, in the range's unit.
    low, high : float
        The closed range, in the value's unit.
    kind : str
        What the range is called in the reason ("valid range", "physical range", ...).
    digits : int
        Significant digits of the range's ends in the reason.

    Returns
    -------
    str
        "" within the range; "is not finite" for NaN and infinities, whatever the range;
        otherwise "is outside its <kind> [low, high]".
    """
    if not math.isfinite(value):
        return "is not finite"
    if low <= value <= high:
        return ""
    return f"is outside its {kind} [{low:.{digits}g}, {high:.{digits}g}]"


def not_finite(named_values, prefix: str = "") -> str:
    """The first of some named values that is not finite, as a reason, or "" if all are.

    Parameters
    ----------
    named_values : iterable of (str, float)
        Name and value pairs, e.g. `vars(data).items()`.
    prefix : str
        Put before each name in the reason, e.g. "initial ".

    Returns
    -------
    str
        "" if every value is finite, else "<prefix><name> = <value> is not finite" for the first
        that is not.
    """
    for name, value in named_values:
        if not math.isfinite(value):
            return f"{prefix}{name} = {value} is not finite"
    return ""


def clipped(name: str, value: float, accepted, limits, reported: set, notes: list) -> tuple[float, str]:
    """An input checked against the range it is accepted in, then clipped to its limits.

    Parameters
    ----------
    name : str
        The input's name, for the reason and the note.
    value : float
        The input, in the ranges' unit.
    accepted : tuple of (float, float)
        The closed range the input is accepted in; outside it, or not finite, it is refused.
    limits : tuple of (float, float)
        What an accepted input is clipped to (inside `accepted`).
    reported : set of str
        The names already clipped once; `name` is added the first time it is clipped.
    notes : list of str
        A note is appended the first time `name` is clipped.

    Returns
    -------
    tuple of (float, str)
        The clipped value and "", or the value as given and why it is refused.
    """
    if not (accepted[0] <= value <= accepted[1] and math.isfinite(value)):  # NaN fails the first test
        return value, f"{name} = {value} {out_of_range(value, *accepted, kind='accepted range')}"
    low, high = limits
    result = min(max(value, low), high)
    if result != value and name not in reported:
        reported.add(name)
        notes.append(f"{name} = {value:.6g} clipped to [{low:.4g}, {high:.4g}] (reported once)")
    return result, ""


def not_positive(name: str, value: float, unit: str = "") -> str:
    """Why a value that must be finite and positive is not, or "" if it is.

    Parameters
    ----------
    name : str
        The value's name, for the reason.
    value : float
        The value, in `unit`.
    unit : str
        Its unit, written after the value in the reason ("s"); "" for none.

    Returns
    -------
    str
        "" for a finite, positive value, else "<name> = <value> <unit>: it must be finite and positive".
    """
    if value > 0.0 and math.isfinite(value):
        return ""
    return f"{name} = {value}{' ' + unit if unit else ''}: it must be finite and positive"
