"""Fixtures of the scenario tests: each of the paper's scenarios flown once per test session."""

import pytest

from tecs_cosim.runner import Runner
from tecs_cosim.scenarios import SCENARIOS


@pytest.fixture(scope="session")
def results(fmu_dir):
    """`results(name, law)`: the scenario flown by the runner at its step to its stop time, the
    autopilot flying `law` (default: the FMU's, the paper's), flown once for every test that asks
    (the requirement tests and the golden-result tests)."""
    cache = {}

    def get(name, law=None):
        if (name, law) not in cache:
            overrides = {} if law is None else {"autopilot.law": law}
            cache[name, law] = Runner(fmu_dir / f"{name}.ssp", overrides).run(SCENARIOS[name].stop_time)
        return cache[name, law]

    return get
