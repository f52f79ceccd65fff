"""Cost per 0.02 s step of the airspeed-step package in four hosts, side by side in one run:

  the project's runner (in this process), libcosim (libcosimpy, `libcosim_run.py`, one worker
  thread, no observer), Ecos (`ecos simulate --noCsv`, its parallel stepping) and the C master of
  `c_host/fmi2_cosim.c` (one thread), each native host with the FMUs keeping a native thread's
  Python thread state (the default) and with pythonfmu's thread state per call
  (TECS_COSIM_THREAD_STATES=per-call).

    python benchmarks/bench_hosts.py [--dist dist] [--seconds 100]

Each figure is the slope between a run of `--seconds` / 5 and one of `--seconds` simulated (median
of three runs each, a whole process for the native hosts, the hosts taking turns), so that start-up
and set-up are not counted per step; in wall time and in CPU time (of this process and its
children: the figure to read on a loaded machine). Then the results: the final outputs of
libcosim and of the C master, and Ecos's last CSV row, with and without kept thread states (they
must be equal).
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tecs_cosim.host_env import ecos_command, native_host_environment
from tecs_cosim.native_plan import write_plan
from tecs_cosim.runner import Runner

DT = 0.02
SCENARIO = "airspeed-step"
HERE = Path(__file__).resolve().parent


def environment(kept: bool) -> dict:
    """A native host's environment, with kept thread states (the default) or pythonfmu's per call."""
    env = {**os.environ, **native_host_environment()}
    env.pop("TECS_COSIM_THREAD_STATES", None)
    if not kept:
        env["TECS_COSIM_THREAD_STATES"] = "per-call"
    return env


def measure(run) -> tuple[float, float]:
    """Wall time and CPU time [s] of one call of `run` (CPU of this process and of its children)."""
    before, cpu = resource.getrusage(resource.RUSAGE_CHILDREN), time.process_time()
    start = time.perf_counter()
    run()
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    children = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return wall, time.process_time() - cpu + children


def slopes(hosts: dict, seconds: float, rounds: int = 3) -> dict:
    """Per-step cost [us] of each host, wall and CPU: the slope between runs of seconds / 5 and of
    seconds, each the median of `rounds`; the hosts take turns in every round, so that a change
    of the machine's load falls on all of them alike."""
    short, long = seconds / 5.0, seconds
    samples = {name: {short: [], long: []} for name in hosts}
    for _ in range(rounds):
        for name, make_run in hosts.items():
            for length in (short, long):
                samples[name][length].append(measure(make_run(length)))
    steps = round((long - short) / DT)
    result = {}
    for name, runs in samples.items():
        result[name] = tuple(
            (statistics.median(r[k] for r in runs[long]) - statistics.median(r[k] for r in runs[short])) / steps * 1e6
            for k in (0, 1)
        )
    return result


def process(command: list[str], env: dict, cwd: Path) -> str:
    """Run a host to its end; its standard output (an exit code other than 0 raises)."""
    done = subprocess.run(command, env=env, cwd=cwd, capture_output=True, text=True, timeout=1800)
    if done.returncode != 0:
        raise RuntimeError(f"{command[0]} exited {done.returncode}: {done.stderr[-1000:]}")
    return done.stdout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    parser.add_argument("--seconds", type=float, default=100.0, help="simulated time of the long runs [s]")
    args = parser.parse_args()
    ssp = (args.dist / f"{SCENARIO}.ssp").resolve()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        ecos = str(ecos_command(folder))
        master = folder / "fmi2_cosim"
        compiler = shutil.which("cc") or shutil.which("gcc")
        subprocess.run(
            [compiler, "-O2", "-o", str(master), str(HERE / "c_host" / "fmi2_cosim.c"), "-ldl", "-lpthread"], check=True
        )
        plan = write_plan(ssp, SCENARIO, folder / "plan")

        def runner(seconds):
            return lambda: Runner(ssp).run(seconds, DT)

        def libcosim(kept):
            script = [sys.executable, str(HERE / "libcosim_run.py"), str(ssp)]

            def make(seconds, outputs=False):
                command = script + [str(seconds), "1"] + ([] if outputs else ["--no-outputs"])
                return lambda: process(command, environment(kept), folder)

            return make

        def ecos_run(kept, csv_output=False):
            def make(seconds):
                command = [ecos, "simulate", "--path", str(ssp), "--stepSize", str(DT), "--stopTime", str(seconds)]
                command += ["--parameterSet", SCENARIO, "-l", "warn"] + ([] if csv_output else ["--noCsv"])
                return lambda: process(command, environment(kept), folder)

            return make

        def c_master(kept):
            def make(seconds, outputs=True):  # it prints its outputs in every run
                command = [str(master), str(plan), "0", str(round(seconds / DT)), str(DT)]
                return lambda: process(command, environment(kept), folder)

            return make

        hosts = {"tecs-cosim runner": runner}
        for kept in (True, False):
            what = "kept thread states" if kept else "thread state per call"
            hosts[f"libcosim, {what}"] = libcosim(kept)
            hosts[f"Ecos, {what}"] = ecos_run(kept)
            hosts[f"C master, {what}"] = c_master(kept)
        figures = slopes(hosts, args.seconds)
        wall, cpu = figures["tecs-cosim runner"]
        print(f"{'host':<34} {'wall us/step':>12} {'x runner':>9} {'CPU us/step':>12} {'x runner':>9}")
        for name, (w, c) in figures.items():
            print(f"{name:<34} {w:12.1f} {w / wall:9.2f} {c:12.1f} {c / cpu:9.2f}")
        print(f"load average after: {os.getloadavg()[0]:.1f}")

        same = {}
        for host, make in (("libcosim", libcosim), ("C master", c_master)):
            runs = [make(kept)(args.seconds, outputs=True)().splitlines() for kept in (True, False)]
            runs = [sorted(line for line in lines if line[:7] == "output ") for lines in runs]  # by slave and variable
            same[host] = runs[0] == runs[1] and len(runs[0]) > 0
            for kept_line, per_call_line in zip(*runs):
                if kept_line != per_call_line:
                    print(f"{host}: kept {kept_line!r}, per call {per_call_line!r}")
        rows = []
        for kept in (True, False):
            ecos_run(kept, csv_output=True)(args.seconds)()
            rows.append(list(csv.reader((folder / f"{SCENARIO}.csv").open()))[-1])
        same["Ecos"] = rows[0] == rows[1]
        for host, equal in same.items():
            print(f"results with and without kept thread states, {host}: {'equal' if equal else 'DIFFERENT'}")


if __name__ == "__main__":
    main()
