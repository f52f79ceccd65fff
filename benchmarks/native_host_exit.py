"""How often a native FMI host fails at process exit with our FMUs.

    python benchmarks/native_host_exit.py [--dist dist] [--runs 30] [--stop-time 5] [--hosts ecos,c,...]
                                          [--models Aircraft3DoF,...]

Native hosts, each run `--runs` times with the environment of `tecs-cosim host-env` (a crash at
exit shows as an exit code that is a signal, such as -11 or -6):
`ecos`: Ecos's `ecos simulate --noParallel` on each scenario's package (also counting the runs
whose CSV is incomplete); `ecos-parallel`: the same with Ecos stepping the FMUs from its threads;
`c`: a minimal C host (`c_host/fmi2_host.c`, compiled here with the system's cc) on each FMU of
`--models` alone, once freeing the instance (fmi2Terminate, fmi2FreeInstance) and once leaving it
to the process exit; `c-master`: the C master of `c_host/fmi2_cosim.c` on each package, from
three threads of which one exits after every step while the others go on calling; `libcosim`:
libcosimpy on each package (`libcosim_run.py`, three worker threads asked for); `fmpy`: the
`fmpy simulate` command (a Python host) on each FMU of `--models` alone, at --output-interval 0.02.
`--models` takes the closed-loop FMUs of `tecs-cosim build` too (their file stem is their model
identifier), e.g. `--hosts c,fmpy --models airspeed_step,altitude_step,max_climb,resilience`. Not
a timed test: a measurement to quote.
"""

from __future__ import annotations

import argparse
import collections
import csv
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from fmpy import read_model_description

from tecs_cosim.host_env import ecos_command, native_host_environment
from tecs_cosim.native_plan import write_plan
from tecs_cosim.scenarios import SCENARIOS

HOSTS = ("ecos", "ecos-parallel", "c", "c-master", "libcosim", "fmpy")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dist", type=Path, default=Path("dist"))
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--stop-time", type=float, default=5.0)
    parser.add_argument("--hosts", default=",".join(HOSTS), help="comma-separated: " + ", ".join(HOSTS))
    parser.add_argument("--models", default="Aircraft3DoF,TecsController,SetpointSchedule,JSBSimAircraft")
    args = parser.parse_args()
    args.hosts = args.hosts.split(",")
    if set(args.hosts) - set(HOSTS):
        parser.error(f"unknown hosts {sorted(set(args.hosts) - set(HOSTS))}: choose from {', '.join(HOSTS)}")
    environment = {**os.environ, **native_host_environment()}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for parallel in (False, True):
            if ("ecos-parallel" if parallel else "ecos") in args.hosts:
                ecos(args, folder, environment, parallel)
        if "c" in args.hosts:
            c_host(args, folder, environment)
        if "c-master" in args.hosts:
            c_master(args, folder, environment)
        if "libcosim" in args.hosts:
            libcosim(args, folder, environment)
        if "fmpy" in args.hosts:
            fmpy_command(args)


def ecos(args, folder: Path, environment: dict, parallel: bool) -> None:
    command = ecos_command(folder)
    for name in SCENARIOS:
        codes = collections.Counter()
        incomplete = 0
        for _ in range(args.runs):
            done = subprocess.run(
                [
                    str(command),
                    "simulate",
                    "--path",
                    str((args.dist / f"{name}.ssp").resolve()),
                    "--stepSize",
                    "0.02",
                    "--stopTime",
                    str(args.stop_time),
                    "--parameterSet",
                    name,
                    "-l",
                    "warn",
                ]
                + ([] if parallel else ["--noParallel"]),
                cwd=folder,
                env=environment,
                capture_output=True,
                timeout=300,
            )
            codes[done.returncode] += 1
            rows = list(csv.reader((folder / f"{name}.csv").open())) if (folder / f"{name}.csv").exists() else []
            last = float(rows[-1][1]) if len(rows) > 1 else 0.0
            incomplete += last < args.stop_time - 0.03
        label = "ecos parallel" if parallel else "ecos"
        print(f"{label:<13} {name:<16} {args.runs} runs: exit codes {dict(codes)}, incomplete CSV {incomplete}")


