"""Cost of one 0.02 s communication step of the plant, in-process and through fmpy.

    python benchmarks/bench_plant_step.py [--fmu dist/Aircraft3DoF.fmu] [--steps 20000]

In-process: `Dynamics.step` (the integration alone, one 0.02 s substep) and `Aircraft.step` (with
the input and envelope checks and the flight condition the outputs need). Through fmpy: one batched
setReal of both inputs, doStep, one batched getReal of every output, as a master would do.
Prints the median of five repetitions in microseconds per step.
"""

from __future__ import annotations

import argparse
import math
import platform
import tempfile
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from timing import median_us_per_step

from citation_plant import Aircraft

DT = 0.02


def in_process(steps: int) -> tuple[float, float]:
    aircraft = Aircraft()
    elevator, throttle = aircraft.trim_point.elevator, aircraft.trim_point.throttle

    def integration_only(n):
        s = aircraft.state
        for i in range(n):
            s = aircraft.dynamics.step(s, DT, elevator + 1e-3 * math.sin(i * 0.01), throttle)

    def full_step(n):
        for i in range(n):
            aircraft.step(DT, elevator + 1e-3 * math.sin(i * 0.01), throttle)
            aircraft.outputs()

    return median_us_per_step(integration_only, steps), median_us_per_step(full_step, steps)


def through_fmpy(fmu: Path, steps: int) -> float:
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    inputs = [vr["elevator_command"], vr["throttle_command"]]
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(str(fmu), unzipdir=tempfile.mkdtemp()),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="bench",
    )
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    elevator, throttle = slave.getReal(inputs)
    clock = [0.0]

    def run(n):
        t = clock[0]
        for i in range(n):
            slave.setReal(inputs, [elevator + 1e-3 * math.sin(i * 0.01), throttle])
            slave.doStep(t, DT)
            slave.getReal(outputs)
            t += DT
        clock[0] = t

    cost = median_us_per_step(run, steps)
    slave.terminate()
    slave.freeInstance()
    return cost


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fmu", type=Path, default=Path("dist/Aircraft3DoF.fmu"))
    parser.add_argument("--steps", type=int, default=20000)
    args = parser.parse_args()
    print(f"machine: {_cpu()}, Python {platform.python_version()}, {platform.system()} {platform.machine()}")
    integration, full = in_process(args.steps)
    print(f"in-process integration only (1 substep):   {integration:7.1f} us per 0.02 s step")
    print(f"in-process Aircraft.step + outputs:        {full:7.1f} us per 0.02 s step")
    if args.fmu.exists():
        print(
            f"through fmpy (set 2, doStep, get 19):      {through_fmpy(args.fmu, args.steps):7.1f} us per 0.02 s step"
        )
    else:
        print(f"{args.fmu} not found: build it with `python build_fmus.py` for the fmpy figure")


if __name__ == "__main__":
    main()
