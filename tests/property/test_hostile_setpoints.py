"""Property-based flight campaigns (issue 6): random setpoint programs, in and far outside the
envelope, from random start points and masses, flown in co-simulation through the runner. Every
flight keeps the properties of `tecs_cosim.flight_properties`.

The short profile (`ci`, the default) flies the explicit examples only: flights 0 to CI_FLIGHTS - 1
of the `hostile` campaign kind's seed CI_SEED (`hostile_flights.seeded_case`), the same flights in
every run, whatever hypothesis' database or the modules loaded before. The long profile draws new
cases from the same generator through hypothesis.

Both control laws fly every case (the TecsController parameter `law`). A failing case is shrunk
by hypothesis and written to `new-case-<law>.json` in the test session's
temporary folder (the failure message gives the path; no test writes into the source tree); copy it
into `regressions/` under a name that says what it found and `test_regression` replays it from
then on.
"""

from pathlib import Path

import pytest
from hypothesis import Phase, event, example, given, settings
from strategies import flight_cases

from tecs_autopilot.fast_law import LAWS
from tecs_cosim.flight_properties import FlightCase, fly, reachable, violations
from tecs_cosim.hostile_flights import seeded_case

REGRESSIONS = Path(__file__).parent / "regressions"
CI_SEED, CI_FLIGHTS = 0, 8
CI_CASES = [seeded_case(CI_SEED, i) for i in range(CI_FLIGHTS)]


@pytest.fixture(scope="session")
def failed_cases(tmp_path_factory) -> Path:
    """Where a failing case is written (outside the source tree)."""
    return tmp_path_factory.mktemp("failed-cases")


@pytest.fixture(scope="session")
def ssp(fmu_dir) -> Path:
    return fmu_dir / "airspeed-step.ssp"


def _with_ci_examples(test):
    for case in reversed(CI_CASES):  # hypothesis runs explicit examples in decorator order
        test = example(case=case)(test)
    return test


@pytest.mark.parametrize("law", LAWS)
@_with_ci_examples
@given(case=flight_cases())
def test_hostile_setpoints(case, law, ssp, tally, lowest, failed_cases):
    result = fly(case, ssp, law=law)
    problems = violations(case, result)
    h = float(result["aircraft.altitude"].min())
    lowest[h] = f"{law}: {case.label}"
    print(f"\n{law}, {case.label}: lowest altitude {h:.2f} m, {len(problems)} rules broken")
    checked = result.complete and reachable(case, result)
    event(f"{case.label}, reachable final setpoint {'checked' if checked else 'not checked'}")
    tally["flown"] += 1
    tally[f"law {law}"] += 1
    tally[f"kind {case.label}"] += 1
    tally["reach checked"] += checked
    saved = failed_cases / f"new-case-{law}.json"
    if problems:
        # hypothesis replays the shrunk case last: this file ends up holding it
        saved.write_text(case.to_json() + "\n")
    else:
        tally["passed"] += 1
    assert not problems, "\n".join(problems) + f"\n{case.to_json()}\n(saved in {saved})"


def test_the_short_profile_flies_the_explicit_examples_only():
    """Nothing generated, nothing replayed from a database: CI flies CI_CASES, every run."""
    ci = settings.get_profile("ci")
    assert tuple(ci.phases) == (Phase.explicit,) and ci.database is None
    assert [c.to_json() for c in CI_CASES] == [seeded_case(CI_SEED, i).to_json() for i in range(CI_FLIGHTS)]


# Regression cases the autopilot does not yet fly within the rules, as strict expected failures
# ((stem, law) -> the measured figure). Flights 203 and 218 of seed 1 (the paper's law flew them to
# 24.52 m and 18.63 m) left this list when the altitude protection came to anticipate the excess
# descent. A case the campaign finds that is not fixed at once goes here; the day it passes, the
# mark goes.
NOT_MET: dict[tuple[str, str], str] = {
    ("fast-law-stall-at-altitude-958", "compensator-prefilter"): (
        "hostile flight 958 of seed 1: alpha 0.00021 rad above max-lift alpha at t = 118.44 s, 10.5 km"
        " (0.00015 rad with the plant's former RK4 integration; the paper's law keeps 0.072 rad)"
    ),
}


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("path", sorted(REGRESSIONS.glob("*.json")), ids=lambda p: p.stem)
def test_regression(path, law, ssp, lowest, request):
    if (path.stem, law) in NOT_MET:
        request.applymarker(pytest.mark.xfail(strict=True, reason=NOT_MET[path.stem, law]))
    case = FlightCase.from_json(path.read_text())
    result = fly(case, ssp, law=law)
    problems = violations(case, result)
    h = result["aircraft.altitude"]
    lowest[float(h.min())] = f"{law}: {path.stem}"
    print(f"\n{path.stem} ({law}): lowest altitude {h.min():.2f} m at {result['time'][h.argmin()]:g} s")
    assert not problems, "\n".join(problems)
