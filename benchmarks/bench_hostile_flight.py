"""Where a hostile flight's time goes (issue 14 §4): flying it with each engine, and judging it with
the stall rule's figure found by its bounds (`tecs_cosim.stall_ratio`, what the campaign does) and
computed at every sampled row (what it did before), flights of a seed in turn, in one process.

    python benchmarks/bench_hostile_flight.py [--dist dist] [--flights 6] [--seed 1]

Prints per flight and in all the process (CPU) time of each part per 1000 s flown; the CPU time is
the figure to read on a machine shared with other jobs. The first flight (imports, extraction, the
lift table) is flown but not counted. Both judgings must give the same figures, or it stops.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from tecs_cosim import flight_properties
from tecs_cosim.campaign.flight import fly, release_kept
from tecs_cosim.hostile_flights import seeded_case
from tecs_cosim.in_process import ENGINES
from tecs_cosim.stall_ratio import every_row

PACKAGE = "airspeed-step"  # the package the hostile campaign flies
STEP = 0.02  # [s]


def judged(case, result, figure) -> tuple[list, float]:
    """`flight_properties.checks` with the stall figure `figure`, and its CPU time [s]."""
    kept = flight_properties.lowest_stall_ratio
    flight_properties.lowest_stall_ratio = lambda r, samples: figure(r, samples)
    try:
        started = time.process_time()
        found = flight_properties.checks(case, result)
        return found, time.process_time() - started
    finally:
        flight_properties.lowest_stall_ratio = kept


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    parser.add_argument("--flights", type=int, default=6, help="flights counted")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    ssp = (args.dist / f"{PACKAGE}.ssp").resolve()
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    parts = [*(f"fly {e}" for e in ENGINES), "judge (bounds)", "judge (every row)"]
    totals = dict.fromkeys(parts, 0.0)
    flown = 0.0
    for k in range(args.flights + 1):
        case = seeded_case(args.seed, k)
        times = {}
        for engine in ENGINES:
            started = time.process_time()
            result = fly(str(ssp), case.overrides(), case.stop_time, STEP, True, engine)
            times[f"fly {engine}"] = time.process_time() - started
        fast, times["judge (bounds)"] = judged(case, result, flight_properties.lowest_stall_ratio)
        slow, times["judge (every row)"] = judged(case, result, every_row)  # the figure by its definition
        if fast != slow:
            raise SystemExit(f"flight {k}: the two judgings differ")
        if k == 0:
            continue
        flown += case.stop_time
        for part in parts:
            totals[part] += times[part]
        per = ", ".join(f"{p} {1e3 * times[p] / case.stop_time:.2f}" for p in parts)
        print(f"flight {k} ({case.label}, {case.stop_time:.0f} s): CPU s per 1000 s flown: {per}")
    release_kept()
    print(f"{args.flights} flights, {flown:.0f} s flown; CPU s per 1000 s flown:")
    for part in parts:
        print(f"  {part}: {1e3 * totals[part] / flown:.2f}")
    for engine in ENGINES:
        before = totals[f"fly {engine}"] + totals["judge (every row)"]
        after = totals[f"fly {engine}"] + totals["judge (bounds)"]
        print(
            f"  a flight with the {engine} engine, judged: {1e3 * after / flown:.2f} (every row: "
            f"{1e3 * before / flown:.2f}, {before / after:.2f} x the flights per CPU hour)"
        )
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    os._exit(0)  # as tecs-cosim does: pythonfmu's static destructors may corrupt the heap after finalization


if __name__ == "__main__":
    main()
