"""The campaign tests' fixtures: no test leaves kept FMUs (and their extracted files) behind in the
test process, which ends without running its exit handlers (see tests/conftest.py)."""

import pytest

from tecs_cosim.campaign.flight import release_kept


@pytest.fixture(autouse=True)
def _no_kept_fmus_left():
    yield
    release_kept()
