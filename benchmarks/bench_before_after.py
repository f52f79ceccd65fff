"""Two revisions of the project side by side in one run: (a) the packages in one loop, (b) the
runner, the FMI floor (the runner on FMUs that compute nothing), their ratios and the real-time
factor, and with `--campaign` the process time of a campaign case; each revision measured in
turn, repeat after repeat (the order reversed every other repeat, the campaign case's engines
too), so that a change of the machine's load falls on both.

    python benchmarks/bench_before_after.py [--before main] [--after HEAD] [--seconds 100] [--repeats 3]
                                            [--campaign | --cases-only | --hostile N] [--clock wall|cpu]

Each revision is exported from git (`git archive`, committed files only) into a temporary folder,
its FMUs and packages built there with its own build, and the benchmarks run with that folder's
sources first on the import path. The figures are measured by this revision's
`bench_cosimulation.py`, `bench_fmi_floor.py` and `timing.py` (copied into each export: earlier
ones refused the floor's empty plant, and had no `--clock`) on each revision's models and runner.
`--hostile N` times instead hostile flights 1 to N of seed 1 (flight 0 flown first, not timed), the
same start points, programs and lengths in both revisions (drawn by this checkout's generator): each
flown and judged as the revision's hostile campaign does (`campaign.hostile.run_flight`, FMUs kept,
through FMI and, if it has it, in process), or, in a revision without that campaign kind, as its
property test did (`flight_properties.fly` and `violations`); the figure is CPU seconds per 1000 s
flown. `--clock cpu` times the process's processor time instead of the wall time: on a machine loaded
beyond its cores the wall time measures the other jobs. Prints every repeat and the median per
revision. The load average is printed: on a shared machine the figures say as much about the
other jobs as about the code.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
_PACKAGES = ("aircraft3dof", "tecs_controller", "setpoint_schedule", "jsbsim_aircraft")
_FIGURES = {
    "a": re.compile(r"\(a\) .*?([\d.]+) us per step"),
    "b": re.compile(r"\(b\) .*?([\d.]+) us per step"),
    "floor": re.compile(r"\(the floor\):\s+([\d.]+) us per step"),
}
_CASES = 4  # campaign cases flown per measurement (the first is not timed)
_CASE_SCRIPT = """
import os, statistics, sys, time
from pathlib import Path
from bench_campaign import CAMPAIGN
from tecs_cosim.campaign.cases import expand
from tecs_cosim.campaign.flight import release_kept, run_case, tasks
from tecs_cosim.campaign.spec import Campaign
campaign = Campaign.from_dict(CAMPAIGN)
packages = {s: Path("../dist", s + ".ssp").resolve() for s in campaign.scenarios}
cpu = []
for task in tasks(campaign, packages, expand(campaign))[:CASES]:
    started = time.process_time()
    assert run_case(task | {"engine": sys.argv[1]})["row"]["status"] == "ok"
    cpu.append(time.process_time() - started)
release_kept()
print("case CPU", statistics.median(cpu[1:]), "s", flush=True)
os._exit(0)  # as tecs-cosim does: pythonfmu's static destructors may corrupt the heap after finalization
"""


_HOSTILE_SCRIPT = """
import dataclasses, json, os, sys, time
from pathlib import Path
from tecs_cosim import flight_properties as fp
cases = json.loads(Path(sys.argv[2]).read_text())
ssp = Path("../dist", "airspeed-step.ssp").resolve()
known = {f.name for f in dataclasses.fields(fp.FlightCase)}
try:
    from tecs_cosim.campaign.hostile import run_flight
except ImportError:
    run_flight = None
cpu, flown = 0.0, 0.0
for k, fields in enumerate(cases):
    kept = {n: v for n, v in fields.items() if n in known}
    case = fp.FlightCase(**{n: tuple(map(tuple, v)) if n.endswith("_program") else v for n, v in kept.items()})
    started = time.process_time()
    if run_flight is not None:
        row = run_flight({"ssp": str(ssp), "case": case.to_json(), "step": 0.02, "engine": sys.argv[1]})["row"]
        assert row["status"] == "ok" and row["run_complete"] == 1, row
        length = case.stop_time
    else:
        result = fp.fly(case, ssp)
        fp.violations(case, result)
        length = float(result["time"][-1])  # a run an FMU stopped is counted as far as it flew
    if k:
        cpu += time.process_time() - started
        flown += length
