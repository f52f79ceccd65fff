"""A campaign run: the packages checked, the cases not yet in the table submitted to the cluster,
each result appended to the table as it arrives, `campaign.json` kept with the figures' limits."""

from __future__ import annotations

import io
import itertools
import json
import os
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

from ..in_process import ENGINES
from . import hostile
from .cases import Case, case_columns, expand
from .cluster import client
from .flight import one_line, run_case, tasks
from .hostile import HostileCampaign
from .spec import TRIM_AXES, Campaign, CampaignError, read
from .table import TABLE, ResultTable, column_rank

META = "campaign.json"


@dataclass
class CampaignRun:
    """What a call of `run_campaign` did.

    Parameters
    ----------
    name : str
        The campaign's name.
    cases : list of Case or HostileCase
        Every case of the campaign.
    rows : dict
        case_id -> row, for this campaign's cases recorded so far.
    limits : dict
        Figure column -> its requirement's name, limit, comparison and unit.
    ran : int
        Cases run by this call.
    skipped : int
        Cases found already done.
    elapsed : float
        From the first submission to the last result [s].
    startup : float
        To start or reach the cluster [s].
    out : Path
        The output folder.
    interrupted : bool
        Stopped by a KeyboardInterrupt.
    """

    name: str
    cases: list[Case] | list[hostile.HostileCase]
    rows: dict[str, dict]
    limits: dict
    ran: int
    skipped: int
    elapsed: float
    startup: float
    out: Path
    interrupted: bool = False


def load(path: Path) -> Campaign | HostileCampaign:
    """Read and check a campaign file of either kind (its `kind`: ``"envelope"``, the default, or
    ``"hostile"``); its name defaults to the file's stem. Raises CampaignError naming the file."""
    path = Path(path)
    data = read(path)
    if data.get("kind", "envelope") == hostile.KIND:
        return HostileCampaign.from_dict(data, default_name=path.stem)
    return Campaign.from_dict(data, default_name=path.stem)


def _plan(campaign: Campaign | HostileCampaign, dist: Path) -> tuple:
    """(cases, the tasks of some cases, the workers' function, a case's columns, the header's
    order) of a campaign of either kind."""
    packages = check_names(campaign, dist)
    if isinstance(campaign, HostileCampaign):
        return (
            hostile.expand(campaign),
            lambda todo: hostile.tasks(campaign, packages, todo),
            hostile.run_flight,
            hostile.case_columns,
            hostile.column_rank,
        )
    return (
        expand(campaign),
        lambda todo: tasks(campaign, packages, todo),
        run_case,
        case_columns,
        column_rank(campaign.scenarios),
    )


def check_names(campaign: Campaign, dist: Path) -> dict[str, Path]:
    """The .ssp of each scenario, after checking that it exists and that every parameter the
    campaign sets is a variable of its component (so a typo fails once, not in every case)."""
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd

    names = set(campaign.fixed) | {a for a in (*campaign.grid, *campaign.random) if a not in TRIM_AXES}
    packages = {}
    for scenario in campaign.scenarios:
        ssp = (Path(dist) / f"{scenario}.ssp").resolve()
        if not ssp.is_file():
            raise CampaignError(f"{ssp} not found; build the packages with `python build_fmus.py`")
        ssd = read_ssd(str(ssp))
        variables = {}
        with zipfile.ZipFile(ssp) as z:
            for element in ssd.system.elements:
                md = read_model_description(io.BytesIO(z.read(element.source)), validate=False)
                variables[element.name] = {v.name for v in md.modelVariables}
        for name in sorted(names):
            component, _, variable = name.partition(".")
            if component not in variables:
                raise CampaignError(f"{name}: no component {component!r} in {ssp.name} ({', '.join(variables)})")
            if variable not in variables[component]:
                raise CampaignError(f"{name}: {component} has no variable {variable!r}")
        packages[scenario] = ssp
    return packages


