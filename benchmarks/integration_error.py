"""Error of the plant's integration against a 1 ms RK4 reference, over the four scenarios.

    python benchmarks/integration_error.py [--dist dist] [--substeps 0.02 0.01] [--reference 0.001]
                                           [--scenarios airspeed-step ...]

Each scenario's package is flown through the runner once per longest substep of the plant's own
integration (Heun's method, `citation_plant.dynamics.MAX_SUBSTEP`, set in this process: a Python
host runs the FMU on the host's `citation_plant`, so the FMU integrates as set here), and once
with a reference: classical fourth-order Runge-Kutta on the reference substep, put in place of
`Dynamics.step` for that run (a method of higher order than the plant's: by its order, its own
error is some 20^-4 of what RK4 on 0.02 s substeps differs from it, far below the plant's).
Prints, per scenario and substep, the largest difference to the reference over the run in
altitude [m] and true airspeed [m/s], and the difference in each requirement's measured value, in
the requirement's unit.
"""

from __future__ import annotations

import argparse
import math
import platform
from pathlib import Path

import numpy as np

import citation_plant.dynamics as dynamics
from tecs_cosim.runner import Runner
from tecs_cosim.scenarios import SCENARIOS

DT = 0.02  # communication step [s]


def rk4_step(self, s, dt: float, elevator_command: float, throttle_command: float, start_derivative=None) -> list:
    """`Dynamics.step` by classical RK4 on equal substeps of at most `MAX_SUBSTEP` (the reference)."""
    n = max(1, math.ceil(dt / dynamics.MAX_SUBSTEP - 1e-9))
    h = dt / n
    terms, commands = self._terms, (elevator_command, throttle_command)
    for _ in range(n):
        k1 = terms(s, *commands, False)
        k2 = terms(s, *commands, False, 0.5 * h, k1)  # at s + h/2 k1
        k3 = terms(s, *commands, False, 0.5 * h, k2)
        k4 = terms(s, *commands, False, h, k3)
        s = [x + h / 6.0 * (a + d + 2.0 * (b + c)) for x, a, b, c, d in zip(s, k1, k2, k3, k4)]
    return list(s)


def fly(ssp: Path, scenario, substep: float, step=None):
    """The scenario's run through the runner with the plant's substep at most `substep` [s], and
    its integration `step` in place of `Dynamics.step` if one is given."""
    kept = dynamics.MAX_SUBSTEP, dynamics.Dynamics.step
    dynamics.MAX_SUBSTEP = substep
    dynamics.Dynamics.step = step or kept[1]
    try:
        result = Runner(ssp).run(scenario.stop_time, DT)
    finally:
        dynamics.MAX_SUBSTEP, dynamics.Dynamics.step = kept
    if not result.complete:
        raise SystemExit(f"{ssp.name} with substep {substep} s did not complete: {result.error}")
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    parser.add_argument("--substeps", type=float, nargs="+", default=[0.02, 0.01], help="candidate substeps [s]")
    parser.add_argument("--reference", type=float, default=0.001, help="substep of the reference [s]")
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    args = parser.parse_args()
    reference = f"RK4 reference on {args.reference} s substeps"
    print(f"machine: {platform.machine()}, Python {platform.python_version()}; {reference}")
    for name in args.scenarios:
        scenario = SCENARIOS[name]
        ssp = args.dist / f"{name}.ssp"
        reference = fly(ssp, scenario, args.reference, rk4_step)
        ref_requirements = scenario.requirements(reference)
        print(f"\n{name} ({scenario.stop_time:g} s)")
        header = f"  {'substep [s]':>11}  {'|dh| max [m]':>12}  {'|dV| max [m/s]':>14}"
        print(f"{header}  requirement: value (reference) diff")
        for substep in args.substeps:
            run = fly(ssp, scenario, substep)
            dh = float(np.abs(run["aircraft.altitude"] - reference["aircraft.altitude"]).max())
            dv = float(np.abs(run["aircraft.true_airspeed"] - reference["aircraft.true_airspeed"]).max())
            print(f"  {substep:11g}  {dh:12.3e}  {dv:14.3e}")
            for req, ref in zip(scenario.requirements(run), ref_requirements, strict=True):
                print(
                    f"  {'':11}  {'':12}  {'':14}  {req.name}: {req.value:.6g} ({ref.value:.6g}) "
                    f"{req.value - ref.value:+.2e} {req.unit} (limit {req.comparison} {req.limit:.4g})"
                )


if __name__ == "__main__":
    main()
