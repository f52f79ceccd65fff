"""The numerics every FMU bundles (tecs_cosim.fmu_numerics): interpolation at and beyond the
grid's edges, the searches' tolerances, the range, finite and clip checks; and that each FMU
package's `numerics` is that module in-process."""

import math
from pathlib import Path

import pytest

from tecs_cosim import fmu_numerics
from tecs_cosim.fmu_numerics import (
    GOLDEN,
    BilinearTables,
    bilinear,
    bilinear_tables,
    bracket,
    clipped,
    golden_section,
    not_finite,
    not_positive,
    out_of_range,
    regula_falsi,
)

GRID = [0.0, 10.0, 20.0, 40.0]


# Interpolation
def test_bracket_clamps_below_and_above_the_grid():
    assert bracket(GRID, -5.0) == (0, 0.0)
    assert bracket(GRID, 0.0) == (0, 0.0)
    assert bracket(GRID, 40.0) == (2, 1.0)
    assert bracket(GRID, 1e9) == (2, 1.0)
    assert bracket(GRID, -math.inf) == (0, 0.0)
    assert bracket(GRID, math.inf) == (2, 1.0)


def test_bracket_places_a_point_in_its_cell_and_an_interior_knot_at_the_start_of_its_own():
    assert bracket(GRID, 5.0) == (0, 0.5)
    assert bracket(GRID, 25.0) == (2, 0.25)
    assert bracket(GRID, 10.0) == (1, 0.0)
    assert bracket(GRID, 20.0) == (2, 0.0)
    assert bracket(GRID, math.nextafter(20.0, 0.0))[0] == 1


def test_bracket_of_nan_makes_the_interpolation_nan():
    i, w = bracket(GRID, math.nan)
    assert i == 0 and math.isnan(w)
    assert math.isnan(bilinear(GRID, [0.0, 1.0], [[1.0] * 4, [2.0] * 4], math.nan, 0.5))


XS, YS = [0.0, 10.0, 20.0], [0.0, 1.0]
TABLE = [[0.0, 1.0, 4.0], [10.0, 11.0, 14.0]]  # TABLE[j][i] at (XS[i], YS[j])


def test_bilinear_is_exact_at_knots_linear_between_and_clamped_beyond_the_edges():
    for i, x in enumerate(XS):
        for j, y in enumerate(YS):
            assert bilinear(XS, YS, TABLE, x, y) == TABLE[j][i]
    assert bilinear(XS, YS, TABLE, 5.0, 0.5) == 5.5
    assert bilinear(XS, YS, TABLE, 15.0, 0.25) == 2.5 + 0.25 * 10.0
    assert bilinear(XS, YS, TABLE, -50.0, -3.0) == 0.0  # the corner, not an extrapolation
    assert bilinear(XS, YS, TABLE, 99.0, 7.0) == 14.0
    assert bilinear(XS, YS, TABLE, 15.0, 7.0) == 12.5  # clamped in y only: linear along the edge


def test_an_interior_knot_gives_the_tabulated_value_to_the_last_bit():
    """The value at an interior knot is the table's own: a + w (b - a) with w = 1 would round."""
    xs, ys = [0.0, 1.0, 2.0], [0.0, 1.0]
    row = [0.47, 0.1, 0.3]
    assert row[0] + 1.0 * (row[1] - row[0]) != row[1]  # what the other side of the knot would give
    assert bilinear(xs, ys, [row, row], 1.0, 0.0) == row[1]


def test_bilinear_tables_locates_once_and_gives_each_tables_bilinear():
    other = [[v * 3.0 - 1.0 for v in r] for r in TABLE]
    for x, y in ((-1.0, 0.3), (3.3, 0.7), (10.0, 1.0), (19.9, 2.0)):
        assert bilinear_tables(XS, YS, (TABLE, other), x, y) == [
            bilinear(XS, YS, TABLE, x, y),
            bilinear(XS, YS, other, x, y),
        ]


