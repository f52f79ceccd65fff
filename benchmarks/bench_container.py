"""Cost per communication step of the closed loop as one FMU (`tecs-cosim build-container`) against
the project's runner on the same package, side by side in one run:

  (a) the runner on the package (fmpy's FMI layer, batched get/set of the connected variables);
  (b) the container under the project's single-FMU loop (`single_fmu.simulate`: one doStep, one
      batched get of every output per step);
  (c) the container under fmpy's simulate_fmu at --output-interval 0.02 (what `fmpy simulate` does).

    python benchmarks/bench_container.py [--dist dist] [--scenario airspeed-step] [--seconds 200]

Prints microseconds per 0.02 s step and the ratios to (a). Each figure is the slope between a run of
`--seconds` / 5 and one of `--seconds` simulated (median of three pairs), so that the set-up
(unzipping, instantiating, trimming) is not counted per step.
"""

from __future__ import annotations

import argparse
import platform
from pathlib import Path

from bench_cosimulation import DT, per_step
from fmpy import simulate_fmu

from tecs_cosim.container_build import container_name
from tecs_cosim.runner import Runner
from tecs_cosim.single_fmu import simulate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    parser.add_argument("--scenario", default="airspeed-step")
    parser.add_argument("--seconds", type=float, default=200.0)
    args = parser.parse_args()
    package = args.dist / f"{args.scenario}.ssp"
    container = args.dist / f"{container_name(package)}.fmu"

    # each returns the steps it flew (per_step's contract)
    def runner(seconds):
        return lambda: len(Runner(package).run(seconds, DT).values) - 1

    def single(seconds):
        return lambda: len(simulate(container, seconds, DT).values) - 1

    def fmpy_simulate(seconds):
        return lambda: len(simulate_fmu(str(container), stop_time=seconds, output_interval=DT)) - 1

    print(f"{platform.processor() or platform.machine()}, Python {platform.python_version()}, {args.scenario}")
    figures = {}
    for label, make in (
        ("(a) runner on the package", runner),
        ("(b) container, single-FMU loop", single),
        ("(c) container, fmpy simulate_fmu", fmpy_simulate),
    ):
        figures[label] = per_step(make, args.seconds)
        print(f"{label:<36} {figures[label]:8.1f} us/step  x{figures[label] / next(iter(figures.values())):.2f}")


if __name__ == "__main__":
    main()
