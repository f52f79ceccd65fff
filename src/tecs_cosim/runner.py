"""Co-simulation of an SSP package on fmpy's FMI layer: the package checked (`package.py`), its FMUs
made or kept (`Instances`), initialized with the outputs exchanged along the connections, and
stepped in the SSD's order, each on the latest outputs of the others (Gauss-Seidel), where fmpy's
`simulate_ssp` steps every FMU on the previous values. The README's "The co-simulation" is the
manual.
"""

from __future__ import annotations

import math
import shutil
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
from fmpy.fmi1 import FMICallException

from .archive import UnsafeArchive, extract
from .errors import BadOverride, NotTrimmed, RunError
from .fmu_instance import FmuInstance, is_warning
from .in_process import ENGINES, Fallback, in_process_instance
from .package import Package
from .results import Result

__all__ = ["ENGINES", "BadOverride", "Instances", "NotTrimmed", "Result", "RunError", "Runner"]


def _wire(ordered: list[FmuInstance], connections: list) -> tuple[np.ndarray, list[str]]:
    """Allocate the row of latest outputs (every instance's outputs side by side) and each
    instance's batched calls on it; return the row and its column names."""
    offsets, total = {}, 0
    for c in ordered:
        offsets[c.name] = total
        total += len(c.output_names)
    index = {(c.name, n): offsets[c.name] + k for c in ordered for k, n in enumerate(c.output_names)}
    inputs: dict[str, list] = {c.name: [] for c in ordered}
    for (sc, sv), (ec, ev) in connections:
        inputs[ec].append((ev, index[(sc, sv)]))
    latest = np.zeros(total)
    for c in ordered:
        wired = inputs[c.name]
        c.prepare(latest, offsets[c.name], [c.variables[v] for v, _ in wired], [k for _, k in wired])
    return latest, [f"{c.name}.{n}" for c in ordered for n in c.output_names]


def _check_trimmed(ordered: list[FmuInstance]) -> None:
    """Raise NotTrimmed if a component's Boolean output `trimmed` is false after initialization."""
    untrimmed = [c for c in ordered if c.untrimmed()]
    if untrimmed:
        messages = [f"{c.name}: {m}" for c in untrimmed for m in c.log if is_warning(m)]
        names = ", ".join(c.name for c in untrimmed)
        raise NotTrimmed(
            f"initialization failed: {names} did not trim (output trimmed is false)"
            + "".join(f"\n{m}" for m in messages[-5:]),
            [c.name for c in untrimmed],
        )


def _initialize(ordered: list[FmuInstance], values: dict, stop_time: float) -> None:
    """Set the parameters, exchange the outputs along the connections in initialization mode (as
    many rounds as there are components, so values propagate through chains), exit
    initialization mode in order, refuse a component whose output `trimmed` then reads false
    (NotTrimmed), and exchange once more: a component's first step sees the outputs the others
    have after initialization. An FMU that refuses an initialization call: RunError with the last
    warnings logged."""
    try:
        for c in ordered:
            c.slave.setupExperiment(startTime=0.0, stopTime=stop_time)
        by_name = {c.name: c for c in ordered}
        for (component, variable), value in values.items():
            by_name[component].set_value(variable, value)
        for c in ordered:
            c.slave.enterInitializationMode()
        for c in ordered:
            c.read_outputs()
        for _ in ordered:
            for c in ordered:
                c.write_inputs()
                c.read_outputs()
        for c in ordered:
            c.slave.exitInitializationMode()
            c.read_outputs()
        _check_trimmed(ordered)
        for c in ordered:
            c.write_inputs()
            c.read_outputs()
    except FMICallException as error:
        messages = [f"{c.name}: {m}" for c in ordered for m in c.log if is_warning(m)]
        raise RunError(f"initialization failed: {error}" + "".join(f"\n{m}" for m in messages[-5:])) from error


