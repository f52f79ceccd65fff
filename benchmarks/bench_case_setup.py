"""What a campaign case spends besides flying, with and without the FMUs kept between cases: runs of
one communication step (the package read and checked, extracted, the FMUs instantiated or reset,
the parameters set, initialization and trim, one step, terminate), the cases of bench_campaign.py
in turn, in one process.

    python benchmarks/bench_case_setup.py [--dist dist] [--runs 40]

Prints per mode the median wall time and process (CPU) time of a run; the CPU time is the figure
to read on a machine shared with other jobs. The modes alternate run by run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

from bench_campaign import CAMPAIGN

from tecs_cosim.campaign.cases import expand
from tecs_cosim.campaign.flight import fly, release_kept, tasks
from tecs_cosim.campaign.spec import Campaign

STEP = 0.02  # [s]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    parser.add_argument("--runs", type=int, default=40, help="runs per mode")
    args = parser.parse_args()
    campaign = Campaign.from_dict(CAMPAIGN)
    packages = {s: (args.dist / f"{s}.ssp").resolve() for s in campaign.scenarios}
    runs = [run for task in tasks(campaign, packages, expand(campaign)) for run in task["runs"]]
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    times = {"kept": [], "fresh": []}
    for k in range(args.runs + 2):  # the first two runs of each mode (imports, first extraction) are not counted
        run = runs[k % len(runs)]
        for mode in times:
            wall, cpu = time.perf_counter(), time.process_time()
            result = fly(run["ssp"], run["overrides"], STEP, STEP, reuse=mode == "kept")
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            if not result.complete:
                raise SystemExit(f"{run['scenario']} {run['overrides']}: {result.error}")
            if k >= 2:
                times[mode].append((wall, cpu))
    release_kept()
    for mode, samples in times.items():
        wall = statistics.median(w for w, _ in samples)
        cpu = statistics.median(c for _, c in samples)
        print(f"{mode}: {1e3 * wall:.1f} ms wall, {1e3 * cpu:.1f} ms CPU per run (median of {len(samples)})")
    saved = statistics.median(c for _, c in times["fresh"]) - statistics.median(c for _, c in times["kept"])
    print(f"kept saves {1e3 * saved:.1f} ms CPU per run, {2e3 * saved:.1f} ms per case of two runs")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
