"""Throughput of a campaign on Dask: a fixed campaign of 16 cases (4 altitudes x 4 Mach numbers at
6000 kg, both tuning steps of 300 s: 32 co-simulations) on a LocalCluster of 1 and of 2 worker
processes, with each worker keeping its FMUs between cases (the campaign's way: one extraction per
package per worker, FMUs reset) and, side by side in the same run, with every run extracting and
instantiating its own (`tecs-cosim run`'s way); and with each engine (`--engines`): "fmi", through
fmpy and each FMU's binary, and "python", the FMUs' Python objects in the worker's process
(`tecs_cosim.in_process`, the same results bit for bit).

    python benchmarks/bench_campaign.py [--dist dist] [--repeats 1] [--workers 1 2] [--modes kept fresh]
                                        [--engines fmi python]

Prints, per worker count and mode, the cases per minute from the first submission to the last
result (the cluster's start-up and the workers' first imports are excluded and printed apart) and
the median process (CPU) time of a case on its worker, less disturbed by other jobs than the wall
time; the ratios of the two modes and of the two engines; and the scaling efficiency: rate with n
workers / (n x rate with 1). The repeats alternate the modes and engines, so that a change of the
machine's load falls on all.
The load average is printed too: on a machine shared with other jobs the figures say as much
about them as about the campaign.
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

from tecs_cosim.campaign.cases import expand
from tecs_cosim.campaign.flight import run_case
from tecs_cosim.campaign.run import run_campaign
from tecs_cosim.campaign.spec import Campaign

CAMPAIGN = {
    "name": "bench",
    "scenarios": ["airspeed-step", "altitude-step"],
    "grid": {"altitude": [3000.0, 5000.0, 7000.0, 9000.0], "mach": [0.4, 0.45, 0.5, 0.55], "mass": 6000.0},
}


def _warm() -> None:
    """Import what a case needs, so that the first case of each worker is not timed with it."""
    import tecs_cosim.campaign.run  # noqa: F401
    import tecs_cosim.runner  # noqa: F401
    import tecs_cosim.scenarios  # noqa: F401


def _timed(task: dict, reuse: bool, engine: str) -> dict:
    """`run_case` with `engine`, with the worker's process (CPU) time of the case in the row."""
    started = time.process_time()
    outcome = run_case(task | {"engine": engine}, reuse)
    outcome["row"]["cpu_time"] = time.process_time() - started
    return outcome


MODES = {"kept": True, "fresh": False}  # the FMUs kept between cases, or made per run
ENGINES = ("fmi", "python")


def measure(campaign: Campaign, dist: Path, workers: int, mode: str, engine: str = "fmi") -> dict:
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    client.run(_warm)
    startup = time.perf_counter() - t0
    try:
        with tempfile.TemporaryDirectory(prefix="bench_campaign_") as out:
            run = run_campaign(
                campaign,
                dist,
                Path(out),
                scheduler=cluster.scheduler_address,
                progress=False,
                case_function=functools.partial(_timed, reuse=MODES[mode], engine=engine),
            )
    finally:
        client.close()
        cluster.close()
    failed = [r for r in run.rows.values() if r["status"] != "ok"]
    if failed:
        raise SystemExit(f"{len(failed)} cases failed: {failed[0]['error']}")
    cpu = statistics.median(r["cpu_time"] for r in run.rows.values())
    return {
        "rate": run.ran / run.elapsed * 60.0,
        "elapsed": run.elapsed,
        "startup": startup,
        "cases": run.ran,
        "cpu": cpu,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    parser.add_argument("--repeats", type=int, default=1, help="runs per worker count (median)")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--modes", nargs="+", choices=list(MODES), default=list(MODES))
    parser.add_argument("--engines", nargs="+", choices=ENGINES, default=list(ENGINES))
    args = parser.parse_args()
    campaign = Campaign.from_dict(CAMPAIGN)
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}")
    print(f"campaign: {len(expand(campaign))} cases x {len(campaign.scenarios)} scenarios of 300 s")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    rates, cpus = {}, {}
    ways = [(mode, engine) for mode in args.modes for engine in args.engines]
    for n in args.workers:
        samples = {way: [] for way in ways}
        for _ in range(args.repeats):
            for mode, engine in ways:
                s = measure(campaign, args.dist, n, mode, engine)
                samples[mode, engine].append(s)
                print(
                    f"  {n} worker(s), {mode}, {engine}: {s['cases']} cases in {s['elapsed']:.1f} s = "
                    f"{s['rate']:.1f} cases/min, median CPU time per case {s['cpu']:.2f} s (cluster start-up "
                    f"{s['startup']:.1f} s, not counted; load {os.getloadavg()[0]:.2f})",
                    flush=True,
                )
        for way in ways:
            rates[(n, *way)] = statistics.median(s["rate"] for s in samples[way])
            cpus[(n, *way)] = statistics.median(s["cpu"] for s in samples[way])
    for (n, mode, engine), rate in rates.items():
        base = rates.get((1, mode, engine))
        efficiency = f", scaling efficiency {rate / (n * base):.2f}" if base and n > 1 else ""
        print(f"{n} worker(s), {mode}, {engine}: {rate:.1f} cases/min (median of {args.repeats}){efficiency}")
    for n in args.workers:
        for engine in args.engines:
            if (n, "kept", engine) in rates and (n, "fresh", engine) in rates:
                print(
                    f"{n} worker(s), {engine}: cases/min kept / fresh = "
                    f"{rates[n, 'kept', engine] / rates[n, 'fresh', engine]:.3f}; CPU time per case fresh / kept = "
                    f"{cpus[n, 'fresh', engine] / cpus[n, 'kept', engine]:.3f}"
                )
        for mode in args.modes:
            if (n, mode, "fmi") in rates and (n, mode, "python") in rates:
                print(
                    f"{n} worker(s), {mode}: cases/min python / fmi = "
                    f"{rates[n, mode, 'python'] / rates[n, mode, 'fmi']:.3f}; CPU time per case fmi / python = "
                    f"{cpus[n, mode, 'fmi'] / cpus[n, mode, 'python']:.3f}"
                )
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
