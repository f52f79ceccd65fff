"""Cost of one 0.02 s step of the autopilot alone and of autopilot + plant, in-process.

    python benchmarks/bench_closed_loop_step.py [--steps 10000]

`Autopilot.update` alone (on a frozen measurement), and autopilot + plant (`closed_loop`'s loop
body). Prints the median of five repetitions in microseconds per step. The closed loop through
FMI is measured by bench_cosimulation.py.
"""

from __future__ import annotations

import argparse
import platform

from timing import median_us_per_step

from citation_plant import Aircraft
from tecs_autopilot import Autopilot, GainSchedule, Limits, Setpoint, TecsGains
from tecs_cosim.closed_loop import PROFILE_PATH, measurement
from tecs_cosim.contract import variables

DT = 0.02
MEASURED = [v.name for v in variables("TecsController", "input") if not v.name.endswith("_setpoint")]


def in_process(steps: int) -> tuple[float, float]:
    aircraft = Aircraft()
    autopilot = Autopilot(GainSchedule.load(PROFILE_PATH), TecsGains(), Limits())
    out = aircraft.outputs()
    setpoint = Setpoint(out["altitude"] + 10.0, out["true_airspeed"] + 2.0)
    frozen = measurement(out)

    def autopilot_only(n):
        for _ in range(n):
            autopilot.update(DT, setpoint, frozen)

    def closed(n):
        for _ in range(n):
            c = autopilot.update(DT, setpoint, measurement(aircraft.outputs()))
            aircraft.step(DT, c.elevator, c.throttle)

    return median_us_per_step(autopilot_only, steps), median_us_per_step(closed, steps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=10000)
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    alone, closed = in_process(args.steps)
    print(f"in-process autopilot update:               {alone:7.1f} us per 0.02 s step")
    print(f"in-process autopilot + plant:              {closed:7.1f} us per 0.02 s step")
    print("through FMI: benchmarks/bench_cosimulation.py")


if __name__ == "__main__":
    main()
