"""Cost of one 0.02 s step of the autopilot alone and of the closed loop, in-process and as two
FMUs through fmpy.

    python benchmarks/bench_closed_loop_step.py [--dist dist] [--steps 10000]

In-process: `Autopilot.update` alone, and autopilot + plant (`closed_loop`'s loop body). Through
fmpy: the two FMUs stepped in a fixed order (controller, then plant) with one batched setReal and
getReal per FMU and direction. Prints the median of five repetitions in microseconds per step.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

from citation_plant import Aircraft
from tecs_autopilot import Autopilot, GainSchedule, Limits, Setpoint, TecsGains
from tecs_cosim.closed_loop import SCHEDULE_PATH, measurement
from tecs_cosim.contract import variables

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fmi_instance import Instance  # noqa: E402

DT = 0.02
MEASURED = [v.name for v in variables("TecsController", "input") if not v.name.endswith("_setpoint")]


def _median_us(run, steps: int, repeats: int = 5) -> float:
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run(steps)
        samples.append((time.perf_counter() - t0) / steps * 1e6)
    return statistics.median(samples)


def in_process(steps: int) -> tuple[float, float]:
    aircraft = Aircraft()
    autopilot = Autopilot(GainSchedule.load(SCHEDULE_PATH), TecsGains(), Limits())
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

    return _median_us(autopilot_only, steps), _median_us(closed, steps)


def through_fmpy(dist: Path, steps: int) -> float:
    plant = Instance(dist / "Aircraft3DoF.fmu", "plant").initialize()
    tecs = Instance(dist / "TecsController.fmu", "tecs")
    m_out, m_in = [plant.vr[n] for n in MEASURED], [tecs.vr[n] for n in MEASURED]
    c_out = [tecs.vr["elevator_command"], tecs.vr["throttle_command"]]
    c_in = [plant.vr["elevator_command"], plant.vr["throttle_command"]]
    tecs.slave.setupExperiment(startTime=0.0)
    tecs.slave.enterInitializationMode()
    tecs.slave.setReal(m_in, plant.slave.getReal(m_out))
    h0, v0 = plant.get("altitude", "true_airspeed")
    tecs.set(altitude_setpoint=h0 + 10.0, airspeed_setpoint=v0 + 2.0)
    tecs.slave.exitInitializationMode()
    clock = [0.0]

    def run(n):
        t = clock[0]
        for _ in range(n):
            tecs.slave.setReal(m_in, plant.slave.getReal(m_out))
            tecs.slave.doStep(t, DT)
            plant.slave.setReal(c_in, tecs.slave.getReal(c_out))
            plant.slave.doStep(t, DT)
            t += DT
        clock[0] = t

    cost = _median_us(run, steps)
    plant.close()
    tecs.close()
    return cost


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    parser.add_argument("--steps", type=int, default=10000)
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    alone, closed = in_process(args.steps)
    print(f"in-process autopilot update:               {alone:7.1f} us per 0.02 s step")
    print(f"in-process autopilot + plant:              {closed:7.1f} us per 0.02 s step")
    if (args.dist / "TecsController.fmu").exists():
        print(f"two FMUs through fmpy (batched get/set):   {through_fmpy(args.dist, args.steps):7.1f} us per step")
    else:
        print("dist/*.fmu not found: build them with `python build_fmus.py` for the fmpy figure")


if __name__ == "__main__":
    main()
