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
    fly.add_argument(
        "--set",
        type=_parse_assignment,
        action="append",
        metavar="NAME=VALUE",
        help="set a parameter before initialization, e.g. --set initial_altitude=3000 (repeatable)",
    )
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
