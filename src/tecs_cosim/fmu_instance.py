"""One FMI 2.0 co-simulation FMU instance on fmpy's FMI layer: checked, loaded, instantiated with its
own log, its outputs and connected inputs exchanged in batched calls, freed.

The co-simulation runner and the single-FMU run (`single_fmu.py`) both load FMUs through it.
"""

from __future__ import annotations

import contextlib
import ctypes
import itertools
import os
import re
import weakref
import zipfile
from pathlib import Path

import numpy as np
from fmpy import calloc, free, read_model_description, sharedLibraryExtension
from fmpy import platform as fmi_platform
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Boolean,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Integer,
    fmi2Real,
    fmi2True,
    fmi2ValueReference,
    fmi2Warning,
)
from fmpy.logging import addLoggerProxy

from .archive import UnsafeArchive, checked_names, extract
from .errors import RunError, one_line

_STATUS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")
_CALLBACKS: weakref.WeakValueDictionary = weakref.WeakValueDictionary()  # componentEnvironment -> callbacks
_KEYS = itertools.count(1)
_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def log_entry(status: int, message: bytes) -> str:
    """A message as an instance's log keeps it: "[STATUS] text" (the text decoded as the FMU sent it)."""
    return f"[{_STATUS[status] if 0 <= status < 6 else status}] {message.decode(errors='replace')}"


def _route(env, _instance, status, _category, message):
    callbacks = _CALLBACKS.get(env or 0)
    if callbacks is not None:
        callbacks.sink.append(log_entry(status, message))


_ROUTER = fmi2CallbackLoggerTYPE(_route)


