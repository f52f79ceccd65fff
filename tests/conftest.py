"""Shared fixtures: the FMUs are built once per test session, from the working tree, into a
temporary folder (never into dist/)."""

from pathlib import Path

import pytest

from tecs_cosim.build import build_all

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    dest = tmp_path_factory.mktemp("dist")
    build_all(ROOT, dest)
    return dest


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir) -> Path:
    return fmu_dir / "Aircraft3DoF.fmu"
