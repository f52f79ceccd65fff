"""One libcosim (libcosimpy) co-simulation of a package, with a chosen number of worker threads.

    python benchmarks/libcosim_run.py <package.ssp> <stop time [s]> <worker threads> [<folder>] [--no-outputs]

libcosim's fixed-step algorithm steps the slaves from a pool of worker threads (native threads,
without a Python thread state of their own). Its size comes from the `numWorkerThreads` attribute
of the SSD's OSP annotation when libcosim takes the step from the package (`from_ssp_file` without
a step size), so the package is copied into `<folder>` (a temporary one by default) with that
attribute set. Prints the last value of every Real output of every slave (17 digits), and the
number of Python thread states the interpreter has after the run and once the execution, with its
pool, is destroyed. With `--no-outputs`, no observer (libcosim's last-value observer reads every
variable of every slave at every step) and no outputs. Used by tests/scenario/test_native_threads.py,
benchmarks/bench_hosts.py and benchmarks/native_host_exit.py.
"""

from __future__ import annotations

import ctypes
import gc
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"


def with_workers(ssp: Path, workers: int, folder: Path) -> Path:
    """A copy of the package `ssp` in `folder` whose fixed-step algorithm has `workers` threads."""
    copy = folder / ssp.name
    with zipfile.ZipFile(ssp) as source, zipfile.ZipFile(copy, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "SystemStructure.ssd":
                for prefix, uri in (
                    ("ssd", "http://ssp-standard.org/SSP1/SystemStructureDescription"),
                    ("ssc", "http://ssp-standard.org/SSP1/SystemStructureCommon"),
                    ("osp", OSP),
                ):
                    ET.register_namespace(prefix, uri)
                root = ET.fromstring(data)
                algorithms = root.findall(f".//{{{OSP}}}FixedStepAlgorithm")
                if len(algorithms) != 1:
                    raise ValueError(f"{ssp}: {len(algorithms)} OSP FixedStepAlgorithm annotations, not 1")
                algorithms[0].set("numWorkerThreads", str(workers))
                data = ET.tostring(root, xml_declaration=True, encoding="utf-8")
            target.writestr(item, data)
    return copy


def thread_states() -> int:
    """How many Python thread states the interpreter has (ours and any a native host thread keeps)."""
    api = ctypes.pythonapi
    api.PyInterpreterState_Main.restype = ctypes.c_void_p
    api.PyInterpreterState_ThreadHead.restype = api.PyThreadState_Next.restype = ctypes.c_void_p
    api.PyInterpreterState_ThreadHead.argtypes = api.PyThreadState_Next.argtypes = [ctypes.c_void_p]
    count, state = 0, api.PyInterpreterState_ThreadHead(api.PyInterpreterState_Main())
    while state:
        count += 1
        state = api.PyThreadState_Next(state)
    return count


def run(ssp: Path, stop_time: float, workers: int, folder: Path, outputs: bool = True) -> None:
    """Co-simulate `ssp` for `stop_time` [s] with `workers` threads asked for; print what the module says."""
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(with_workers(ssp, workers, folder)))
    observer = CosimObserver.create_last_value() if outputs else None
    if observer is not None:
        execution.add_observer(observer)
    start = time.perf_counter()
    if not execution.simulate_until(int(round(stop_time * 1e9))):
        raise SystemExit("libcosim: simulate_until failed")
    print(f"seconds {time.perf_counter() - start:.6f}")
    for slave in execution.slave_infos() if observer is not None else []:
        references = [
            v.reference
            for v in execution.slave_variables(slave.index)
            if v.type == CosimVariableType.REAL.value and v.causality == CosimVariableCausality.OUTPUT.value
        ]
        for reference, value in zip(references, observer.last_real_values(slave.index, references)):
            print(f"output {slave.name.decode()} {reference} {value!r}")
    print(f"python thread states after the run {thread_states()}")
    del execution, observer
    gc.collect()
    print(f"python thread states after the execution {thread_states()}")
    sys.stdout.flush()


def main() -> None:
    arguments = [a for a in sys.argv[1:] if a != "--no-outputs"]
    outputs = len(arguments) == len(sys.argv) - 1
    ssp, stop_time, workers = Path(arguments[0]).resolve(), float(arguments[1]), int(arguments[2])
    if len(arguments) > 3:
        run(ssp, stop_time, workers, Path(arguments[3]), outputs)
        return
    with tempfile.TemporaryDirectory() as tmp:
        run(ssp, stop_time, workers, Path(tmp), outputs)


if __name__ == "__main__":
    main()
