"""Hypothesis profiles of the flight campaigns.

    python -m pytest tests/property                              # short campaign (CI, fixed cases)
    python -m pytest tests/property --hypothesis-profile=long    # long campaign, new random cases

The short profile runs the test's explicit examples only (the same flights in every run: no
generation, no database); the long one generates and shrinks.

The campaign's tally (how many cases it flew, how many passed, the lowest altitude flown) is kept and
printed by tests/conftest.py, which the pytest-xdist controller loads too.
"""

from hypothesis import HealthCheck, Phase, settings

_COMMON = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow, HealthCheck.filter_too_much]}
settings.register_profile("ci", phases=[Phase.explicit], database=None, derandomize=True, **_COMMON)
settings.register_profile(
    "long", max_examples=300, phases=[p for p in Phase if p is not Phase.explicit], print_blob=True, **_COMMON
)
settings.load_profile("ci")
