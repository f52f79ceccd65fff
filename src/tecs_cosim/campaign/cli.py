"""The `tecs-cosim campaign` subcommand: its options, the run, the printed summary and the maps."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..cli import add_shared_options, run_command_line
from ..exit_codes import BAD_INPUT, INTERRUPTED, OK
from ..in_process import ENGINES
from . import hostile
from .cases import expand, overrides
from .run import engine_of, load, run_campaign
from .spec import CampaignError
from .summary import SUMMARY, exceedance, hostile_lines, summarize, summarize_hostile, summary_lines
from .table import TABLE


def add_parser(commands) -> None:
    """Add the `campaign` subcommand to tecs-cosim's subparsers `commands`."""
    p = commands.add_parser(
        "campaign",
        help="run a verification campaign (grid or samples of trim points, masses, parameters) on Dask",
        description="Run every case of a campaign file (see campaigns/ and the README) through the runner "
        "on Dask: a LocalCluster, or the scheduler at --scheduler. Cases stream into <out>/cases.csv; a "
        "rerun skips the cases already there. Prints the summary; writes summary.json and heat maps.",
    )
    p.add_argument("file", type=Path, help="campaign file (TOML)")
    p.add_argument("--out", type=Path, help="output folder (default: results/campaign-<name>)")
    p.add_argument("--workers", type=int, help="worker processes of the LocalCluster (default: CPU count)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    add_shared_options(p, "--dist")
    p.add_argument("--retry-failed", action="store_true", help="rerun the cases recorded as failed")
    p.add_argument(
        "--engine",
        choices=ENGINES,
        help="how the workers run the FMUs: fmi (through fmpy and each FMU's binary, the default unless the "
        "file's `engine` says) or python (the FMUs' Python objects in the worker, the same results bit for "
        "bit at less cost per step)",
    )
    p.add_argument(
        "--dry-run", action="store_true", help="print the number of cases and the first case's commands; run none"
    )
    p.set_defaults(func=command)


def command(args) -> int:
    """Run the subcommand; its exit code (`exit_codes`): done, bad input (a campaign or option refused) or
    interrupted."""
    try:
        campaign = load(args.file)
        if args.workers is not None and args.workers < 1:
            raise CampaignError("--workers must be at least 1")
        out = args.out or Path("results") / f"campaign-{campaign.name}"
        engine = engine_of(campaign, args.engine)
        if args.dry_run and campaign.kind == hostile.KIND:
            cases = hostile.expand(campaign)
            print(f"{campaign.name}: {len(cases)} hostile flights on {hostile.PACKAGE}")
            print(f"  {hostile_command(cases[0], args.dist, campaign.step)}")
            return OK
        if args.dry_run:
            cases = expand(campaign)
            print(f"{campaign.name}: {len(cases)} cases x {len(campaign.scenarios)} scenarios")
            for s in campaign.scenarios:
                print(f"  {case_command(campaign, cases[0], s, args.dist)}")
            return OK
        run = run_campaign(campaign, args.dist, out, args.workers, args.scheduler, args.retry_failed, engine=engine)
    except CampaignError as error:
        print(f"error: {error}", file=sys.stderr)
        return BAD_INPUT
    except OSError as error:  # the scheduler cannot be reached, the folder cannot be written
        print(f"error: {error}", file=sys.stderr)
        return BAD_INPUT
    if run.ran:
        rate = run.ran / run.elapsed * 60.0
        print(f"ran {run.ran} cases in {run.elapsed:.0f} s ({rate:.1f} cases/min); {run.skipped} already done")
    else:
        print(f"nothing to run: the {run.skipped} cases are in {out / TABLE}")
    if campaign.kind == hostile.KIND:
        return _hostile_report(campaign, run, out, args.dist)
    summary = summarize(run)
    (out / SUMMARY).write_text(json.dumps(summary, indent=1) + "\n")
    for line in summary_lines(summary):
        print(line)
    paper = summary.get("paper_requirements") or {}
    worst = next((c for c in run.cases if c.id == paper.get("worst_case")), None)
    if worst is not None:
        values = paper["worst_values"]
        column = max(values, key=lambda c: exceedance(values[c], run.limits[c]))
        print(f"  alone: {case_command(campaign, worst, column.split('.')[0], args.dist)}")
    from .plots import plot_campaign  # matplotlib: only once there is something to draw

    for path in plot_campaign(run, out):
        print(f"wrote {path}")
    return _exit_code(run)


def _exit_code(run) -> int:
    """INTERRUPTED (and how to resume) for a campaign run that was interrupted, else OK."""
    if run.interrupted:
        print("interrupted: rerun the same command to resume", file=sys.stderr)
        return INTERRUPTED
    return OK


def _hostile_report(campaign, run, out: Path, dist: Path) -> int:
    """Print and write a hostile campaign's tally; write a regression case file per failing case."""
    summary = summarize_hostile(run)
    summary["regressions"] = [p.name for p in hostile.write_regressions(run.cases, run.rows, out)]
    (out / SUMMARY).write_text(json.dumps(summary, indent=1) + "\n")
    for line in hostile_lines(summary):
        print(line)
    if summary["regressions"]:
        print(f"wrote {len(summary['regressions'])} regression case files into {out / hostile.REGRESSIONS}")
        first = next(c for c in run.cases if c.id in run.rows and run.rows[c.id].get("passed") != 1)
        print(f"  alone: {hostile_command(first, dist, campaign.step)}")
    return _exit_code(run)


def case_command(campaign, case, scenario: str, dist: Path) -> str:
    """The `tecs-cosim run` command that flies one scenario of one case alone."""
    return run_command_line(
        scenario, dist, campaign.stop_time_of(scenario), campaign.step, overrides(campaign, case, scenario)
    )


def hostile_command(case, dist: Path, step: float) -> str:
    """The `tecs-cosim run` command that flies one hostile case alone (`step` [s])."""
    return run_command_line(hostile.PACKAGE, dist, case.case.stop_time, step, case.case.overrides())
