"""Command-line interface: `tecs-cosim <command>`; `tecs-cosim --help` lists the commands."""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
from pathlib import Path

from .climb_design import CLIMB_TABLE_PATH
from .closed_loop import SCHEDULE_PATH
from .plots import plot_plant_run
from .single_fmu import simulate

DEFAULT_DIST = Path("dist")


def _parse_assignment(text: str) -> tuple[str, float | bool]:
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    if value.lower() in ("true", "false"):
        return name.strip(), value.lower() == "true"
    try:
        return name.strip(), float(value)
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"{text!r}: value is not a number or true/false") from error


def _add_set_option(parser: argparse.ArgumentParser, metavar: str, help_text: str) -> None:
    parser.add_argument(
        "--set", type=_parse_assignment, action="append", metavar=metavar, help=f"{help_text} (repeatable)"
    )


def write_csv(result, path: Path) -> None:
    """One row per communication point, first column `time`."""
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(result.names)
        writer.writerows(result.values.tolist())


def fly_trim(args: argparse.Namespace) -> int:
    """Fly the plant FMU alone with its inputs held at the trim it reports."""
    fmu = args.fmu
    if not fmu.exists():
        print(f"error: {fmu} not found; build it with `python build_fmus.py`", file=sys.stderr)
        return 2
    start_values = dict(args.set or [])
    try:
        result = simulate(fmu, args.stop_time, args.step, start_values)
    except (RuntimeError, KeyError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    args.out.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = args.out / "fly-trim.csv", args.out / "fly-trim.png"
    write_csv(result, csv_path)
    plot_plant_run(result, png_path, f"Aircraft3DoF at its trim, inputs held ({fmu.name})")
    h, v = result["altitude"], result["true_airspeed"]
    print(f"Aircraft3DoF flown {args.stop_time:g} s at its trim, step {args.step:g} s")
    print(f"  start: altitude {h[0]:.3f} m, true airspeed {v[0]:.4f} m/s, Mach {result['mach'][0]:.4f}")
    print(
        f"  trim:  alpha {math.degrees(result['angle_of_attack'][0]):.3f} deg, "
        f"elevator {math.degrees(result['elevator'][0]):.3f} deg, throttle {result['throttle'][0]:.4f}"
    )
    print(f"  worst drift: altitude {abs(h - h[0]).max():.2e} m, airspeed {abs(v - v[0]).max():.2e} m/s")
    print(f"  wrote {csv_path} and {png_path}")
    return 0


def design_gains(args: argparse.Namespace) -> int:
    """Trim, linearize and tune the inner loops over the envelope grid; write the schedule."""
    import time
    import warnings

    import numpy as np

    from .gain_design import AIRSPEEDS, ALTITUDES, design_schedule, write_schedule

    total = len(ALTITUDES) * len(AIRSPEEDS)
    done = [0]
    started = time.perf_counter()

    def progress():
        done[0] += 1
        if done[0] % 20 == 0 or done[0] == total:
            print(f"\r  {done[0]}/{total} operating points", end="", flush=True)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # python-control's conversions warn about ill-conditioned forms
        table = design_schedule(progress=progress)
    write_schedule(table, args.out)
    print(f"\nwrote {args.out} in {time.perf_counter() - started:.0f} s")
    trimmed = [(i, j) for i, row in enumerate(table["status"]) for j, status in enumerate(row) if status == "trimmed"]
    achieved = table["achieved"]
    for name in ("throttle_phase_margin", "pitch_phase_margin", "pitch_gain_margin"):
        values = [achieved[name][i][j] for i, j in trimmed if achieved[name][i][j] is not None]
        print(f"  {name}: worst {min(values):.1f} over {len(trimmed)} points inside the envelope")
    for name in ("throttle_bandwidth", "pitch_bandwidth"):
        values = np.array([achieved[name][i][j] for i, j in trimmed])
        print(f"  {name}: {values.min():.2f} .. {values.max():.2f} rad/s")
    return 0


def design_climb(args: argparse.Namespace) -> int:
    """Compute the best-rate-of-climb table of the SetpointSchedule's climb mode."""
    from .climb_design import design_climb_table, write_table

    table = design_climb_table()
    write_table(table, args.out)
    print(f"wrote {args.out}: {len(table['altitudes'])} altitudes x {len(table['masses'])} masses")
    return 0


def _target(text: str, dist: Path) -> tuple[str, Path, object]:
    """(name, .ssp path, Scenario or None) of a scenario name or an .ssp path."""
    from .scenarios import SCENARIOS

    if text in SCENARIOS:
        return text, dist / f"{text}.ssp", SCENARIOS[text]
    path = Path(text)
    if path.suffix == ".ssp" or path.exists():
        return path.stem, path, SCENARIOS.get(path.stem) if path.stem in SCENARIOS else None
    raise SystemExit(f"error: {text!r} is neither a scenario ({', '.join(SCENARIOS)}) nor an .ssp file")


def _plot(name: str, scenario, result, path: Path) -> None:
    from . import plots

    if scenario is None or not result.complete:
        plots.plot_generic(result, path, f"{name}" + ("" if result.complete else " (incomplete)"))
    elif scenario.name in ("airspeed-step", "altitude-step"):
        plots.plot_step(result, path, f"{scenario.name}: {scenario.description}")
    elif scenario.name == "max-climb":
        from .climb_design import flight_envelope

        envelope = flight_envelope(float(result["aircraft.mass"].mean()))
        plots.plot_climb(result, envelope, path, f"{scenario.name}: {scenario.description}")
    else:
        plots.plot_resilience(result, path, f"{scenario.name}: {scenario.description}")


def run_one(name: str, ssp: Path, scenario, args: argparse.Namespace) -> tuple[bool, list]:
    """Run one SSP; write <out>/<name>.csv, .json and .png; return (passed, requirements)."""
    import json

    from tqdm import tqdm

    from .runner import RunError, Runner

    stop_time = args.stop_time or (scenario.stop_time if scenario else None)
    if stop_time is None:
        stop_time = _default_stop_time(ssp)
    try:
        runner = Runner(ssp, dict(args.set or []))
        bar = tqdm(total=int(stop_time / args.step), desc=name, unit="step", leave=False, disable=None, mininterval=0.5)

        def progress(done, total):
            if done % 500 == 0 or done == total:
                bar.n = done
                bar.refresh()

        result = runner.run(stop_time, args.step, progress)
        bar.close()
    except RunError as error:
        print(f"error: {name}: {error}", file=sys.stderr)
        return False, []
    try:
        args.out.mkdir(parents=True, exist_ok=True)
        write_csv(result, args.out / f"{name}.csv")
        requirements = scenario.requirements(result) if scenario and result.complete else []
        extra = {}
        if scenario and scenario.name == "max-climb" and result.complete:
            from .scenarios import climb_figures

            extra = climb_figures(result)
        summary = {
            "scenario": name,
            "ssp": str(ssp),
            "description": scenario.description if scenario else "",
            "step": args.step,
            "stop_time": stop_time,
            "simulated_time": float(result["time"][-1]),
            "complete": result.complete,
            "error": result.error,
            "requirements": [r.as_dict() for r in requirements],
            "passed": bool(result.complete and all(r.passed for r in requirements)),
            **extra,
        }
        (args.out / f"{name}.json").write_text(json.dumps(summary, indent=1) + "\n")
        _plot(name, scenario, result, args.out / f"{name}.png")
    except OSError as error:
        print(f"error: {name}: cannot write the results: {error}", file=sys.stderr)
        return False, []
    if not result.complete:
        print(f"error: {name}: {result.error}", file=sys.stderr)
        print(f"  the results up to t = {result['time'][-1]:g} s are in {args.out}", file=sys.stderr)
    return summary["passed"], requirements


def _default_stop_time(ssp: Path) -> float:
    """The SSD's DefaultExperiment stopTime, or 60 s."""
    import xml.etree.ElementTree as ET
    import zipfile

    try:
        with zipfile.ZipFile(ssp) as z:
            root = ET.fromstring(z.read("SystemStructure.ssd"))
        experiment = root.find("{http://ssp-standard.org/SSP1/SystemStructureDescription}DefaultExperiment")
        return float(experiment.get("stopTime"))
    except (OSError, KeyError, TypeError, AttributeError, ValueError, zipfile.BadZipFile):
        return 60.0


def run(args: argparse.Namespace) -> int:
    """Run scenarios or SSP packages and print their requirement tables."""
    from .scenarios import SCENARIOS

    if args.all == bool(args.target):
        print("error: give one scenario or .ssp file, or --all", file=sys.stderr)
        return 2
    targets = [_target(name, args.dist) for name in (SCENARIOS if args.all else [args.target])]
    failed = []
    rows = []
    for name, ssp, scenario in targets:
        if not ssp.exists():
            print(f"error: {ssp} not found; build the packages with `python build_fmus.py`", file=sys.stderr)
            return 2
        passed, requirements = run_one(name, ssp, scenario, args)
        rows += [(name, r) for r in requirements]
        if not passed:
            failed.append(name)
    if rows:
        width = max(len(r.name) for _, r in rows)
        print(f"{'scenario':<14} {'requirement':<{width}} {'measured':>12} {'limit':>12}  result")
        for name, r in rows:
            value = f"{r.value:.4g}" if math.isfinite(r.value) else "never"
            limit = f"{r.comparison} {r.limit:.4g}"
            print(f"{name:<14} {r.name:<{width}} {value:>8} {r.unit:<3} {limit:>12}  {'pass' if r.passed else 'FAIL'}")
    print(f"results in {args.out}/")
    return 1 if failed else 0


def list_scenarios(args: argparse.Namespace) -> int:
    from .scenarios import SCENARIOS

    for s in SCENARIOS.values():
        print(f"{s.name:<14} {s.stop_time:6.0f} s  {s.figure:<13} {s.description}")
    return 0


def write_ssp(args: argparse.Namespace) -> int:
    from .ssp import write_ssp_sources

    for path in write_ssp_sources():
        print(f"wrote {path}")
    return 0


def host_env(args: argparse.Namespace) -> int:
    from .host_env import shell_lines

    try:
        print(shell_lines())
    except FileNotFoundError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tecs-cosim", description="TECS autopilot and Citation II co-simulation.")
    commands = parser.add_subparsers(dest="command", required=True)

    fly = commands.add_parser(
        "fly-trim",
        help="fly the Aircraft3DoF FMU alone, inputs held at its trim; write CSV and plot",
        description="Fly dist/Aircraft3DoF.fmu with its inputs at the trim it computes from its parameters.",
    )
    fly.add_argument("--fmu", type=Path, default=DEFAULT_DIST / "Aircraft3DoF.fmu", help="plant FMU")
    fly.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    fly.add_argument("--stop-time", type=float, default=120.0, help="simulated time [s] (default 120)")
    fly.add_argument("--step", type=float, default=0.02, help="communication step [s] (default 0.02)")
    _add_set_option(fly, "NAME=VALUE", "set a parameter before initialization, e.g. --set initial_altitude=3000")
    fly.set_defaults(func=fly_trim)

    design = commands.add_parser(
        "design-gains",
        help="design the TECS inner-loop gain schedule over the envelope (python-control)",
        description="Trim and linearize the plant at every grid point, tune the throttle and pitch "
        "loops, write the schedule that the TecsController FMU bundles, with the margins achieved.",
    )
    design.add_argument("--out", type=Path, default=SCHEDULE_PATH, help=f"output file (default: {SCHEDULE_PATH})")
    design.set_defaults(func=design_gains)

    climb = commands.add_parser(
        "design-climb",
        help="compute the best-rate-of-climb speed table of the SetpointSchedule FMU",
        description="Best-rate-of-climb speed per altitude and mass from full-throttle steady-climb trims.",
    )
    climb.add_argument("--out", type=Path, default=CLIMB_TABLE_PATH, help=f"output file (default: {CLIMB_TABLE_PATH})")
    climb.set_defaults(func=design_climb)

    run_p = commands.add_parser(
        "run",
        help="co-simulate a scenario or any SSP package; write CSV, JSON and plot",
        description="Co-simulate an SSP package with the project's runner (fmpy's FMI layer, parameter "
        "bindings applied, units checked, fixed stepping order) and check the scenario's requirements. "
        "Writes <out>/<name>.csv (time, then <component>.<variable>), <out>/<name>.json (requirements "
        "with measured value, limit and pass/fail) and <out>/<name>.png.",
    )
    run_p.add_argument("target", nargs="?", help="scenario name (see `tecs-cosim list`) or path of an .ssp file")
    run_p.add_argument("--all", action="store_true", help="run the four scenarios of the paper")
    run_p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    run_p.add_argument("--dist", type=Path, default=DEFAULT_DIST, help="where the scenarios' .ssp files are")
    run_p.add_argument("--step", type=float, default=0.02, help="communication step [s] (default 0.02)")
    run_p.add_argument("--stop-time", type=float, help="simulated time [s] (default: the scenario's)")
    _add_set_option(
        run_p,
        "COMPONENT.VARIABLE=VALUE",
        "override a parameter after the SSD's bindings, e.g. --set autopilot.k_h=0.02",
    )
    run_p.set_defaults(func=run)

    list_p = commands.add_parser("list", help="list the scenarios", description="List the scenarios.")
    list_p.set_defaults(func=list_scenarios)

    ssp_p = commands.add_parser(
        "write-ssp",
        help="regenerate ssp/SystemStructure.ssd and ssp/<scenario>.ssv from the contract and the scenarios",
        description="Regenerate the committed SSP sources (build_fmus.py packs them).",
    )
    ssp_p.set_defaults(func=write_ssp)

    env_p = commands.add_parser(
        "host-env",
        help="print the environment a native FMI host (Ecos, a C program) needs for these FMUs",
        description="Print export lines (LD_PRELOAD of libpython, PYTHONHOME, PYTHONPATH) for the running "
        'interpreter, e.g. eval "$(tecs-cosim host-env)" before running ecos.',
    )
    env_p.set_defaults(func=host_env)

    from .campaign import add_parser as add_campaign_parser

    add_campaign_parser(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


def entry() -> None:
    """Console entry point. pythonfmu 0.7.0 leaves an FMU library loaded whose static destructors
    may corrupt the heap after Python has finalized; once the output is flushed, the process ends
    without running them."""
    status = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


if __name__ == "__main__":
    entry()
