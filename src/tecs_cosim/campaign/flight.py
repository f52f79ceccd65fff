"""One case flown: the task a worker receives, its scenarios run through the runner, and the row of
figures it returns (each requirement's value and pass, the trim, the priority modes, wall times)."""

from __future__ import annotations

import atexit
import os
import re
import socket
import threading
import time
from pathlib import Path

import numpy as np

from ..runner import Instances, NotTrimmed, Result, Runner
from ..scenarios import SCENARIOS
from .cases import Case, overrides
from .spec import Campaign

_ONE_CASE_PER_PROCESS = threading.Lock()  # pythonfmu FMUs share the process's interpreter
ONE_CASE_PER_PROCESS = _ONE_CASE_PER_PROCESS  # taken by every kind's task
_KEPT: dict[tuple[str, str], tuple[tuple, Instances]] = {}  # (.ssp path, engine) -> (file's identity, FMUs)


def fly(ssp: Path, overrides: dict, stop_time: float, step: float, reuse: bool = True, engine: str = "fmi") -> Result:
    """One run of a package, as `tecs-cosim run` flies it, bit for bit.

    With `reuse`, the package's FMUs are kept in this process between runs (`runner.Instances`:
    one extraction per package, FMUs reset rather than instantiated again), until the file
    changes or the process ends.

    Parameters
    ----------
    ssp : Path
        The .ssp package.
    overrides : dict
        "component.variable" -> value, applied after the package's parameter bindings.
    stop_time : float
        Length of the run [s].
    step : float
        Communication step [s].
    reuse : bool
        Keep the FMUs for the next run of the same package.
    engine : str
        "fmi" (through fmpy and the FMUs' binaries) or "python" (the FMUs' Python objects in this
        process, `in_process`: the same run, bit for bit, at less cost per step).
    """
    runner = Runner(Path(ssp), overrides)
    if not reuse:
        return runner.run(stop_time, step, engine=engine)
    return runner.run(stop_time, step, instances=_kept(runner, engine))


def _kept(runner: Runner, engine: str) -> Instances:
    """The FMUs kept for the runner's package and `engine`, made anew if its file changed since."""
    status = runner.ssp.stat()
    identity = (status.st_ino, status.st_size, status.st_mtime_ns)
    key = (str(runner.ssp), engine)
    kept = _KEPT.get(key)
    if kept is None or kept[0] != identity:
        if kept is not None:
            kept[1].close()
        kept = _KEPT[key] = (identity, Instances(runner, engine))
    return kept[1]


@atexit.register
def release_kept() -> None:
    """Free every kept FMU and delete its files (at the process's exit, or when a caller wants).

    Does nothing while a case still runs after a second (a worker ending in the middle of a case:
    the process's end frees everything).
    """
    if not _ONE_CASE_PER_PROCESS.acquire(timeout=1.0):
        return
    try:
        while _KEPT:
            _, instances = _KEPT.popitem()[1]
            instances.close()
    finally:
        _ONE_CASE_PER_PROCESS.release()


def tasks(campaign: Campaign, packages: dict[str, Path], cases: list[Case]) -> list[dict]:
    """The task of each case, as `run_case` takes it.

    Parameters
    ----------
    campaign : Campaign
        Gives the scenarios, their stop times [s] and the communication step [s].
    packages : dict
        Scenario -> its .ssp file (an absolute path: the workers open it).
    cases : list of Case
        The cases to run.
    """
    return [
        {
            "runs": [
                {
                    "scenario": s,
                    "ssp": str(packages[s]),
                    "overrides": overrides(campaign, case, s),
                    "stop_time": campaign.stop_time_of(s),
                }
                for s in campaign.scenarios
            ],
            "step": campaign.step,
        }
        for case in cases
    ]


def figure_name(requirement_name: str) -> str:
    """Column word of a requirement: its name without the parenthesis, words joined by `_`."""
    words = re.sub(r"\(.*?\)", " ", requirement_name.lower())
    return "_".join(re.findall(r"[a-z0-9]+", words))


def one_line(message, most: int = 600) -> str:
    """A message on one line of at most `most` characters: its lines joined by " | "."""
    joined = " | ".join(line.strip() for line in str(message).splitlines() if line.strip())
    return joined if len(joined) <= most else joined[: most - 3] + "..."


