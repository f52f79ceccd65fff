"""Fixtures of the contract tests that make many instances."""

import pytest
from fmpy import extract

from tecs_cosim.contract import FMUS


@pytest.fixture(scope="module")
def unzipped(fmu_dir, tmp_path_factory) -> dict:
    """Each FMU extracted once for a module's many instances."""
    return {model: extract(str(fmu_dir / f"{model}.fmu"), str(tmp_path_factory.mktemp(model))) for model in FMUS}
