"""Error of the plant's integration against a 1 ms reference, over the four scenarios.

    python benchmarks/integration_error.py [--dist dist] [--substeps 0.02 0.01] [--reference 0.001]
                                           [--scenarios airspeed-step ...]

Each scenario's package is flown through the runner once per longest RK4 substep of the plant
(`citation_plant.dynamics.MAX_SUBSTEP`, set in this process: a Python host runs the FMU on the
host's `citation_plant`, so the FMU integrates with the substep set here) and once with the
reference substep. Prints, per scenario and substep, the largest difference to the reference over
the run in altitude [m] and true airspeed [m/s], and the difference in each requirement's
measured value, in the requirement's unit.
"""

from __future__ import annotations

import argparse
import platform
from pathlib import Path

import numpy as np

import citation_plant.dynamics as dynamics
from tecs_cosim.runner import Runner
from tecs_cosim.scenarios import SCENARIOS

DT = 0.02  # communication step [s]


def fly(ssp: Path, scenario, substep: float):
    """The scenario's run through the runner with the plant's RK4 substep at most `substep` [s]."""
    kept = dynamics.MAX_SUBSTEP
    dynamics.MAX_SUBSTEP = substep
    try:
        result = Runner(ssp).run(scenario.stop_time, DT)
    finally:
        dynamics.MAX_SUBSTEP = kept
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
    print(f"machine: {platform.machine()}, Python {platform.python_version()}; reference substep {args.reference} s")
    for name in args.scenarios:
        scenario = SCENARIOS[name]
        ssp = args.dist / f"{name}.ssp"
        reference = fly(ssp, scenario, args.reference)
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