def _merge(errors: list[tuple[str, str]]) -> str:
    """ "scenario, scenario: message || ...": scenarios that failed alike share their message."""
    messages: dict[str, list[str]] = {}
    for scenario, message in errors:
        messages.setdefault(message, []).append(scenario)
    return " || ".join(f"{', '.join(scenarios)}: {message}" for message, scenarios in messages.items())


def scenario_figures(scenario: str, result) -> tuple[dict, dict]:
    """(columns, limits) of one complete run: each requirement's value and pass, the priority modes.

    Parameters
    ----------
    scenario : str
        The scenario flown.
    result : tecs_cosim.runner.Result
        Its complete run.
    """
    unjudgeable = SCENARIOS[scenario].unjudgeable(result)
    if unjudgeable:
        raise RuntimeError(unjudgeable)  # a case that failed, with the reason (`_run_case`)
    requirements = SCENARIOS[scenario].requirements(result)
    row, limits = {}, {}
    for r in requirements:
        column = f"{scenario}.{figure_name(r.name)}"
        row[column] = float(r.value)
        row[f"{column}.passed"] = int(r.passed)
        limits[column] = {"name": r.name, "limit": r.limit, "comparison": r.comparison, "unit": r.unit}
    priority = result["autopilot.control_priority"]
    engaged = priority != 0
    row[f"{scenario}.priority_engaged"] = int(engaged.any())
    row[f"{scenario}.priority_time"] = float(np.count_nonzero(engaged[1:]) * (result["time"][1] - result["time"][0]))
    row[f"{scenario}.passed"] = int(all(r.passed for r in requirements))
    return row, limits


def trim_figures(result) -> dict:
    """Throttle [1], thrust margin [N] and its ratio to the thrust available [1] at t = 0."""
    thrust, available = float(result["aircraft.thrust"][0]), float(result["aircraft.max_thrust"][0])
    return {
        "trim_throttle": float(result["aircraft.throttle"][0]),
        "thrust_margin": available - thrust,
        "thrust_margin_ratio": (available - thrust) / available,
    }


def run_case(task: dict, reuse: bool = True) -> dict:
    """Run every scenario of one case; never raises for a case's own failure. One case runs at a
    time in a process, whatever the number of threads of its Dask worker.

    Parameters
    ----------
    task : dict
        ``{"runs": [{"scenario", "ssp", "overrides", "stop_time"}], "step"}`` (see `tasks`), and
        optionally ``"engine"`` (`fly`'s; "fmi" if not given).
    reuse : bool
        Keep each package's FMUs in the process for the next case (see `fly`).

    Returns
    -------
    dict
        ``{"row": the result columns, "limits": figure column -> limit}``; a run that does not
        finish makes the case `failed`, with the message in `error`, and the other scenarios still
        run.
    """
    with _ONE_CASE_PER_PROCESS:
        return _run_case(task, reuse)


def _run_case(task: dict, reuse: bool) -> dict:
    started = time.perf_counter()
    row: dict = {"status": "ok", "passed": 1}
    trim: dict = {}
    figures: dict = {}
    limits: dict = {}
    errors = []
    for run in task["runs"]:
        scenario = run["scenario"]
        t0 = time.perf_counter()
        try:
            if not Path(run["ssp"]).is_file():
                raise FileNotFoundError(f"{run['ssp']} not found on {socket.gethostname()}")
            result = fly(run["ssp"], run["overrides"], run["stop_time"], task["step"], reuse, task.get("engine", "fmi"))
            flags = [name for name in result.names if name.endswith(".trimmed")]  # the plant's own word
            if flags:
                row.setdefault("trimmed", int(all(result[name][0] for name in flags)))
            if len(result.values) > 1 and not trim:
                trim = trim_figures(result)
            if not result.complete:
                raise RuntimeError(result.error)
            found, found_limits = scenario_figures(scenario, result)
            figures |= found
            limits |= found_limits
            row["passed"] &= found[f"{scenario}.passed"]
        except Exception as error:  # a case's failure is a result, never a stop
            if isinstance(error, NotTrimmed):
                row["trimmed"] = 0
            errors.append((scenario, one_line(error) or type(error).__name__))
            figures[f"{scenario}.passed"] = 0
            row["passed"] = 0
            row["status"] = "failed"
        figures[f"{scenario}.wall_time"] = time.perf_counter() - t0
    row |= trim | figures
    row["error"] = _merge(errors)
    row["wall_time"] = time.perf_counter() - started
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return {"row": row, "limits": limits}
