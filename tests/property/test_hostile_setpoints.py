"""Property-based flight campaigns (issue 6): random setpoint programs, in and far outside the
envelope, from random start points and masses, flown in co-simulation through the runner. Every
flight keeps the properties of `tecs_cosim.flight_properties`.

Both control laws fly every case (the TecsController parameter `law`). A failing case is shrunk
by hypothesis and written to `new-case-<law>.json` in the test session's
temporary folder (the failure message gives the path; no test writes into the source tree); copy it
into `regressions/` under a name that says what it found and `test_regression` replays it from
then on.
"""

from pathlib import Path

import pytest
from hypothesis import event, given
from strategies import flight_cases

from tecs_autopilot.fast_law import LAWS
from tecs_cosim.flight_properties import FlightCase, fly, reachable, violations

REGRESSIONS = Path(__file__).parent / "regressions"


@pytest.fixture(scope="session")
def failed_cases(tmp_path_factory) -> Path:
    """Where a failing case is written (outside the source tree)."""
    return tmp_path_factory.mktemp("failed-cases")


@pytest.fixture(scope="session")
def ssp(fmu_dir) -> Path:
    return fmu_dir / "airspeed-step.ssp"


@pytest.mark.parametrize("law", LAWS)
@given(case=flight_cases())
def test_hostile_setpoints(case, law, ssp, tally, failed_cases):
    result = fly(case, ssp, law=law)
    problems = violations(case, result)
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


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("path", sorted(REGRESSIONS.glob("*.json")), ids=lambda p: p.stem)
def test_regression(path, law, ssp):
    case = FlightCase.from_json(path.read_text())
    problems = violations(case, fly(case, ssp, law=law))
    assert not problems, "\n".join(problems)