print("hostile CPU", 1e3 * cpu / flown, "s per 1000 s", flush=True)
os._exit(0)
"""


def export(revision: str, folder: Path) -> Path:
    """The revision's committed files in `folder`, importable from there, with its FMUs built."""
    archive = subprocess.run(
        ["git", "-C", str(HERE.parent), "archive", revision], check=True, capture_output=True
    ).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(folder, filter="data")
    (folder / "src" / "tecs_cosim" / "fmus").symlink_to(folder / "fmus", target_is_directory=True)
    for script in ("bench_cosimulation.py", "bench_fmi_floor.py", "timing.py"):
        shutil.copy(HERE / script, folder / "benchmarks" / script)
    run(folder, [sys.executable, "build_fmus.py"], folder)
    return folder


def environment(folder: Path) -> dict:
    """The environment that imports `folder`'s sources before any installed copy."""
    paths = [folder / "src", *(folder / "fmus" / p for p in _PACKAGES), folder / "benchmarks"]
    return os.environ | {"PYTHONPATH": os.pathsep.join(map(str, paths)), "PYTHONDONTWRITEBYTECODE": "1"}


def run(folder: Path, command: list[str], cwd: Path) -> str:
    done = subprocess.run(command, cwd=cwd, env=environment(folder), capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"{' '.join(command)} in {cwd} failed:\n{done.stdout}\n{done.stderr}")
    return done.stdout


def hostile_flights(count: int, path: Path) -> Path:
    """Flights 0 to `count` of seed 1, by this checkout's generator, as JSON in `path`."""
    from dataclasses import asdict

    from tecs_cosim.hostile_flights import seeded_case

    path.write_text(json.dumps([asdict(seeded_case(1, k)) for k in range(count + 1)]))
    return path


def measure_hostile(folder: Path, flights: Path, python_first: bool = False) -> dict:
    """CPU seconds per 1000 s flown of the flights in `flights` (`_HOSTILE_SCRIPT`), through FMI
    ("hostile") and, for a revision that has it, in process ("hostile python")."""
    engines = {"hostile": "fmi"}
    if (folder / "src" / "tecs_cosim" / "in_process.py").is_file():
        engines = (
            {"hostile python": "python", "hostile": "fmi"} if python_first else engines | {"hostile python": "python"}
        )
    figures = {}
    for key, engine in engines.items():
        text = run(folder, [sys.executable, "-c", _HOSTILE_SCRIPT, engine, str(flights)], folder / "benchmarks")
        figures[key] = float(re.search(r"hostile CPU ([\d.e-]+) s", text).group(1))
    return figures


def measure(
    folder: Path, seconds: float, campaign: bool, clock: str = "wall", steps: bool = True, python_first: bool = False
) -> dict:
    """(a), (b) and the floor [us per step] of the revision exported in `folder` (unless not
    `steps`); with `campaign`, the median process (CPU) time [s] of a case of bench_campaign.py's
    campaign (two 300 s runs, FMUs kept between cases, as a campaign's worker flies them), through
    FMI ("case") and, for a revision that has it, with the in-process engine ("case python"), in
    that order or the other (`python_first`)."""
    bench = folder / "benchmarks"
    figures = {}
    if steps:
        dist = ["--dist", str(folder / "dist"), "--seconds", str(seconds), "--clock", clock]
        text = run(folder, [sys.executable, "bench_cosimulation.py", *dist], bench)
        text += run(folder, [sys.executable, "bench_fmi_floor.py", *dist], bench)
        figures = {k: float(p.search(text).group(1)) for k, p in _FIGURES.items()}
    if campaign:
        script = _CASE_SCRIPT.replace("CASES", str(_CASES))
        engines = {"case": "fmi"}
        if (folder / "src" / "tecs_cosim" / "in_process.py").is_file():  # a revision with the in-process engine
            engines = {"case python": "python", "case": "fmi"} if python_first else engines | {"case python": "python"}
        for key, engine in engines.items():
            text = run(folder, [sys.executable, "-c", script, engine], bench)
            figures[key] = float(re.search(r"case CPU ([\d.e-]+) s", text).group(1))
    return figures


