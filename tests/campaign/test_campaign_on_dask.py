"""Campaigns on a Dask LocalCluster: a failing case is a row with its message, a tiny campaign equals
`tecs-cosim run` case by case and resumes without rerunning, a worker that dies is a failed case, the
cases are submitted a few at a time."""

import csv
import json
import math
import os
import shlex
import sys
from pathlib import Path

import cloudpickle
import dask
import pytest
from dask.distributed import LocalCluster

from tecs_cosim.campaign.cases import expand
from tecs_cosim.campaign.cli import case_command
from tecs_cosim.campaign.flight import run_case
from tecs_cosim.campaign.run import run_campaign
from tecs_cosim.campaign.spec import Campaign
from tecs_cosim.cli import main

TINY = """
name = "tiny-test"
scenarios = ["airspeed-step", "altitude-step"]
stop_time = 100.0

[grid]
altitude = [7000.0, 12000.0]
airspeed = [168.62768279372554, 205.0]
mass = 6000.0

[set]
"autopilot.k_ecp" = 0.9
"""


def _read(path: Path) -> list[dict]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def cluster():
    """A running scheduler with two worker processes, reached by address like a remote one; a case
    whose worker dies is retried once, then recorded as failed."""
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    yield cluster
    cluster.close()


def test_a_case_that_fails_is_a_row_with_the_message(fmu_dir):
    def task(overrides, ssp=fmu_dir / "airspeed-step.ssp"):
        return {"runs": [{"scenario": "airspeed-step", "ssp": str(ssp), "overrides": overrides, "stop_time": 60.0}]}

    # an FMU error mid-run: a descent below sea level, which the plant refuses
    below = {
        "aircraft.initial_altitude": 200.0,
        "aircraft.initial_airspeed": 120.0,
        "setpoints.altitude_initial": -1000.0,
        "autopilot.min_altitude": -2000.0,
    }
    row = run_case(task(below) | {"step": 0.02})["row"]
    assert row["status"] == "failed" and row["passed"] == 0
    assert "below sea level" in row["error"] and row["error"].startswith("airspeed-step: t = ")
    assert row["trim_throttle"] > 0.0  # the trim was fine
    missing = run_case(task({}, fmu_dir / "none.ssp") | {"step": 0.02})["row"]
    assert missing["status"] == "failed" and "none.ssp not found on" in missing["error"]


def _scenario_json(command: str, out: Path) -> tuple[dict, dict]:
    """Run one `tecs-cosim run` command line; its JSON summary and its CSV's first row."""
    code = main([*shlex.split(command)[1:], "--out", str(out)])
    assert code in (0, 1), command
    scenario = shlex.split(command)[2]
    summary = json.loads((out / f"{scenario}.json").read_text())
    with (out / f"{scenario}.csv").open() as f:
        reader = csv.reader(f)
        header, first = next(reader), next(reader)
        priority = header.index("autopilot.control_priority")
        engaged = any(float(r[priority]) != 0.0 for r in reader) or float(first[priority]) != 0.0
    return summary, dict(zip(header, map(float, first))) | {"engaged": engaged}