def _step(ordered, latest, names, stop_time, step, progress, record) -> Result:
    """Step every component in order from 0 to `stop_time` [s]; a row per step once every
    component has made it. An FMU error or a KeyboardInterrupt ends the run early."""
    n_steps = int(math.floor(stop_time / step + 1e-9))
    rows = np.empty((n_steps + 1, len(names) + 1))
    rows[:, 0] = np.arange(n_steps + 1) * step  # (i + 1) * step, as each step's end is computed
    rows[0, 1:] = latest
    body = rows[:, 1:]  # a row's outputs, written at once every step
    done = 0  # rows[: done + 1] are complete
    error = stopped_by = ""
    t = 0.0
    recorder = record(["time", *names]) if record is not None else None
    steps = [c.exchange_step for c in ordered]
    k = 0  # the component stepping
    try:
        for i in range(n_steps):
            t = i * step
            for k, exchange_step in enumerate(steps):  # noqa: B007 (k names the failing one)
                exchange_step(t, step)
            body[i + 1] = latest
            done = i + 1
            if recorder is not None:
                recorder.update(rows[: done + 1])
            if progress is not None:
                progress(done, n_steps)
    except FMICallException as failure:
        messages = [m for comp in ordered for m in comp.log if is_warning(m)]
        detail = "\n".join(messages[-5:])
        error = f"t = {t:g} s: {ordered[k].name} stopped the run ({failure})" + (f"\n{detail}" if detail else "")
        stopped_by = "fmu-error"
    except KeyboardInterrupt:
        error = f"interrupted at t = {t:g} s"
        stopped_by = "interrupted"
    finally:
        if recorder is not None:
            recorder.close(rows[: done + 1])
    log = [f"{c.name}: {m}" for c in ordered for m in c.log]
    return Result(["time", *names], rows[: done + 1], not error, error, log, stopped_by)


class Instances:
    """A package's FMUs extracted and instantiated once, for many runs in one process.

    `Runner.run` makes one for its run and closes it after: what `tecs-cosim run` does. Kept across
    runs (`Runner.run(..., instances=...)`), the package is extracted once. After a run that
    completed, each FMU is terminated, and reset at the next run (fmi2Reset: pythonfmu makes a new
    object of the FMU's Python class, with its start values) instead of freed and instantiated
    again. After a run that did not complete (an FMU error, a refused initialization, an
    interruption) the FMUs are freed, and the next run instantiates them anew from the extracted
    files. `close` frees them and deletes the files.

    With `engine` "python", each pythonfmu FMU of the package is its Python object in this process
    (`in_process.InProcessInstance`, the same calls without fmpy and pythonfmu's binary; any other
    FMU through FMI): a run then raises `in_process.Fallback` where it could differ from the FMI run,
    and `Runner.run` flies it again through FMI.

    Parameters
    ----------
    runner : Runner
        A runner of the package: its checks and components (its overrides do not matter).
    engine : str
        "fmi" (fmpy and each FMU's binary) or "python" (in process), one of `ENGINES`.
    """

    def __init__(self, runner: Runner, engine: str = "fmi"):
        if engine not in ENGINES:
            raise ValueError(f"engine {engine!r}: one of {', '.join(ENGINES)}")
        self.engine = engine
        self.ssp = runner.ssp
        self._elements = [(name, runner.package.sources[name]) for name in runner.package.order]
        self.root = Path(tempfile.mkdtemp(prefix="tecs_ssp_"))
        self._extracted = False
        self._folders: set[Path] = set()  # the FMUs' folders, extracted by an instance made before
        self._instances: dict[str, FmuInstance] = {}

    def open(self) -> dict[str, FmuInstance]:
        """The FMU instances, ready for fmi2SetupExperiment: reset if kept, otherwise instantiated."""
        if not self._extracted:
            try:
                extract(self.ssp, self.root / "ssp", str(self.ssp))
            except UnsafeArchive as error:
                raise RunError(str(error)) from error
            except (zipfile.BadZipFile, OSError) as error:
                raise RunError(f"{self.ssp}: cannot extract the archive ({error})") from error
            self._extracted = True
        if self._instances:
            try:
                for instance in self._instances.values():
                    instance.reset()
                return self._instances
            except FMICallException:
                self.release(keep=False)
        for index, (name, entry) in enumerate(self._elements):
            folder = self.root / f"fmu{index}"  # not the component's name: that is the SSD's text
            label = f"component {name}: {entry}"
            make = FmuInstance if self.engine == "fmi" else in_process_instance
            self._instances[name] = make(name, self.root / "ssp" / entry, label, folder, folder in self._folders)
            self._folders.add(folder)
        return self._instances

    def release(self, keep: bool) -> None:
        """End a run: terminate each FMU, and free it unless `keep`."""
        for instance in self._instances.values():
            if keep:
                instance.terminate()
            else:
                instance.free()
        if not keep:
            self._instances = {}

    def close(self) -> None:
        """Free the FMUs and delete the extracted files."""
        self.release(keep=False)
        shutil.rmtree(self.root, ignore_errors=True)


