"""A small FMI 2.0 co-simulation instance for the contract tests: variables by name, log kept."""

from __future__ import annotations

import ctypes
import itertools
import shutil
import tempfile
from pathlib import Path

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

DISCARD = 2
_STATUS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")
_SINKS: dict[str, list[str]] = {}  # instance name -> its log
_NUMBERS = itertools.count()


def _route(_env, instance, status, _category, message):
    sink = _SINKS.get(instance.decode(errors="replace"))
    if sink is not None:
        sink.append(f"[{_STATUS[status] if 0 <= status < 6 else status}] {message.decode(errors='replace')}")


def _routed_callbacks(instance_name: str, sink: list[str]) -> fmi2CallbackFunctions:
    """FMI callbacks whose logger files "[STATUS] message" under the instance that sent it.

    fmpy's logger proxy (which formats the variadic FMI logger's message) keeps one Python logger
    per process, the last one registered, and gives it every instance's messages: a logger that
    appends to one list would collect the messages of all instances alive. This one routes by the
    instance name each message comes with (unique per Instance)."""
    _SINKS[instance_name] = sink
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(_route)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(ctypes.byref(callbacks))
    return callbacks


class Instance:
    """One instantiated FMU; `step` returns the FMI status instead of raising on discard.

    `unzipped`: a folder the FMU is already extracted to, shared by the instances given it (left
    in place on close); by default every instance extracts the FMU into a folder of its own."""

    def __init__(self, fmu: Path, name: str = "instance", unzipped: Path | None = None):
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self.log: list[str] = []
        self.name = f"{name}-{next(_NUMBERS)}"
        self._callbacks = _routed_callbacks(self.name, self.log)
        self._own_dir = unzipped is None
        self._dir = extract(str(fmu), unzipdir=tempfile.mkdtemp(prefix="fmu_")) if unzipped is None else str(unzipped)
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self._dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        self.slave.instantiate(loggingOn=True, callbacks=self._callbacks)
        self.time = 0.0

    def initialize(self, **start) -> Instance:
        self.slave.setupExperiment(startTime=0.0)
        self.set(**start)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        self.time = 0.0
        return self

    def set(self, **values) -> None:
        for name, value in values.items():
            if self.type[name] == "Boolean":
                self.slave.setBoolean([self.vr[name]], [bool(value)])
            else:
                self.slave.setReal([self.vr[name]], [float(value)])

    def get(self, *names: str) -> list[float]:
        return self.slave.getReal([self.vr[n] for n in names])

    def step(self, dt: float = 0.02) -> int:
        try:
            self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=dt)
        except FMICallException as error:
            return error.status
        self.time += dt
        return 0

    def close(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()
        _SINKS.pop(self.name, None)
        if self._own_dir:
            shutil.rmtree(self._dir, ignore_errors=True)
