"""`tecs-cosim run`: fly scenarios or SSP packages, write their results, judge and print their
requirements."""

from __future__ import annotations

import argparse
import math
import sys
import traceback
from pathlib import Path

from ..errors import RunError
from ..exit_codes import BAD_INPUT, FAILED, INTERRUPTED, OK
from ..in_process import ENGINES
from .options import (
    UsageError,
    _add_set_option,
    _add_variant_options,
    _print_error,
    _target,
    _variant,
    add_shared_options,
    message,
    writable_files,
    writable_folder,
)

SHOWN_WARNINGS = 3  # warnings printed of each kind (all are in the JSON)


def _print_warnings(name: str, what: str, warnings: list[str], json_path: Path) -> None:
    if warnings:
        first = f"; the first {SHOWN_WARNINGS}" if len(warnings) > SHOWN_WARNINGS else ""
        print(f"warning: {name}: {len(warnings)} {what} (all in {json_path}){first}:", file=sys.stderr)
        for line in warnings[:SHOWN_WARNINGS]:
            print(f"  {line}", file=sys.stderr)


def _judge(scenario, requirements_of: str | None, result) -> tuple[list | None, dict, str]:
    """(requirements with their measured values or None if none apply, further figures, why the
    requirements could not be judged) of a run."""
    if requirements_of is None:
        return None, {}, ""
    if scenario is None:
        return None, {}, f"the package names the requirements of {requirements_of!r}, which this version does not know"
    if not result.complete:
        return [], {}, ""
    too_short = scenario.unjudgeable(result)
    if too_short:
        return [], {}, too_short
    try:
        return scenario.requirements(result), scenario.figures(result), ""
    except KeyError as error:
        return [], {}, f"the requirements of {scenario.name} cannot be judged on these results: {error.args[0]}"


def _summary(name: str, ssp: Path, runner, scenario, args, stop_time: float) -> dict:
    """The JSON summary's fields known before the run."""
    return {
        "scenario": name,
        "ssp": str(ssp),
        "requirements_of": runner.package.requirements,  # the scenario the package names, or None
        "description": scenario.description if scenario else "",
        "step": args.step,
        "stop_time": stop_time,
    }


def _simulate(name: str, ssp: Path, args, files):
    """Run one package, its CSV written as it goes; (runner, scenario, stop time, result)."""
    from tqdm import tqdm

    from ..runner import Runner
    from ..scenarios import SCENARIOS

    runner = Runner(ssp, dict(args.set or []) | dict(args.set_string or []))
    scenario = SCENARIOS.get(runner.package.requirements)
    stop_time = args.stop_time if args.stop_time is not None else runner.package.stop_time
    total = int(stop_time / args.step) if args.step > 0 and math.isfinite(stop_time / args.step) else 0
    with tqdm(total=total, desc=name, unit="step", leave=False, disable=None, mininterval=0.5) as bar:

        def progress(done, total):
            if done % 500 == 0 or done == total:
                bar.n = done
                bar.refresh()

        def record(names):
            files.start(_summary(name, ssp, runner, scenario, args, stop_time))
            return files.stream(names)

        result = runner.run(stop_time, args.step, progress, record, engine=args.engine)
    return runner, scenario, stop_time, result


def run_one(name: str, ssp: Path, args: argparse.Namespace) -> tuple[int, list]:
    """Run one SSP; write its results (see `results.RunFiles`); return (exit code, requirements).

    The package says which scenario's requirements judge it (none: the run is not judged)."""
    from .. import plots
    from ..results import RunFiles

    files = RunFiles(args.out, name)
    writable_files(*files.all)
    try:
        runner, scenario, stop_time, result = _simulate(name, ssp, args, files)
    except RunError as error:
        if getattr(args, "debug", False):
            traceback.print_exc()
        _print_error(f"{name}: {message(error)}")
        return BAD_INPUT, []
    requirements, figures, unjudged = _judge(scenario, runner.package.requirements, result)
    if not result.complete:
        passed = False
    elif requirements is None or unjudged:
        passed = None  # not judged: no requirements, or they cannot be evaluated
    else:
        passed = all(r.passed for r in requirements)
    summary = {
        **_summary(name, ssp, runner, scenario, args, stop_time),
        "requirements": None if requirements is None else [r.as_dict() for r in requirements],
        "passed": passed,
        "unjudged": unjudged or None,
        **figures,
    }
    try:
        csv_path = files.finish(result, summary)
        if scenario is not None and result.complete and not unjudged:
            scenario.plot(result, files.png, scenario.title)
        else:
            plots.plot_generic(result, files.png, name + ("" if result.complete else " (incomplete)"))
    except OSError as error:
        _print_error(f"{name}: cannot write the results: {error}")
        return FAILED, []
    return _report(name, result, files, csv_path, requirements, unjudged, passed)