def run_campaign(
    campaign: Campaign | HostileCampaign,
    dist: Path,
    out: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    retry_failed: bool = False,
    progress: bool = True,
    case_function=None,
    engine: str | None = None,
) -> CampaignRun:
    """Run the campaign's cases not yet in `<out>/cases.csv` and append each as it finishes.

    Parameters
    ----------
    campaign : Campaign or HostileCampaign
        What to run.
    dist : Path
        The folder of the scenarios' .ssp files.
    out : Path
        The output folder (created).
    workers, scheduler
        The cluster, as for `cluster.client`.
    retry_failed : bool
        Run the cases recorded as failed again.
    progress : bool
        Show a progress bar.
    case_function : callable, optional
        What the workers call per task (default: the kind's, `flight.run_case` or
        `hostile.run_flight`; a test substitutes one).
    engine : str, optional
        How the workers run the FMUs (`engine_of`): "fmi" or "python"; default the file's `engine`,
        else "fmi". Every case's result is the same bit for bit; a case is the same case either way.
    """
    from tqdm import tqdm

    engine = engine_of(campaign, engine)
    cases, make_tasks, kind_function, columns, rank = _plan(campaign, dist)
    case_function = case_function or kind_function
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table = ResultTable(out / TABLE, rank)
    meta_path = out / META
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    limits = dict(meta.get("limits", {}))
    done = table.done()
    todo = [c for c in cases if c.id not in done or (retry_failed and done[c.id].get("status") != "ok")]
    _write_meta(meta_path, campaign, limits)
    started = time.perf_counter()
    ran, interrupted, elapsed, startup = 0, False, 0.0, 0.0
    if todo:
        with client(workers, scheduler) as dask_client:
            startup = time.perf_counter() - started
            bar = tqdm(
                total=len(cases),
                initial=len(cases) - len(todo),
                unit="case",
                desc=campaign.name,
                disable=None if progress else True,
            )
            failed = 0

            def record(case, outcome) -> None:
                nonlocal failed
                row = columns(case) | outcome["row"]
                table.append(row)
                if outcome["limits"].keys() - limits.keys():
                    limits.update(outcome["limits"])
                    _write_meta(meta_path, campaign, limits)
                failed += row["status"] != "ok"
                bar.set_postfix(failed=failed, refresh=False)
                bar.update()

            t0 = time.perf_counter()
            try:
                todo_tasks = [task | {"engine": engine} for task in make_tasks(todo)]
                ran, interrupted = _fly_on_dask(dask_client, todo, todo_tasks, case_function, record)
            finally:
                elapsed = time.perf_counter() - t0
                bar.close()
    recorded = table.done()
    rows = {c.id: recorded[c.id] for c in cases if c.id in recorded}
    if len(rows) == len(cases):  # complete: in case order (rows of cases no longer in the file last)
        position = {c.id: c.index for c in cases}
        table.sort(lambda row: position.get(row["case_id"], len(cases)))
    return CampaignRun(
        campaign.name, cases, rows, limits, ran, len(cases) - len(todo), elapsed, startup, out, interrupted
    )


def engine_of(campaign: Campaign | HostileCampaign, chosen: str | None = None) -> str:
    """The engine the workers run the FMUs with: `chosen` (the command line's), else the file's
    `engine`, else "fmi" (through fmpy and each FMU's binary; "python": the FMUs' Python objects in
    the worker's process, `tecs_cosim.in_process`). CampaignError for another value."""
    engine = chosen if chosen is not None else campaign.source.get("engine", "fmi")
    if engine not in ENGINES:
        raise CampaignError(f"engine {engine!r}: one of {', '.join(ENGINES)}")
    return engine


IN_FLIGHT = 2  # tasks kept on the cluster per worker thread (at least MIN_IN_FLIGHT in all)
MIN_IN_FLIGHT = 16


def _in_flight(dask_client) -> int:
    """How many tasks to keep submitted: a few per worker thread the cluster has now. The rest wait
    here, not on the scheduler. Measured on a LocalCluster of one worker with 9 500 tasks of 2 s:
    all submitted at once, the client's process took 72 s of CPU in 80 s, 3.6 s with 16 at a time;
    in a hostile campaign (flights of about 12 s) it takes 3.4 % of a core either way, and 200 MB
    instead of 350 MB, with no burst of submissions at the start."""
    return max(MIN_IN_FLIGHT, IN_FLIGHT * sum(dask_client.nthreads().values()))


def _fly_on_dask(dask_client, todo: list, tasks, case_function, record) -> tuple[int, bool]:
    """Submit a task per case (`tasks`, in `todo`'s order), `_in_flight` at a time, and
    `record(case, outcome)` each as it finishes; a task that raised or whose worker died is a failed
    case. Ctrl-C cancels what is submitted. Returns (cases recorded, interrupted)."""
    from dask.distributed import as_completed

    waiting = iter(zip(todo, tasks))
    futures = {}

    def submit(count: int) -> list:
        """Submit up to `count` more tasks, in order; the futures."""
        submitted = []
        for case, task in itertools.islice(waiting, max(count, 0)):
            key = f"case-{case.id}-{os.urandom(3).hex()}"
            future = dask_client.submit(case_function, task, key=key, pure=False, priority=-case.index)
            futures[future] = case
            submitted.append(future)
        return submitted

    ran = 0
    try:
        completed = as_completed(submit(_in_flight(dask_client)))
        for future in completed:
            case = futures.pop(future)
            try:
                outcome = future.result()
            except Exception as error:  # a worker that died (KilledWorker), a task that raised
                message = one_line(f"{type(error).__name__}: {error}")
                outcome = {"row": {"status": "failed", "passed": 0, "error": message}, "limits": {}}
            future.release()
            record(case, outcome)
            ran += 1
            completed.update(submit(_in_flight(dask_client) - len(futures)))
    except KeyboardInterrupt:
        dask_client.cancel(list(futures))
        return ran, True
    return ran, False


def _write_meta(path: Path, campaign: Campaign, limits: dict) -> None:
    columns = {
        "altitude": "m",
        "airspeed": "m/s (true)",
        "mach": "1",
        "mass": "kg",
        "thrust_margin": "N",
        "thrust_margin_ratio": "1",
        "trim_throttle": "1",
        "wall_time": "s",
    }
    if isinstance(campaign, HostileCampaign):  # no scenario columns; a flight's length instead
        columns["stop_time"] = "s"
    else:
        columns |= {f"{s}.priority_time": "s" for s in campaign.scenarios}
        columns |= {f"{s}.wall_time": "s" for s in campaign.scenarios}
    columns |= {k: v["unit"] for k, v in limits.items()}
    meta = {"name": campaign.name, "definition": campaign.source, "units": columns, "limits": limits}
    path.write_text(json.dumps(meta, indent=1, default=repr) + "\n")
