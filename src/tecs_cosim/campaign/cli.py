"""The `tecs-cosim campaign` subcommand: its options, the run, the printed summary and the maps."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from .cases import expand, run_command
from .run import run_campaign
from .spec import Campaign, CampaignError
from .summary import SUMMARY, exceedance, summarize, summary_lines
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
    p.add_argument("--dist", type=Path, default=Path("dist"), help="where the scenarios' .ssp files are")
    p.add_argument("--retry-failed", action="store_true", help="rerun the cases recorded as failed")
    p.add_argument(
        "--dry-run", action="store_true", help="print the number of cases and the first case's commands; run none"
    )
    p.set_defaults(func=command)


def command(args) -> int:
    """Run the subcommand; the exit status: 0 done, 2 a campaign or option refused, 130 interrupted."""
    try:
        campaign = Campaign.load(args.file)
        if args.workers is not None and args.workers < 1:
            raise CampaignError("--workers must be at least 1")
        out = args.out or Path("results") / f"campaign-{campaign.name}"
        if args.dry_run:
            cases = expand(campaign)
            print(f"{campaign.name}: {len(cases)} cases x {len(campaign.scenarios)} scenarios")
            for s in campaign.scenarios:
                print(f"  {run_command(campaign, cases[0], s, args.dist)}")
            return 0
        run = run_campaign(campaign, args.dist, out, args.workers, args.scheduler, args.retry_failed)
    except CampaignError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except OSError as error:  # the scheduler cannot be reached, the folder cannot be written
        print(f"error: {error}", file=sys.stderr)
        return 2
    if run.ran:
        rate = run.ran / run.elapsed * 60.0
        print(f"ran {run.ran} cases in {run.elapsed:.0f} s ({rate:.1f} cases/min); {run.skipped} already done")
    else:
        print(f"nothing to run: the {run.skipped} cases are in {out / TABLE}")
    summary = summarize(run)
    (out / SUMMARY).write_text(json.dumps(summary, indent=1) + "\n")
    for line in summary_lines(summary):
        print(line)
    paper = summary.get("paper_requirements") or {}
    worst = next((c for c in run.cases if c.id == paper.get("worst_case")), None)
    if worst is not None:
        values = paper["worst_values"]
        column = max(values, key=lambda c: exceedance(values[c], run.limits[c]))
        print(f"  alone: {run_command(campaign, worst, column.split('.')[0], args.dist)}")
    from .plots import plot_campaign  # matplotlib: only once there is something to draw

    for path in plot_campaign(run, out):
        print(f"wrote {path}")
    if run.interrupted:
        print("interrupted: rerun the same command to resume", file=sys.stderr)
        return 130
    return 0
