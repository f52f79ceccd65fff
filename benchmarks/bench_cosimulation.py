"""Cost per communication step of the closed loop (setpoints, autopilot, plant):

  (a) the three model packages called directly in one Python loop (no FMI);
  (b) the project's runner on the airspeed-step SSP (fmpy's FMI layer, batched get/set);
  (c) fmpy's own simulate_ssp on the same SSP;
  (d) the runner's in-process engine on the same SSP (`--engine python` of a campaign: each FMU's
      Python object called as pythonfmu's binary would call it, the FMI run bit for bit).

    python benchmarks/bench_cosimulation.py [--dist dist] [--seconds 200] [--clock wall|cpu] [--repeats 1]

Prints microseconds per 0.02 s step, the ratios to (a), and the real-time factor of (b) and (d). Each
figure is the slope between a run of `--seconds` / 5 and one of `--seconds` simulated (median of
three pairs), so that the set-up (unzipping, instantiating, trimming) is not counted per step.
`--repeats N` measures (a), (b) and (d) N times in turn (the order reversed every other repeat),
prints each repeat with its ratios, then the medians (the ratios' medians are of the repeats'
ratios): on a machine whose speed drifts between runs, a ratio of one repeat is measured minutes
apart at most. (c), fmpy's own loop, is measured once.
`--clock cpu` times the process's processor time instead of the wall time (on a machine shared
with other jobs).
"""

from __future__ import annotations

import argparse
import inspect
import os
import platform
import statistics
import sys
from pathlib import Path

from fmpy.ssp.simulation import simulate_ssp
from timing import CLOCKS, median_us_per_step, set_clock

from citation_plant import Aircraft
from setpoint_program import Program, Segment
from tecs_autopilot import Autopilot, GainSchedule, Limits, Setpoint, TecsGains
from tecs_cosim.closed_loop import PROFILE_PATH, measurement
from tecs_cosim.runner import Runner

DT = 0.02


def per_step(make_run, seconds: float) -> float:
    """Per-step cost [us] from the slope between a short and a long run."""
    short, long = seconds / 5.0, seconds
    n_short, n_long = round(short / DT), round(long / DT)
    t_short = median_us_per_step(make_run(short), repeats=3) * n_short
    t_long = median_us_per_step(make_run(long), repeats=3) * n_long
    return (t_long - t_short) / (n_long - n_short)


def direct(seconds: float):
    def run():
        aircraft = Aircraft()
        autopilot = Autopilot(GainSchedule.load(PROFILE_PATH), TecsGains(), Limits())
        out = aircraft.outputs()
        airspeed = Program(out["true_airspeed"], [Segment(1.0, out["true_airspeed"] + 2.0, 0.0)])
        altitude = Program(out["altitude"], [])
        n = int(seconds / DT)
        for i in range(n):
            t = i * DT
            sp = Setpoint(altitude.value(t), airspeed.value(t))
            c = autopilot.update(DT, sp, measurement(aircraft.outputs()))
            aircraft.step(DT, c.elevator, c.throttle)
        return n

    return run


def runner(ssp: Path, seconds: float, engine: str = "fmi"):
    options = {} if engine == "fmi" else {"engine": engine}  # a revision before the engines takes none

    def run():
        result = Runner(ssp).run(seconds, DT, **options)
        return len(result.values) - 1

    return run


def fmpy_ssp(ssp: Path, seconds: float):
    def run():
        rows = simulate_ssp(str(ssp), stop_time=seconds, step_size=DT)
        return len(rows)

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    parser.add_argument("--seconds", type=float, default=200.0, help="simulated time per run [s]")
    parser.add_argument("--clock", choices=list(CLOCKS), default="wall", help="wall time or processor time")
    parser.add_argument("--repeats", type=int, default=1, help="(a), (b) and (d) measured this many times in turn")
    args = parser.parse_args()
    set_clock(args.clock)
    ssp = args.dist / "airspeed-step.ssp"
    print(
        f"machine: {platform.machine()}, Python {platform.python_version()}; {args.seconds:g} s simulated per run, "
        f"{args.clock} time"
    )
    if not ssp.exists():
        print(f"{ssp} not found: build it with `python build_fmus.py`")
        return
    runs = {
        "a": lambda: per_step(direct, args.seconds),
        "b": lambda: per_step(lambda seconds: runner(ssp, seconds), args.seconds),
    }
    if "engine" in inspect.signature(Runner.run).parameters:  # (bench_before_after runs this on older revisions)
        runs["d"] = lambda: per_step(lambda seconds: runner(ssp, seconds, "python"), args.seconds)
    measured = {key: [] for key in runs}
    for k in range(args.repeats):
        for key in runs if k % 2 == 0 else reversed(runs):
            measured[key].append(runs[key]())
        if args.repeats > 1:
            a = measured["a"][-1]
            others = (f"{key} {measured[key][-1]:.1f} = {measured[key][-1] / a:.2f} x a" for key in runs if key != "a")
            text = ", ".join(others)
            print(f"repeat {k + 1}: a {a:.1f}, {text} us per step")
    median = {key: statistics.median(values) for key, values in measured.items()}
    ratio = {key: statistics.median(x / y for x, y in zip(values, measured["a"])) for key, values in measured.items()}
    a, b = median["a"], median["b"]
    c = per_step(lambda seconds: fmpy_ssp(ssp, seconds), args.seconds)
    if args.repeats > 1:
        print(f"medians of {args.repeats} repeats:")
    print(f"(a) packages directly, one loop:  {a:7.1f} us per step")
    print(
        f"(b) runner (fmpy FMI layer):      {b:7.1f} us per step  = {ratio['b']:4.2f} x (a), "
        f"{DT * 1e6 / b:5.0f} x real time"
    )
    print(f"(c) fmpy simulate_ssp:            {c:7.1f} us per step  = {c / a:4.2f} x (a)")
    if "d" in median:
        print(
            f"(d) runner, in-process engine:    {median['d']:7.1f} us per step  = {ratio['d']:4.2f} x (a), "
            f"{DT * 1e6 / median['d']:5.0f} x real time"
        )


if __name__ == "__main__":
    main()
    # pythonfmu's library stays loaded and its static destructors run after Python has finalized,
    # which corrupted the heap at exit once in a benchmark run (as tecs-cosim does: output flushed, os._exit)
    sys.stdout.flush()
    os._exit(0)