def _compile(folder: Path, source: str) -> Path | None:
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        print(f"no C compiler: {source} not measured")
        return None
    host = folder / Path(source).stem
    subprocess.run(
        [compiler, "-O2", "-o", str(host), str(Path(__file__).parent / "c_host" / source), "-ldl", "-lpthread"],
        check=True,
    )
    return host


def c_master(args, folder: Path, environment: dict) -> None:
    host = _compile(folder, "fmi2_cosim.c")
    if host is None:
        return
    steps = str(int(args.stop_time / 0.02))
    for name in SCENARIOS:
        plan = write_plan(args.dist / f"{name}.ssp", name, folder / f"plan-{name}")
        codes = collections.Counter()
        for _ in range(args.runs):
            done = subprocess.run(
                [str(host), str(plan), "3", steps, "0.02", "1"], env=environment, capture_output=True, timeout=300
            )
            codes[done.returncode] += 1
        print(f"{'C master':<13} {name:<16} {args.runs} runs: exit codes {dict(codes)}")


def libcosim(args, folder: Path, environment: dict) -> None:
    script = Path(__file__).parent / "libcosim_run.py"
    for name in SCENARIOS:
        codes = collections.Counter()
        work = folder / f"libcosim-{name}"
        work.mkdir()
        for _ in range(args.runs):
            done = subprocess.run(
                [
                    sys.executable,
                    str(script),
                    str((args.dist / f"{name}.ssp").resolve()),
                    str(args.stop_time),
                    "3",
                    str(work),
                ],
                env=environment,
                capture_output=True,
                timeout=300,
            )
            codes[done.returncode] += 1
        print(f"{'libcosim':<13} {name:<16} {args.runs} runs: exit codes {dict(codes)}")


def fmpy_command(args) -> None:
    """`fmpy simulate` in a fresh Python process per run: a Python host needs no host-env."""
    for model in args.models.split(","):
        fmu = (args.dist / f"{model}.fmu").resolve()
        codes = collections.Counter()
        for _ in range(args.runs):
            with tempfile.TemporaryDirectory() as out:
                done = subprocess.run(
                    [
                        sys.executable,
                        "-m",
                        "fmpy",
                        "simulate",
                        str(fmu),
                        "--stop-time",
                        str(args.stop_time),
                        "--output-interval",
                        "0.02",
                        "--output-file",
                        str(Path(out) / "result.csv"),
                    ],
                    capture_output=True,
                    timeout=300,
                )
            codes[done.returncode] += 1
        print(f"{'fmpy':<13} {model:<16} {args.runs} runs: exit codes {dict(codes)}")


def c_host(args, folder: Path, environment: dict) -> None:
    host = _compile(folder, "fmi2_host.c")
    if host is None:
        return
    steps = str(int(args.stop_time / 0.02))
    for model in args.models.split(","):
        fmu = args.dist / f"{model}.fmu"
        unzipped = folder / model
        shutil.unpack_archive(fmu, unzipped, "zip")
        guid = read_model_description(str(fmu)).guid
        for free in (True, False):
            codes = collections.Counter()
            for _ in range(args.runs):
                done = subprocess.run(
                    [str(host), str(unzipped.resolve()), model, guid, steps, "0.02", *([] if free else ["nofree"])],
                    env=environment,
                    capture_output=True,
                    timeout=300,
                )
                codes[done.returncode] += 1
            how = "with fmi2FreeInstance" if free else "without fmi2FreeInstance"
            print(f"{'C host':<13} {model:<16} {how:<25} {args.runs} runs: exit codes {dict(codes)}")


if __name__ == "__main__":
    main()