class Runner:
    """Load an SSP package, check it, and co-simulate it.

    Parameters
    ----------
    ssp : Path
        The .ssp archive.
    overrides : dict
        "component.variable" -> value, applied after the SSD's parameter bindings.

    Everything about the package that can be checked without loading an FMU is checked here (its
    `package`); `run` checks the rest (connections and parameters against the FMUs) before the
    first step.
    """

    def __init__(self, ssp: Path, overrides: dict[str, float | bool] | None = None):
        self.package = Package(ssp, overrides)
        self.ssp = self.package.path

    def run(
        self,
        stop_time: float,
        step: float = 0.02,
        progress: Callable[[int, int], None] | None = None,
        record: Callable | None = None,
        instances: Instances | None = None,
        engine: str = "fmi",
    ) -> Result:
        """Co-simulate from 0 to `stop_time` [s] with a fixed communication step `step` [s].

        `progress(done, total)` is called after each step; `record(names)`, if given, is called
        once the columns are known and returns an object whose `update(rows)` is called after each
        step and `close(rows)` at the end with every good row so far (`results.CsvStream`).
        `instances`: the package's FMUs kept from earlier runs in this process (an `Instances` of
        this package), to reuse; by default they are made for this run and closed after it.
        `engine` ("fmi" or "python": see `Instances`) of the instances made for this run. A run
        through the in-process engine that raises `in_process.Fallback` is flown again from the start
        through FMI, with FMUs made for it (`progress` and `record` then see both runs).
        Raises RunError if the run cannot start; a run stopped by an FMU error or a
        KeyboardInterrupt returns the steps simulated so far, marked incomplete."""
        if not (math.isfinite(step) and step > 0.0):
            raise RunError(f"communication step {step} s: it must be finite and positive")
        if not (math.isfinite(stop_time) and stop_time > 0.0):
            raise RunError(f"stop time {stop_time} s: it must be finite and positive")
        if instances is not None and instances.ssp != self.ssp:
            raise ValueError(f"the instances are of {instances.ssp}, not of {self.ssp}")
        fmus = instances if instances is not None else Instances(self, engine)
        try:
            return self._run(fmus, instances is None, stop_time, step, progress, record)
        except Fallback:
            return self.run(stop_time, step, progress, record)

    def _run(self, fmus: Instances, own: bool, stop_time, step, progress, record) -> Result:
        """`run` on the FMUs `fmus` (closed after the run if `own`, otherwise released)."""
        completed = False
        try:
            loaded = fmus.open()
            values, warnings = self.package.check({name: c.variables for name, c in loaded.items()})
            ordered = [loaded[name] for name in self.package.order]
            latest, names = _wire(ordered, self.package.connections)
            _initialize(ordered, values, stop_time)
            result = _step(ordered, latest, names, stop_time, step, progress, record)
            result.warnings = warnings
            completed = result.complete
            return result
        finally:
            if own:
                fmus.close()
            else:
                fmus.release(keep=completed)
