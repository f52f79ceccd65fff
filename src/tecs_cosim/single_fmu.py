"""Run one co-simulation FMU on its own with fmpy's FMI layer, inputs held at their start values.

The main job of the plant issue (the plant flying trimmed) and the plant's contract tests use it;
the coupled system has its own runner.
"""

from __future__ import annotations

import ctypes
import math
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

_STATUS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")


def logging_callbacks(sink: list[str]) -> fmi2CallbackFunctions:
    """FMI callbacks whose logger appends "[STATUS] message" to `sink` (keep the object alive)."""

    def logger(_env, _instance, status, _category, message):
        sink.append(f"[{_STATUS[status] if 0 <= status < 6 else status}] {message.decode(errors='replace')}")

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(ctypes.byref(callbacks))
    return callbacks


@dataclass
class Result:
    """Time series of every output of one run, plus what the FMU logged."""

    names: list[str]  # "time" first, then the output names
    values: np.ndarray  # one row per communication point
    log: list[str]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]


def simulate(
    fmu: Path,
    stop_time: float,
    step_size: float = 0.02,
    start_values: dict[str, float | bool] | None = None,
) -> Result:
    """Instantiate, initialize and step an FMU to `stop_time`, recording its outputs each step.

    Raises RuntimeError with the FMU's log if a step is refused.
    """
    md = read_model_description(str(fmu))
    by_name = {v.name: v for v in md.modelVariables}
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    output_refs = [v.valueReference for v in outputs]
    log: list[str] = []
    callbacks = logging_callbacks(log)
    unzipped = extract(str(fmu), unzipdir=tempfile.mkdtemp(prefix="fmu_"))
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=md.modelName,
    )
    try:
        slave.instantiate(loggingOn=True, callbacks=callbacks)
        slave.setupExperiment(startTime=0.0)
        for name, value in (start_values or {}).items():
            variable = by_name[name]
            if variable.type == "Boolean":
                slave.setBoolean([variable.valueReference], [bool(value)])
            else:
                slave.setReal([variable.valueReference], [float(value)])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        n = int(math.floor(stop_time / step_size + 1e-9))
        values = np.empty((n + 1, len(outputs) + 1))
        values[0, 0] = 0.0
        values[0, 1:] = slave.getReal(output_refs)
        for i in range(n):
            t = i * step_size
            try:
                slave.doStep(currentCommunicationPoint=t, communicationStepSize=step_size)
            except Exception as error:
                message = f"{md.modelName} refused the step at t = {t:g} s: {error}\n" + "\n".join(log)
                raise RuntimeError(message) from error
            values[i + 1, 0] = t + step_size
            values[i + 1, 1:] = slave.getReal(output_refs)
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return Result(["time", *[v.name for v in outputs]], values, log)
