"""Run one co-simulation FMU on its own, inputs held at their start values (`tecs-cosim fly-trim`).

It loads the FMU as the co-simulation runner does (`fmu_instance.py`) and returns the same Result.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from pathlib import Path

import numpy as np
from fmpy.fmi1 import FMICallException

from .errors import RunError
from .fmu_instance import FmuInstance
from .package import typed
from .results import Result


def _set_start_values(instance: FmuInstance, fmu: Path, start_values: dict) -> None:
    for name, value in start_values.items():
        variable = instance.variables.get(name)
        if variable is None:
            raise RunError(f"{fmu}: no variable {name!r}")
        try:
            instance.set_value(name, typed(variable, value))
        except ValueError as error:
            raise RunError(f"{fmu}: {name} {error}") from None


def _fly(instance: FmuInstance, stop_time: float, step_size: float) -> np.ndarray:
    """Initialize and step; the rows of time and outputs. RuntimeError with the log if refused."""
    latest = np.zeros(len(instance.output_names))
    instance.prepare(latest, 0, [], [])
    n = int(math.floor(stop_time / step_size + 1e-9))
    values = np.empty((n + 1, len(latest) + 1))
    t = 0.0
    try:
        instance.slave.enterInitializationMode()
        instance.slave.exitInitializationMode()
        instance.read_outputs()
        if instance.untrimmed():
            raise RuntimeError(
                f"{instance.md.modelName} did not trim (output trimmed is false)\n" + "\n".join(instance.log)
            )
        values[0] = 0.0, *latest
        for i in range(n):
            t = i * step_size
            instance.exchange_step(t, step_size)
            values[i + 1, 0] = t + step_size
            values[i + 1, 1:] = latest
    except FMICallException as error:
        message = f"{instance.md.modelName} refused the step at t = {t:g} s: {error}\n" + "\n".join(instance.log)
        raise RuntimeError(message) from error
    return values


def simulate(
    fmu: Path,
    stop_time: float,
    step_size: float = 0.02,
    start_values: dict[str, float | bool] | None = None,
) -> Result:
    """Instantiate, initialize and step an FMU to `stop_time` [s] with steps of `step_size` [s],
    recording its outputs (columns "time" and the output names) after each step.

    `start_values` (variable name -> value) are set before initialization. Raises RunError for an
    FMU that cannot be loaded or a start value that names no variable or does not fit it, and
    RuntimeError with the FMU's log if initialization or a step is refused, or if its Boolean
    output `trimmed` (the plant's) is false after initialization.
    """
    folder = Path(tempfile.mkdtemp(prefix="fmu_"))
    instance = None
    try:
        instance = FmuInstance(Path(fmu).stem, Path(fmu), str(fmu), folder / "fmu")
        instance.slave.setupExperiment(startTime=0.0)
        _set_start_values(instance, Path(fmu), start_values or {})
        values = _fly(instance, stop_time, step_size)
        return Result(["time", *instance.output_names], values, log=instance.log)
    finally:
        if instance is not None:
            instance.free()
        shutil.rmtree(folder, ignore_errors=True)