def line(label: str, f: dict) -> str:
    return (
        f"{label:>8}:"
        + (
            f" (a) {f['a']:6.1f}  (b) {f['b']:6.1f}  floor {f['floor']:5.1f} us per step;"
            f"  (b)/(a) {f['b'] / f['a']:4.2f}  floor/(b) {f['floor'] / f['b']:4.2f}"
            f"  {20000.0 / f['b']:4.0f} x real time;"
            if "a" in f
            else ""
        )
        + (f"  case {f['case']:.2f} s CPU = {60.0 / f['case']:.1f} cases/min/worker" if "case" in f else "")
        + (
            f"; in process {f['case python']:.2f} s = {60.0 / f['case python']:.1f} cases/min/worker"
            if "case python" in f
            else ""
        )
        + (f"  hostile flight {f['hostile']:.2f} s CPU per 1000 s flown" if "hostile" in f else "")
        + (f"; in process {f['hostile python']:.2f} s" if "hostile python" in f else "")
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--before", default="main")
    parser.add_argument("--after", default="HEAD")
    parser.add_argument("--seconds", type=float, default=100.0, help="simulated time per run [s]")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--campaign", action="store_true", help="also the CPU time of a campaign case")
    parser.add_argument(
        "--cases-only", action="store_true", help="only the CPU time of a campaign case (no (a), (b) and floor)"
    )
    parser.add_argument(
        "--hostile", type=int, metavar="N", help="only hostile flights 1 to N of seed 1, CPU time per 1000 s flown"
    )
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall", help="wall time or processor time")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_before_after_") as tmp:
        flights = hostile_flights(args.hostile, Path(tmp) / "flights.json") if args.hostile else None
        folders = {}
        for label, revision in (("before", args.before), ("after", args.after)):
            folders[label] = export(revision, Path(tmp) / label)
            check = "import tecs_cosim, citation_plant; print(tecs_cosim.__file__, citation_plant.__file__)"
            print(f"{label}: {revision} -> {run(folders[label], [sys.executable, '-c', check], Path(tmp)).strip()}")
        samples: dict[str, list[dict]] = {label: [] for label in folders}
        for k in range(args.repeats):
            print(f"repeat {k + 1}, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
            order = list(folders.items()) if k % 2 == 0 else list(folders.items())[::-1]  # alternate who goes first
            for label, folder in order:
                if flights is not None:
                    figures = measure_hostile(folder, flights, k % 2 == 1)
                else:
                    figures = measure(
                        folder,
                        args.seconds,
                        args.campaign or args.cases_only,
                        args.clock,
                        not args.cases_only,
                        k % 2 == 1,
                    )
                samples[label].append(figures)
                print(line(label, figures))
        runs = f"{args.seconds:g} s simulated per run, {args.clock} time"
        runs = "a campaign case's CPU time" if args.cases_only else runs
        runs = f"the CPU time of hostile flights 1 to {args.hostile}" if args.hostile else runs
        print(f"median of {args.repeats} repeats, {runs}:")
        medians = {label: {k: statistics.median(f[k] for f in s) for k in s[0]} for label, s in samples.items()}
        for label, f in medians.items():
            print(line(label, f))
        before, after = medians["before"], medians["after"]
        print("after / before: " + ", ".join(f"{k} {after[k] / before[k]:.2f}" for k in before if k in after))
        if "case python" in after and "case" in before:
            print(f"after in process / before: case {after['case python'] / before['case']:.2f}")
        if "hostile python" in after and "hostile" in before:
            ratio = after["hostile python"] / before["hostile"]
            print(
                f"after in process / before: hostile flight {ratio:.2f} ({1.0 / ratio:.2f} x the flights per CPU hour)"
            )


if __name__ == "__main__":
    main()
