"""The runner's in-process engine: a pythonfmu FMU's own Python object stepped in this process, the
FMI calls of `fmu_instance.FmuInstance` made as the Python calls that pythonfmu 0.7.0's binary makes
for them, without the binary (no fmpy ctypes call, no C++ bridge, no Python list of the value
references built per call).

What the binary does, and so what this does (pythonfmu 0.7.0, `PySlaveInstance.cpp`, `fmi2.cpp`):
fmi2Instantiate puts the FMU's resources folder at the front of `sys.path`, imports the module named
in `resources/slavemodule.txt`, runs its source once more into a fresh namespace and takes, from the
module, the class found there deepest below `Fmi2Slave`; it calls the class with `instance_name`,
`resources` (the resource URI less `file://`, `%20` a space), `logger` and `visible`, and keeps the
object's log queue (`_get_log_queue()`). Every other call converts its arguments as ctypes and the
C API convert them (a double is the same float; an fmi2Integer an int32, an fmi2Boolean an int),
calls the method of the same name, converts what it returns (`PyFloat_AsDouble`, `PyLong_AsLong`
to int32, `PyObject_IsTrue`) and then hands every queued message to the host's logger. fmi2DoStep
is fmi2Discard when `do_step` returns false. fmi2Reset makes a new object of the class. Messages
go through fmpy's logger proxy, which formats them as a printf format into 2048 bytes; the runner's
logger keeps "[STATUS] text".

What it does not reproduce, it refuses: an exception out of the FMU's Python code (fmi2Fatal with
the exception's repr through the binary), a message with a `%` (the proxy would format it), a value
an FMI type cannot hold. Then `Fallback` is raised and `Runner.run` flies the run again through FMI,
so a run through this engine is always the FMI run, bit for bit (`tests/campaign/test_in_process.py`
compares every value, the log and the error over cases of both laws, hostile flights and failures).
Only FMUs whose binary is pythonfmu 0.7.0's own export library (byte for byte the installed one)
are run this way; any other FMU of a package is run through FMI as always.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import importlib
import importlib.metadata
import sys
from operator import index, truth
from pathlib import Path

import numpy as np
from fmpy import platform as fmi_platform
from fmpy import sharedLibraryExtension
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Boolean, fmi2Discard, fmi2Integer, fmi2Real

from .fmu_instance import FmuInstance, log_entry

ENGINES = ("fmi", "python")  # through fmpy and each FMU's binary; in process (this module)
PYTHONFMU_VERSION = "0.7.0"  # the binary whose calls this module makes
_INT32 = (-(2**31), 2**31 - 1)  # an fmi2Integer's range
_MESSAGE_BYTES = 2048  # fmpy's logger proxy formats a message into a buffer of this size


class Fallback(Exception):
    """A run the in-process engine cannot make bit for bit as the FMI run: fly it through FMI."""


@functools.cache
def _export_library_digest() -> str | None:
    """SHA-256 of the installed pythonfmu distribution's export library for this platform (None if
    that distribution is not version 0.7.0). Read from the distribution's files, not through
    `import pythonfmu`: an FMU's resources carry a copy of pythonfmu's Python package, which an FMU
    loaded before puts first on `sys.path`."""
    try:
        distribution = importlib.metadata.distribution("pythonfmu")
    except importlib.metadata.PackageNotFoundError:
        return None
    if distribution.version != PYTHONFMU_VERSION:
        return None
    folder = f"pythonfmu/resources/binaries/{fmi_platform}/"
    found = [
        f for f in distribution.files or [] if str(f).startswith(folder) and str(f).endswith(sharedLibraryExtension)
    ]
    if len(found) != 1:
        return None
    return hashlib.sha256(Path(distribution.locate_file(found[0])).read_bytes()).hexdigest()


def runs_in_process(folder: Path, md) -> bool:
    """Whether the FMU extracted in `folder` (model description `md`) is a pythonfmu 0.7.0 FMU
    whose binary is the installed pythonfmu's own: the FMUs this engine runs."""
    binary = folder / "binaries" / fmi_platform / f"{md.coSimulation.modelIdentifier}{sharedLibraryExtension}"
    digest = _export_library_digest()
    if digest is None or not binary.is_file() or not (folder / "resources" / "slavemodule.txt").is_file():
        return False
    return hashlib.sha256(binary.read_bytes()).hexdigest() == digest


def _slave_class(resources: str):
    """The FMU's class, found as pythonfmu 0.7.0's fmi2Instantiate finds it."""
    sys.path.insert(0, resources)
    with open(f"{resources}/slavemodule.txt") as file:
        module_name = file.readline().rstrip("\n")
    module = importlib.import_module(module_name)
    with open(f"{resources}/{module_name}.py") as file:
        source = file.read()
    found: dict = {}
    exec(compile(source, module_name, "exec"), module.__dict__, found)  # noqa: S102 (what the binary does)
    deepest, chain = "", 0
    for key, value in found.items():
        if isinstance(value, type):
            for depth, base in enumerate(value.__mro__):
                if depth > chain and base.__name__ == "Fmi2Slave":
                    deepest, chain = key, depth
    return getattr(module, deepest)