def logging_callbacks(sink: list[str]) -> fmi2CallbackFunctions:
    """FMI callbacks whose logger appends "[STATUS] message" to `sink` (keep the object alive).

    fmpy's logger proxy (it formats the variadic FMI logger's message) keeps one Python logger per
    process, the last one registered, and gives it the messages of every instance: a logger that
    closed over its own sink collected the messages of all FMUs alive. So every set of callbacks
    carries its own componentEnvironment, which the FMU passes back with each message, and one
    router appends the message to the sink registered under it."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _ROUTER
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    key = next(_KEYS)
    callbacks.componentEnvironment = key
    callbacks.sink = sink
    _CALLBACKS[key] = callbacks
    addLoggerProxy(ctypes.byref(callbacks))
    return callbacks


_LOGGED_STATUS = re.compile(r"(?:[^\[]*: )?\[(\w+)\]")  # "[STATUS] ..." or "<component>: [STATUS] ..."


def is_warning(message: str) -> bool:
    """Whether a logged message ("[STATUS] text", or "<component>: [STATUS] text") has a status
    other than fmi2OK (a warning, discard or error)."""
    status = _LOGGED_STATUS.match(message)
    return not (status and status.group(1) == "OK")


def model_description(fmu_path: Path, label: str):
    """The model description of an FMI 2.0 co-simulation FMU, its entries checked first; RunError,
    prefixed with `label`, for anything else (not a zip, no or an invalid modelDescription.xml,
    another FMI version or interface, a modelIdentifier that is not a C identifier)."""
    try:
        with zipfile.ZipFile(fmu_path) as z:
            names = checked_names(z, label)
    except zipfile.BadZipFile as error:
        raise RunError(f"{label}: not an FMU ({error})") from error
    except UnsafeArchive as error:
        raise RunError(str(error)) from error
    if "modelDescription.xml" not in names:
        raise RunError(f"{label}: not an FMU (no modelDescription.xml)")
    try:
        md = read_model_description(str(fmu_path))
    except Exception as error:  # lxml's syntax errors, fmpy's ValidationError and plain Exceptions
        raise RunError(f"{label}: invalid modelDescription.xml: {one_line(error)}") from error
    if md.fmiVersion != "2.0":
        raise RunError(f"{label}: FMI {md.fmiVersion}; the runner runs FMI 2.0 co-simulation FMUs")
    if md.coSimulation is None:
        raise RunError(f"{label}: no co-simulation interface; the runner runs FMI 2.0 co-simulation FMUs")
    identifier = md.coSimulation.modelIdentifier
    if not _C_IDENTIFIER.fullmatch(identifier or ""):
        # fmpy loads binaries/<platform>/<modelIdentifier><extension>: a path here would load a
        # library from outside the FMU
        raise RunError(f"{label}: modelIdentifier {identifier!r} is not a C identifier, as FMI 2.0 requires")
    return md


class FmuInstance:
    """One instantiated FMU with its variables by name, its log and the batched FMI calls of a step.

    Per step: one fmi2SetReal of all its connected inputs, fmi2DoStep, one fmi2GetReal of its Real
    outputs (and one fmi2GetInteger / fmi2GetBoolean if it has such outputs). The calls go to fmpy's
    loaded library with preallocated ctypes arrays; a status above fmi2Warning raises fmpy's
    FMICallException as fmpy itself does.

    Parameters
    ----------
    name : str
        The instance's name (the SSD's component name).
    fmu_path : Path
        The .fmu file.
    label : str
        How messages name it, e.g. "component aircraft: resources/Aircraft3DoF.fmu".
    folder : Path
        Where to extract it (created; the caller removes it).
    extracted : bool
        The FMU is already extracted in `folder` (by an earlier instance: `runner.Instances`).
    """

    def __init__(self, name: str, fmu_path: Path, label: str, folder: Path, extracted: bool = False):
        self.name = name
        self.md = model_description(fmu_path, label)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.log: list[str] = []
        self.slave = None
        if not extracted:
            try:
                extract(fmu_path, folder, label)
            except UnsafeArchive as error:
                raise RunError(str(error)) from error
        self.slave = self._instantiate(folder, label)
        outputs = [v for v in self.md.modelVariables if v.causality == "output"]
        self.reals = [v for v in outputs if v.type == "Real"]
        self.integers = [v for v in outputs if v.type in ("Integer", "Enumeration")]
        self.booleans = [v for v in outputs if v.type == "Boolean"]
        self.output_names = [v.name for v in (*self.reals, *self.integers, *self.booleans)]
        self.inputs: list = []  # the connected Real input variables, in the order of `prepare`'s sources
        self.read_outputs = self.write_inputs = self.exchange_step = self._unprepared

    def _instantiate(self, folder: Path, label: str):
        """Load the FMU's binary from `folder` and instantiate it (fmpy's FMU2Slave); RunError if it
        cannot be."""
        self._callbacks = logging_callbacks(self.log)
        identifier = self.md.coSimulation.modelIdentifier
        binary = f"binaries/{fmi_platform}/{identifier}{sharedLibraryExtension}"
        if not (folder / binary).is_file():
            raise RunError(f"{label}: no binary for this platform ({binary} is not in the FMU)")
        cwd = os.getcwd()
        try:
            slave = FMU2Slave(
                guid=self.md.guid, unzipDirectory=str(folder), modelIdentifier=identifier, instanceName=self.name
            )
        except Exception as error:  # fmpy raises plain Exceptions when a library does not load
            raise RunError(f"{label}: cannot load {binary}: {one_line(error)}") from error
        finally:
            os.chdir(cwd)  # fmpy changes into the binary's folder and stays there if loading fails
        try:
            slave.instantiate(loggingOn=True, callbacks=self._callbacks)
        except Exception as error:
            messages = "".join(f"\n{m}" for m in self.log[-5:])
            raise RunError(f"{label}: fmi2Instantiate failed ({one_line(error)}){messages}") from error
        return slave

    def set_value(self, name: str, value) -> None:
        """Set one variable to a value already of its type (float, int, bool or str)."""
        v = self.variables[name]
        if v.type == "Real":
            self.slave.setReal([v.valueReference], [value])
        elif v.type == "Boolean":
            self.slave.setBoolean([v.valueReference], [value])
        elif v.type == "String":
            self.slave.setString([v.valueReference], [value])
        else:
            self.slave.setInteger([v.valueReference], [value])

    def prepare(self, latest: np.ndarray, offset: int, inputs: list, sources: list[int]) -> None:
        """Allocate the batched calls' arrays and make the calls of a step: `read_outputs()`,
        `write_inputs()` and `exchange_step(t, step)` (write the inputs, fmi2DoStep, read the
        outputs). The outputs (Real, then Integer, then Boolean, as in `output_names`) are read
        straight into `latest` (all instances' outputs side by side) at `offset`; `inputs` are the
        connected Real input variables and `sources` the indices in `latest` of the outputs wired
        to them. The calls are closures over their arrays and fmpy's library functions: they run
        once per component and step, where attribute lookups cost as much as the work."""
        dll = self.slave.dll
        # the arguments that do not change made ctypes objects once: ctypes converts a Python
        # int or bool anew at every call
        c, true = ctypes.c_void_p(self.slave.component), fmi2Boolean(fmi2True)
        get_real, get_int, get_bool = dll.fmi2GetReal, dll.fmi2GetInteger, dll.fmi2GetBoolean
        set_real, do_step = dll.fmi2SetReal, dll.fmi2DoStep
        n, ni, nb = len(self.reals), len(self.integers), len(self.booleans)
        n_c, ni_c, nb_c = ctypes.c_size_t(n), ctypes.c_size_t(ni), ctypes.c_size_t(nb)
        out_vr = (fmi2ValueReference * n)(*[v.valueReference for v in self.reals])
        out = (fmi2Real * n).from_buffer(latest, offset * latest.itemsize)
        int_vr = (fmi2ValueReference * ni)(*[v.valueReference for v in self.integers])
        ints = (fmi2Integer * ni)()
        int_np = np.frombuffer(ints, dtype=np.int32)
        int_view = latest[offset + n : offset + n + ni]
        bool_vr = (fmi2ValueReference * nb)(*[v.valueReference for v in self.booleans])
        bools = (fmi2Boolean * nb)()  # recorded as the FMU gives them: fmi2True is 1, fmi2False 0
        bool_np = np.frombuffer(bools, dtype=np.int32)
        self._bool_view = bool_view = latest[offset + n + ni : offset + n + ni + nb]
        self.inputs = list(inputs)
        n_in = len(inputs)
        n_in_c = ctypes.c_size_t(n_in)
        in_vr = (fmi2ValueReference * n_in)(*[v.valueReference for v in inputs])
        in_buf = (fmi2Real * n_in)()
        in_view = np.frombuffer(in_buf, dtype=np.float64)
        take, source_index = latest.take, np.array(sources, dtype=np.intp)

        def read_outputs() -> None:
            """Read every output into its place in the shared row of latest values."""
            status = get_real(c, out_vr, n_c, out)
            if status > fmi2Warning:
                raise FMICallException(function="fmi2GetReal", status=status)
            if ni:
                status = get_int(c, int_vr, ni_c, ints)
                if status > fmi2Warning:
                    raise FMICallException(function="fmi2GetInteger", status=status)
                int_view[...] = int_np
            if nb:
                status = get_bool(c, bool_vr, nb_c, bools)
                if status > fmi2Warning:
                    raise FMICallException(function="fmi2GetBoolean", status=status)
                bool_view[...] = bool_np

        def write_inputs() -> None:
            """Set the connected inputs from the shared row of latest values."""
            if n_in:
                take(source_index, out=in_view, mode="clip")  # the indices are in range: not checked again
                status = set_real(c, in_vr, n_in_c, in_buf)
                if status > fmi2Warning:
                    raise FMICallException(function="fmi2SetReal", status=status)

        def exchange_step(t: float, step: float) -> None:
            """Set the inputs, fmi2DoStep from `t` [s] over `step` [s], read the outputs."""
            write_inputs()
            status = do_step(c, t, step, true)
            if status > fmi2Warning:
                raise FMICallException(function="fmi2DoStep", status=status)
            read_outputs()

        self.read_outputs, self.write_inputs, self.exchange_step = read_outputs, write_inputs, exchange_step

    def _unprepared(self, *args) -> None:
        raise RuntimeError(f"{self.name}: prepare() makes the calls of a step")

    def untrimmed(self) -> bool:
        """Whether its Boolean output `trimmed` (a plant's) read false at the last `read_outputs`."""
        names = [v.name for v in self.booleans]
        return "trimmed" in names and self._bool_view[names.index("trimmed")] == 0

    def terminate(self) -> None:
        """fmi2Terminate (an instance in error may refuse it)."""
        if self.slave is not None:
            with contextlib.suppress(FMICallException):
                self.slave.terminate()

    def reset(self) -> None:
        """fmi2Reset after fmi2Terminate, and a new log: the instance as instantiated (pythonfmu
        makes a new object of the FMU's Python class). FMICallException if the FMU refuses."""
        self.slave.reset()
        self.log.clear()

    def free(self) -> None:
        """fmi2Terminate (an instance in error may refuse it) and fmi2FreeInstance."""
        if self.slave is None:
            return
        self.terminate()
        self.slave.freeInstance()
        self.slave = None