def _report(name: str, result, files, csv_path: Path, requirements, unjudged: str, passed) -> tuple[int, list]:
    """Print what a run did not pass or could not do, and its warnings; (exit code, requirements)."""
    if not result.complete:
        _print_error(f"{name}: {result.error}")
        print(
            f"  the results up to t = {result['time'][-1]:g} s are in {csv_path} (incomplete, see {files.json})",
            file=sys.stderr,
        )
    _print_warnings(name, "unit warnings", result.warnings, files.json)
    _print_warnings(name, "FMU warnings", result.fmu_warnings, files.json)
    if not result.complete:
        return (INTERRUPTED if result.stopped_by == "interrupted" else FAILED), requirements or []
    if unjudged:
        _print_error(f"{name}: {unjudged}")
        return FAILED, []
    if requirements is None:
        print(f"{name}: no requirements: the package names no scenario to judge its run by (not judged)")
        return OK, []
    return (OK if passed else FAILED), requirements


def run(args: argparse.Namespace) -> int:
    """Run scenarios or SSP packages and print their requirement tables."""
    from ..scenarios import SCENARIOS

    if args.all == bool(args.target):
        raise UsageError("give one scenario or .ssp file, or --all")
    from ..results import RunFiles

    targets = [_target(name, args.dist) for name in (SCENARIOS if args.all else [args.target])]
    writable_folder(args.out)
    for name, _ in targets:
        writable_files(*RunFiles(args.out, name).all)
    if args.replace or args.trim:  # each package varied, written beside its results and flown from there
        # --set and --set-string go into its parameter sets too: the package kept is the one flown
        # (flown alone, or built into one FMU, it flies the same)
        values = dict(args.set or []) | dict(args.set_string or [])
        targets = [(name, _variant(ssp, args.out / f"{name}.ssp", args, values)) for name, ssp in targets]
    code = 0
    rows = []
    wrote = False
    for name, ssp in targets:
        status, requirements = run_one(name, ssp, args)
        rows += [(name, r) for r in requirements]
        code = max(code, status)
        wrote |= status != BAD_INPUT
        if status == INTERRUPTED:
            break
    if rows:
        width = max(len(r.name) for _, r in rows)
        named = max(14, *(len(name) for name, _ in rows))
        print(f"{'scenario':<{named}} {'requirement':<{width}} {'measured':>12} {'limit':>12}  result")
        for name, r in rows:
            value = f"{r.value:.4g}" if math.isfinite(r.value) else "never"
            limit = f"{r.comparison} {r.limit:.4g}"
            verdict = "pass" if r.passed else "FAIL"
            print(f"{name:<{named}} {r.name:<{width}} {value:>8} {r.unit:<3} {limit:>12}  {verdict}")
    if wrote:
        print(f"results in {args.out}/")
    return code


def _add_run(commands) -> None:
    """The `run` subcommand."""
    run_p = commands.add_parser(
        "run",
        help="co-simulate a scenario or any SSP package; write CSV, JSON and plot",
        description="Co-simulate an SSP package with the project's runner (fmpy's FMI layer, parameter "
        "bindings applied, units checked, fixed stepping order) and check the scenario's requirements. "
        "Writes <out>/<name>.csv (time, then <component>.<variable>), <out>/<name>.json (requirements "
        "with measured value, limit and pass/fail) and <out>/<name>.png. A run stopped by an FMU error or "
        'Ctrl-C keeps its steps in <out>/<name>.incomplete.csv instead (the JSON says "complete": false); '
        "exit codes: see tecs-cosim --help.",
    )
    run_p.add_argument("target", nargs="?", help="scenario name (see `tecs-cosim list`) or path of an .ssp file")
    run_p.add_argument("--all", action="store_true", help="run every scenario (see `tecs-cosim list`)")
    add_shared_options(run_p, "--out", "--dist", "--step")
    run_p.add_argument("--stop-time", type=float, help="simulated time [s] (default: the scenario's)")
    run_p.add_argument(
        "--engine",
        choices=ENGINES,
        default="fmi",
        help="how the FMUs are run: fmi (through fmpy and each FMU's binary, the default) or python (each "
        "pythonfmu FMU's Python object in this process, called as its binary would: the same results bit for "
        "bit at less cost per step; any other FMU through FMI)",
    )
    _add_set_option(
        run_p,
        "COMPONENT.VARIABLE=VALUE",
        "override a parameter after the SSD's bindings, e.g. --set autopilot.k_h=0.02",
    )
    _add_variant_options(run_p)
    run_p.set_defaults(func=run)


def add_parser(commands) -> None:
    """Add the `run` subcommand to `commands` (the main parser's subparsers)."""
    _add_run(commands)