def test_bilinear_tables_kept_cell_gives_bilinear_tables_to_the_last_bit():
    """`BilinearTables` keeps its last cell: its values are `bilinear_tables`' exactly (repr), for
    points moving inside a cell, across knots, onto the edges, beyond them and for NaN."""
    xs, ys = [0.0, 0.7, 2.0, 3.1], [-1.0, 0.3, 5.0]
    tables = [
        [[0.47 * (i + 1) ** 1.3 - j * 0.11 for i in range(4)] for j in range(3)],
        [[1, 2, 4, 8], [3, 5, 7, 9], [0, 1, 0, 1]],
    ]
    kept = BilinearTables(xs, ys, tables)
    points = [(x / 7.0, y / 3.0) for x in range(-9, 30) for y in range(-6, 20)]
    points += [(x, y) for x in xs for y in ys] + [(math.nan, 0.5), (1.0, math.nan), (0.0, -1.0), (3.1, 5.0)]
    points += [(math.nextafter(x, -math.inf), y) for x in xs for y in ys]
    for x, y in points + points[::-1]:
        assert repr(kept.at(x, y)) == repr(bilinear_tables(xs, ys, tables, x, y)), (x, y)


# Searches
@pytest.mark.parametrize("iterations", [10, 24, 40, 60])
@pytest.mark.parametrize("reuse", [False, True])
def test_golden_section_finds_a_maximum_within_its_stated_tolerance(iterations, reuse):
    peak = 0.3141592653589793
    found = golden_section(lambda x: -((x - peak) ** 2), -2.0, 3.0, iterations, reuse=reuse)
    # the bound of the docstring, 0.5 x 0.618^n x width, with 1e-15 for rounding near the peak
    assert abs(found - peak) <= 0.5 * GOLDEN**iterations * 5.0 + 1e-15


@pytest.mark.parametrize("reuse", [False, True])
def test_golden_section_finds_a_minimum_and_an_extremum_at_an_end(reuse):
    # 60 golden-section steps leave 0.618^60 x 4 = 1.2e-12 of the interval (measured 1.4e-13)
    assert golden_section(lambda x: (x - 1.5) ** 2, 0.0, 4.0, 60, maximize=False, reuse=reuse) == pytest.approx(
        1.5, abs=1e-12
    )
    # a monotonic function: the search closes in on the end of the interval
    assert golden_section(lambda x: x, 0.0, 1.0, 60, reuse=reuse) == pytest.approx(1.0, abs=1e-12)
    assert golden_section(lambda x: x, 0.0, 1.0, 60, maximize=False, reuse=reuse) == pytest.approx(0.0, abs=1e-12)


def test_golden_section_ties_keep_the_lower_part_when_maximizing_and_the_upper_when_minimizing():
    flat = lambda x: 0.0  # noqa: E731
    # within the bracket 40 steps leave, 0.618^40 = 4.3e-9 (measured 2.2e-9; was 1e-6)
    assert golden_section(flat, 0.0, 1.0, 40) < GOLDEN**40
    assert golden_section(flat, 0.0, 1.0, 40, maximize=False) > 1.0 - GOLDEN**40
    inf = lambda x: math.inf  # noqa: E731 (an untrimmable speed: every point is as bad)
    # the bracket 40 steps leave, as above (was 1e-6)
    assert golden_section(inf, 0.0, 1.0, 40, maximize=False) > 1.0 - GOLDEN**40


def test_golden_section_evaluates_twice_an_iteration_or_once_with_reuse():
    calls = []

    def f(x):
        calls.append(x)
        return math.sin(x)

    golden_section(f, 0.0, 3.0, 20)
    assert len(calls) == 40
    calls.clear()
    golden_section(f, 0.0, 3.0, 20, reuse=True)
    assert len(calls) == 22


def test_golden_section_without_reuse_recomputes_both_points_from_the_interval():
    """The arithmetic the plant's searches had before they were shared: both inner points
    computed from the interval on every iteration (so the results are bit-identical)."""
    seen = []

    def f(x):
        seen.append(x)
        return -abs(x - 0.4)

    low, high = 0.0, 1.0
    golden_section(f, low, high, 30)
    for k in range(30):
        x1, x2 = seen[2 * k], seen[2 * k + 1]
        assert x1 == high - GOLDEN * (high - low) and x2 == low + GOLDEN * (high - low)
        if f(x1) < f(x2):
            low = x1
        else:
            high = x2


@pytest.mark.parametrize("tolerance", [1e-2, 1e-4, 1e-8])
def test_regula_falsi_finds_the_root_to_its_tolerance(tolerance):
    def f(x):
        return 2.0 - x * x  # positive at 0, negative at 3, root sqrt(2)

    root = regula_falsi(f, 0.0, 3.0, f(0.0), f(3.0), tolerance)
    # it stops when the bracket is narrower than the tolerance or |f| < 1e-9 (|f'| = 2.8 here)
    assert abs(root - math.sqrt(2.0)) <= max(tolerance, 1e-9)


