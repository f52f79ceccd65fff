"""Shared fixtures: the FMUs are built once per test session, from the installed package's FMU
sources (the working tree, for the editable install the tests run on), into a temporary folder
(never into dist/). Hypothesis keeps its files (a cache of the constants it draws from, the long
campaign's example database) in a temporary folder too, not in `.hypothesis/` of the working
directory, unless HYPOTHESIS_STORAGE_DIRECTORY names a place; a failure of the long campaign
prints the blob that reproduces it. The flight campaign's tally is kept and printed here, where
the pytest-xdist controller sees it."""

import os
import shutil
import tempfile
from collections import Counter
from pathlib import Path

import pytest

from tecs_cosim.build import build_all


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    dest = tmp_path_factory.mktemp("dist")
    build_all(dest)
    return dest


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir) -> Path:
    return fmu_dir / "Aircraft3DoF.fmu"


# The flight campaign's tally (tests/property), kept here because the pytest-xdist controller
# loads this file and not tests/property/conftest.py: each worker hands its tally over as it ends,
# and the controller prints the sum.
TALLY: Counter = Counter()
LOWEST: dict = {}  # the lowest altitude flown [m] -> the flight's law and label


@pytest.fixture(scope="session")
def lowest() -> dict:
    return LOWEST


@pytest.fixture(scope="session")
def tally() -> Counter:
    return TALLY


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    output = getattr(node, "workeroutput", {})
    TALLY.update(output.get("flight tally", {}))
    LOWEST.update(output.get("lowest altitudes", {}))


SUMMARY_LINE = "summary line"  # a test's record_property of this name is printed at the end of the run


def pytest_terminal_summary(terminalreporter):
    for report in terminalreporter.stats.get("passed", []):
        for name, text in getattr(report, "user_properties", []):
            if name == SUMMARY_LINE:
                terminalreporter.write_line(text)
    if TALLY["flown"]:
        kinds = ", ".join(f"{k[5:]}: {n}" for k, n in sorted(TALLY.items()) if k.startswith("kind "))
        terminalreporter.write_line(
            f"flight campaign: {TALLY['flown']} cases flown, {TALLY['passed']} passed, "
            f"{TALLY['reach checked']} with a reachable final setpoint checked ({kinds})"
        )
    if LOWEST:
        altitude = min(LOWEST)
        terminalreporter.write_line(f"lowest altitude flown: {altitude:.2f} m ({LOWEST[altitude]})")


_HYPOTHESIS_HOME: list[str] = []


def pytest_configure(config):
    if not os.environ.get("HYPOTHESIS_STORAGE_DIRECTORY"):
        from hypothesis.configuration import set_hypothesis_home_dir

        _HYPOTHESIS_HOME.append(tempfile.mkdtemp(prefix="tecs-hypothesis-"))
        set_hypothesis_home_dir(_HYPOTHESIS_HOME[0])


# pythonfmu 0.7.0 leaves the first FMU library it loads in the process (dlclose does not unload
# it), and that library's static destructors run after Python has finalized at process exit,
# which now and then corrupts the heap ("corrupted double-linked list", SIGABRT) after every test
# has passed. Once pytest has written everything, end the process without running them.
_exit_status = [0]


def pytest_sessionfinish(session, exitstatus):
    _exit_status[0] = int(exitstatus)
    workeroutput = getattr(session.config, "workeroutput", None)
    if workeroutput is not None:  # a pytest-xdist worker
        workeroutput["flight tally"] = dict(TALLY)
        workeroutput["lowest altitudes"] = dict(LOWEST)
    for folder in _HYPOTHESIS_HOME:
        shutil.rmtree(folder, ignore_errors=True)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    import os
    import sys

    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(_exit_status[0])