class PythonSlave:
    """The calls of fmpy's FMU2Slave that the runner makes, made on the FMU's Python object as
    pythonfmu 0.7.0's binary makes them; the messages go to `log` as "[STATUS] text".

    Parameters
    ----------
    folder : Path
        The extracted FMU.
    name : str
        The instance's name.
    log : list of str
        The instance's log.
    """

    def __init__(self, folder: Path, name: str, log: list[str]):
        uri = Path(folder, "resources").as_uri()  # what fmpy passes to fmi2Instantiate
        self.resources = uri.replace("%20", " ").replace("file://", "", 1)  # what the binary makes of it
        self.name, self.log, self.queue = name, log, None
        self.cls = self._call(_slave_class, self.resources)
        self.reset()

    def reset(self) -> None:
        """fmi2Reset (and the end of fmi2Instantiate): a new object of the FMU's class."""
        self.queue = None  # the new object's messages are passed on at the next call, as the binary does
        self.obj = self._call(self.cls, instance_name=self.name, resources=self.resources, logger=0, visible=0)
        queue = self._call(self.obj._get_log_queue)
        self.queue = queue

    def _call(self, function, *args, **kwargs):
        """`function(*args, **kwargs)`, then the queued messages into the log; Fallback for an exception."""
        try:
            result = function(*args, **kwargs)
        except Exception as error:  # fmi2Fatal through the binary, with a message this does not make
            raise Fallback(f"{self.name}: {type(error).__name__}: {error}") from error
        if self.queue:
            self.drain()
        return result

    def drain(self) -> None:
        """Hand the queued messages to the log as the binary and fmpy's logger proxy do."""
        queue = self.queue
        size = len(queue)
        for message in queue[:size]:
            text = message.msg
            if not isinstance(text, str) or "%" in text:
                raise Fallback(f"{self.name}: a message the logger proxy would format: {text!r}")
            try:
                data = text.encode("utf-8")
                status = int(message.status)
            except (UnicodeEncodeError, TypeError, ValueError) as error:
                raise Fallback(f"{self.name}: a message the binary cannot pass on ({error})") from error
            self.log.append(log_entry(status, data.split(b"\0", 1)[0][: _MESSAGE_BYTES - 1]))
        del queue[:size]

    # fmpy's FMU2Slave calls, with its conversions of the arguments
    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):  # noqa: N802, N803 (fmpy's names)
        """fmi2SetupExperiment (the times as doubles)."""
        as_double = fmi2Real
        stop = None if stopTime is None else as_double(stopTime).value
        tol = None if tolerance is None else as_double(tolerance).value
        self._call(self.obj.setup_experiment, as_double(startTime).value, stop, tol)

    def enterInitializationMode(self):  # noqa: N802
        """fmi2EnterInitializationMode."""
        self._call(self.obj.enter_initialization_mode)

    def exitInitializationMode(self):  # noqa: N802
        """fmi2ExitInitializationMode."""
        self._call(self.obj.exit_initialization_mode)

    def terminate(self):
        """fmi2Terminate."""
        self._call(self.obj.terminate)

    def freeInstance(self):  # noqa: N802
        """fmi2FreeInstance: the object dropped."""
        self.obj = self.queue = None

    def setReal(self, vr, value):  # noqa: N802
        """fmi2SetReal: the values as doubles."""
        self._call(self.obj.set_real, list(vr), list((fmi2Real * len(vr))(*value)))

    def setInteger(self, vr, value):  # noqa: N802
        """fmi2SetInteger: the values as fmi2Integers (int32)."""
        self._call(self.obj.set_integer, list(vr), list((fmi2Integer * len(vr))(*value)))

    def setBoolean(self, vr, value):  # noqa: N802
        """fmi2SetBoolean: the values as fmi2Booleans, then Python bools (PyBool_FromLong)."""
        self._call(self.obj.set_boolean, list(vr), [bool(x) for x in (fmi2Boolean * len(vr))(*value)])

    def setString(self, vr, value):  # noqa: N802
        """fmi2SetString: the texts as C strings (up to a NUL), decoded as UTF-8."""
        texts = [None if s is None else ctypes.c_char_p(s.encode("utf-8")).value.decode("utf-8") for s in value]
        self._call(self.obj.set_string, list(vr), texts)


def _guarded(name: str, call):
    """`call` with any exception but Fallback raised as Fallback (naming the instance `name`)."""

    def guarded() -> None:
        try:
            call()
        except Fallback:
            raise
        except Exception as error:
            raise Fallback(f"{name}: {type(error).__name__}: {error}") from error

    guarded.__doc__ = call.__doc__
    return guarded


class _NotInProcess(Exception):
    """The FMU is not one this engine runs (`runs_in_process`)."""