def test_a_tiny_campaign_on_dask_equals_tecs_cosim_run_and_resumes(fmu_dir, tmp_path, cluster, capsys):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    out = tmp_path / "campaign"
    assert main(["campaign", str(path), "--dist", str(fmu_dir), "--out", str(out), "--workers", "2"]) == 0
    printed = capsys.readouterr().out
    assert "ran 4 cases" in printed and "paper's requirements met in both steps" in printed
    rows = {r["case_id"]: r for r in _read(out / "cases.csv")}
    campaign = Campaign.load(path)
    cases = expand(campaign)
    assert set(rows) == {c.id for c in cases}
    assert len({r["worker"] for r in rows.values()}) >= 1  # a guard: every row names a worker (measured 2)
    failed = [rows[c.id] for c in cases if c.values["airspeed"] == 205.0]
    assert failed and all(r["status"] == "failed" and r["trimmed"] == "0" for r in failed)  # the plant said so
    assert all("trim throttle" in r["error"] for r in failed)  # and the message says why
    # a guard: more than one empty set of axes (9.7 kB at 10x6 in); measured 54 kB
    assert (out / "map-passed.png").stat().st_size > 10_000 and (out / "summary.json").exists()

    # every completed case equals the same case run alone by `tecs-cosim run`
    completed = [c for c in cases if rows[c.id]["status"] == "ok"]
    assert len(completed) == 2
    for case in completed:
        row = rows[case.id]
        for k, scenario in enumerate(campaign.scenarios):
            summary, first = _scenario_json(case_command(campaign, case, scenario, fmu_dir), tmp_path / f"{case.id}{k}")
            assert summary["complete"] and len(summary["requirements"]) == 2
            for r in summary["requirements"]:
                column = f"{scenario}.{'_'.join(r['name'].split(' (')[0].split())}"
                value = math.inf if r["value"] is None else r["value"]
                assert float(row[column]) == value, column
                assert int(row[f"{column}.passed"]) == int(r["passed"]), column
            assert int(row[f"{scenario}.passed"]) == int(summary["passed"])
            assert int(row[f"{scenario}.priority_engaged"]) == int(first["engaged"])
        assert float(row["thrust_margin"]) == first["aircraft.max_thrust"] - first["aircraft.thrust"]
        assert float(row["trim_throttle"]) == first["aircraft.throttle"]
        assert row["trimmed"] == "1" and first["aircraft.trimmed"] == 1.0

    # a rerun on a running scheduler runs nothing and leaves the table as it was
    before = (out / "cases.csv").read_text()
    again = run_campaign(campaign, fmu_dir, out, scheduler=cluster.scheduler_address, progress=False)
    assert (again.ran, again.skipped) == (0, 4)
    assert (out / "cases.csv").read_text() == before

    # interrupted: a completed case never written, the last row cut while being written; those two
    # cases alone run again, to the same figures
    lines = before.splitlines(keepends=True)
    header, body = lines[0], lines[1:]
    flown = next(line for line in body[:-1] if _read_line(header, line)["status"] == "ok")
    lost = [_read_line(header, flown), _read_line(header, body[-1])]
    kept = [line for line in body[:-1] if line != flown]
    (out / "cases.csv").write_text(header + "".join(kept) + body[-1][: len(body[-1]) // 2])
    resumed = run_campaign(campaign, fmu_dir, out, scheduler=cluster.scheduler_address, progress=False)
    assert (resumed.ran, resumed.skipped) == (2, 2)
    rerun = {r["case_id"]: r for r in _read(out / "cases.csv")}
    assert set(rerun) == set(rows)
    for row in lost:
        for column, value in row.items():
            if column not in ("wall_time", "worker") and not column.endswith(".wall_time"):
                assert rerun[row["case_id"]][column] == value, column


def _read_line(header: str, line: str) -> dict:
    return next(csv.DictReader([header, line]))


def _dies_at_12_km(task):
    """A case function whose worker process dies at 12 km, as pythonfmu's exit can."""
    if task["runs"][0]["overrides"].get("aircraft.initial_altitude") == 12000.0:
        os._exit(1)
    return run_case(task)


def test_a_worker_that_dies_is_recorded_as_a_failed_case(fmu_dir, tmp_path, cluster):
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    path = tmp_path / "dies.toml"
    path.write_text('scenarios = ["altitude-step"]\nstop_time = 5.0\n[grid]\naltitude = [7000.0, 12000.0]\n')
    out = tmp_path / "out"
    run = run_campaign(
        Campaign.load(path), fmu_dir, out, scheduler=cluster.scheduler_address, case_function=_dies_at_12_km
    )
    assert run.ran == 2
    by_altitude = {r["altitude"]: r for r in _read(out / "cases.csv")}
    assert by_altitude["7000.0"]["status"] == "ok"
    assert by_altitude["12000.0"]["status"] == "failed" and "KilledWorker" in by_altitude["12000.0"]["error"]


def _numbered(task: dict) -> dict:
    return {"row": {"n": task["n"]}, "limits": {}}


def test_the_cases_are_submitted_a_few_at_a_time_in_order(cluster):
    """A long campaign's cases wait in the client, not on the scheduler: at most `_in_flight` of
    them are submitted at any time, every one is recorded, in the order given (one task at a time
    per thread: the first ones first)."""
    from types import SimpleNamespace

    from dask.distributed import Client

    from tecs_cosim.campaign.run import MIN_IN_FLIGHT, _fly_on_dask, _in_flight

    with Client(cluster.scheduler_address) as client:
        count = 3 * MIN_IN_FLIGHT
        todo = [SimpleNamespace(id=f"c{k}", index=k) for k in range(count)]
        recorded, on_scheduler = [], []

        def record(case, outcome) -> None:
            recorded.append(outcome["row"]["n"])
            on_scheduler.append(client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks)))

        assert _in_flight(client) == MIN_IN_FLIGHT  # two worker threads: the minimum
        ran, interrupted = _fly_on_dask(client, todo, [{"n": k} for k in range(count)], _numbered, record)
    assert (ran, interrupted) == (count, False)
    assert sorted(recorded) == list(range(count))
    assert max(on_scheduler) <= MIN_IN_FLIGHT, f"{max(on_scheduler)} tasks on the scheduler at once"
    assert max(recorded[:4]) < MIN_IN_FLIGHT  # the first finished are of the first submitted