def test_regula_falsi_illinois_step_moves_both_ends_of_a_convex_function():
    calls = []

    def f(x):
        calls.append(x)
        return math.exp(-x) - 0.05  # a long flat tail: plain regula falsi keeps one end for ever

    root = regula_falsi(f, 0.0, 20.0, f(0.0), f(20.0), 1e-10)
    # measured 6.2e-15; bound 1e-8, inside what the stop allows (a 1e-10 bracket or |f| < 1e-9: 2e-8 at
    # this root's slope, 0.05)
    assert root == pytest.approx(-math.log(0.05), abs=1e-8)
    # measured 17 calls (the two ends and 15 in the search; bound: under twice that); plain regula
    # falsi, without the halving, took 138 evaluations here
    assert len(calls) < 34


# Checks
def test_out_of_range_accepts_the_closed_range_and_says_why_not():
    assert out_of_range(1.0, 1.0, 2.0) == ""
    assert out_of_range(2.0, 1.0, 2.0) == ""
    assert out_of_range(2.5, 1.0, 2.0) == "is outside its valid range [1, 2]"
    assert out_of_range(-3.0, -1.23456, 2.0, kind="physical range") == "is outside its physical range [-1.235, 2]"
    assert out_of_range(-3.0, -1.23456, 2.0, digits=6) == "is outside its valid range [-1.23456, 2]"


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_out_of_range_refuses_what_is_not_finite_even_in_an_infinite_range(value):
    assert out_of_range(value, 0.0, 1.0) == "is not finite"
    assert out_of_range(value, -math.inf, math.inf) == "is not finite"


def test_not_finite_names_the_first_value_that_is_not():
    assert not_finite([("a", 1.0), ("b", -1e308)]) == ""
    assert not_finite([("a", 1.0), ("b", math.inf), ("c", math.nan)], "initial ") == "initial b = inf is not finite"
    assert not_finite(iter(())) == ""


@pytest.mark.parametrize("value", [0.0, -0.02, math.nan, math.inf, -math.inf])
def test_not_positive_refuses_zero_negative_and_what_is_not_finite(value):
    assert not_positive("step", value, "s") == f"step = {value} s: it must be finite and positive"
    assert not_positive("mass", value) == f"mass = {value}: it must be finite and positive"


def test_not_positive_accepts_any_finite_positive_value():
    assert not_positive("step", 5e-324, "s") == not_positive("step", 1e308, "s") == ""


def test_clipped_refuses_outside_the_accepted_range_and_notes_a_clip_once():
    reported, notes = set(), []
    assert clipped("throttle", 0.5, (-0.5, 1.5), (0.0, 1.0), reported, notes) == (0.5, "")
    assert clipped("throttle", 1.2, (-0.5, 1.5), (0.0, 1.0), reported, notes) == (1.0, "")
    assert clipped("throttle", 1.3, (-0.5, 1.5), (0.0, 1.0), reported, notes) == (1.0, "")
    assert clipped("throttle", -0.2, (-0.5, 1.5), (0.0, 1.0), reported, notes) == (0.0, "")
    assert notes == ["throttle = 1.2 clipped to [0, 1] (reported once)"] and reported == {"throttle"}
    value, problem = clipped("throttle", 2.0, (-0.5, 1.5), (0.0, 1.0), reported, notes)
    assert (value, problem) == (2.0, "throttle = 2.0 is outside its accepted range [-0.5, 1.5]")
    assert clipped("throttle", math.nan, (-0.5, 1.5), (0.0, 1.0), reported, notes)[1] == "throttle = nan is not finite"
    assert len(notes) == 1


# One module
def test_each_fmu_package_s_numerics_is_the_shared_module_in_process():
    import citation_plant.numerics
    import jsbsim_plant.numerics
    import setpoint_program.numerics
    import tecs_autopilot.numerics

    for module in (citation_plant.numerics, jsbsim_plant.numerics, setpoint_program.numerics, tecs_autopilot.numerics):
        assert {name: getattr(module, name) for name in fmu_numerics.__all__} == {
            name: getattr(fmu_numerics, name) for name in fmu_numerics.__all__
        }


def test_the_shared_module_uses_the_standard_library_only():
    import ast
    import sys

    tree = ast.parse(Path(fmu_numerics.__file__).read_text())
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level == 0}
    assert imported and imported <= set(sys.stdlib_module_names) | {"__future__"}