def in_process_instance(name: str, fmu_path: Path, label: str, folder: Path, extracted: bool = False) -> FmuInstance:
    """The FMU as an InProcessInstance if it is one this engine runs, else an FmuInstance (FMI);
    the parameters are FmuInstance's."""
    try:
        return InProcessInstance(name, fmu_path, label, folder, extracted)
    except _NotInProcess:
        return FmuInstance(name, fmu_path, label, folder, extracted=True)


class InProcessInstance(FmuInstance):
    """An FmuInstance (same variables, log, calls of a step) whose FMU is its Python object in this
    process (`PythonSlave`); raises Fallback where it cannot make the FMI run's calls exactly."""

    def _instantiate(self, folder: Path, label: str) -> PythonSlave:
        if not runs_in_process(folder, self.md):
            raise _NotInProcess(label)
        return PythonSlave(folder, self.name, self.log)

    def prepare(self, latest: np.ndarray, offset: int, inputs: list, sources: list[int]) -> None:
        """The calls of a step, as `FmuInstance.prepare` makes them through FMI (its docstring says
        what they read and write), on the current Python object (made anew by a reset)."""
        slave = self.slave
        obj, drain = slave.obj, slave.drain
        queue = slave.queue
        get_real, get_int, get_bool = obj.get_real, obj.get_integer, obj.get_boolean
        set_real, do_step = obj.set_real, obj.do_step
        n, ni, nb = len(self.reals), len(self.integers), len(self.booleans)
        out_vr = [v.valueReference for v in self.reals]
        int_vr = [v.valueReference for v in self.integers]
        bool_vr = [v.valueReference for v in self.booleans]
        real_view = latest[offset : offset + n]
        int_slots = range(offset + n, offset + n + ni)
        bool_slots = range(offset + n + ni, offset + n + ni + nb)
        low, high = _INT32
        self._bool_view = latest[offset + n + ni : offset + n + ni + nb]
        self.inputs = list(inputs)
        n_in = len(inputs)
        in_vr = [v.valueReference for v in inputs]
        source_index = np.array(sources, dtype=np.intp)
        name = self.name

        def got(values, count: int, call: str):
            """`values` from the FMU's `call` (fmi2GetReal, ...), after its messages; Fallback if
            they are not `count` (the binary would read past the list)."""
            if queue:
                drain()
            if len(values) != count:
                raise Fallback(f"{name}: {call} gave {len(values)} values for {count}")
            return values

        # The calls themselves, unguarded (any exception: Fallback, by `guarded` or in exchange_step,
        # which makes a step's calls in one function: a call per layer costs as much as the work)
        def read() -> None:
            """Read every output into its place in the shared row of latest values."""
            reals = get_real(out_vr)
            if queue:
                drain()
            if len(reals) != n:
                raise Fallback(f"{name}: fmi2GetReal gave {len(reals)} values for {n}")
            real_view[...] = reals
            if ni:
                for k, value in zip(int_slots, got(get_int(int_vr), ni, "fmi2GetInteger")):  # one by one
                    value = index(value)  # PyLong_AsLong: an integer, never a float
                    if not low <= value <= high:
                        raise Fallback(f"{name}: fmi2GetInteger: {value} is beyond an fmi2Integer")
                    latest[k] = value
            if nb:
                for k, value in zip(bool_slots, got(get_bool(bool_vr), nb, "fmi2GetBoolean")):
                    latest[k] = truth(value)  # PyObject_IsTrue: fmi2True 1, fmi2False 0

        def write() -> None:
            """Set the connected inputs from the shared row of latest values."""
            if n_in:
                set_real(in_vr, latest[source_index].tolist())
                if queue:
                    drain()

        def exchange_step(t: float, step: float) -> None:
            """Set the inputs, fmi2DoStep from `t` [s] over `step` [s], read the outputs."""
            try:
                if n_in:
                    set_real(in_vr, latest[source_index].tolist())
                    if queue:
                        drain()
                taken = do_step(t, step)
                if queue:
                    drain()
                if taken:  # PyObject_IsTrue
                    read()
                    return
            except Fallback:
                raise
            except Exception as error:
                raise Fallback(f"{name}: {type(error).__name__}: {error}") from error
            raise FMICallException(function="fmi2DoStep", status=fmi2Discard)

        read_outputs, write_inputs = _guarded(name, read), _guarded(name, write)
        self.read_outputs, self.write_inputs, self.exchange_step = read_outputs, write_inputs, exchange_step

    def terminate(self) -> None:
        """fmi2Terminate (an FMU whose terminate fails is made anew at the next reset all the same)."""
        if self.slave is not None and self.slave.obj is not None:
            try:
                self.slave.terminate()
            except Fallback:
                self.slave.obj = None

    def reset(self) -> None:
        """A new object of the FMU's class and a new log (fmi2Reset in pythonfmu)."""
        self.log.clear()
        self.slave.reset()
