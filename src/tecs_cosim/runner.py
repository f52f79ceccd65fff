"""Co-simulation of an SSP package on fmpy's FMI layer.

What it adds to fmpy's own `simulate_ssp` (which steps every FMU on the previous values, starts
every connection at 0.0 and ignores parameter bindings and units):

- the SSD is read with fmpy's parser and validated against the SSP 1.0 schema;
- every connection must join connectors of equal units, and each connector's unit must be the
  unit of the FMU variable behind it; otherwise the run is refused, naming the connection;
- the SSV parameter sets bound in the SSD (on the system, names "component.variable", or on a
  component, names relative to it, with the binding's prefix removed) are applied, then any
  overrides; every other variable keeps its start value;
- initialization: all FMUs enter initialization mode, their parameters are set, the connections
  are exchanged in the stepping order as many times as there are components (so values
  propagate through chains), then each exits initialization mode in that order;
- stepping in a fixed order, the order of the components in the SSD: before a component steps,
  its inputs are set from the latest outputs (Gauss-Seidel: a component stepped later sees the
  outputs its predecessors computed for the same step);
- FMI traffic is batched: one setReal and one getReal call per FMU and step for Real variables,
  on preallocated arrays.

An FMU error stops the run: the result keeps every step completed so far, is marked incomplete,
and carries the FMU's own log messages.
"""

from __future__ import annotations

import contextlib
import math
import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Boolean,
    fmi2Integer,
    fmi2Real,
    fmi2True,
    fmi2ValueReference,
    fmi2Warning,
)
from fmpy.ssp.ssd import ns as SSP_NS
from fmpy.ssp.ssd import read_ssd

from .single_fmu import logging_callbacks


class RunError(Exception):
    """A run that cannot start or could not finish; the message says why."""


@dataclass
class Connector:
    component: str
    name: str
    kind: str
    unit: str | None


@dataclass
class Result:
    """Time series of every output of every component, one row per communication point."""

    names: list[str]  # "time", then "<component>.<variable>"
    values: np.ndarray
    complete: bool = True
    error: str = ""
    log: list[str] = field(default_factory=list)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]


def _ssd_connectors(ssp: Path) -> dict[tuple[str, str], Connector]:
    """Connectors of the system's components with their declared units (fmpy's parser drops them)."""
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    found = {}
    system = root.find("ssd:System", SSP_NS)
    for component in system.findall("ssd:Elements/ssd:Component", SSP_NS):
        for c in component.findall("ssd:Connectors/ssd:Connector", SSP_NS):
            typed = next(iter(c), None)
            unit = typed.get("unit") if typed is not None else None
            key = (component.get("name"), c.get("name"))
            found[key] = Connector(key[0], key[1], c.get("kind"), unit)
    return found


def _parameter_values(ssd) -> dict[tuple[str, str], str]:
    """(component, variable) -> value text, from the bindings on the system and on components."""
    values: dict[tuple[str, str], str] = {}
    components = {c.name for c in ssd.system.elements}

    def take(parameter_sets, prefix: str, component: str | None):
        for parameter_set in parameter_sets:
            for p in parameter_set.parameters:
                name = p.name[len(prefix) :] if prefix and p.name.startswith(prefix) else p.name
                if component is None:
                    owner, _, variable = name.partition(".")
                    if owner not in components or not variable:
                        raise RunError(f"parameter {p.name!r} names no component of the system")
                    values[(owner, variable)] = p.value
                else:
                    values[(component, name)] = p.value

    for binding in ssd.system.parameterBindings:
        take(binding.parameterValues, binding.prefix or "", None)
    for element in ssd.system.elements:
        for binding in element.parameterBindings:
            take(binding.parameterValues, binding.prefix or "", element.name)
    return values


class _Component:
    """One FMU instance with its variables by name and the batched FMI calls of a step.

    Per step and FMU: one fmi2SetReal of all its connected inputs, fmi2DoStep, one fmi2GetReal of
    its Real outputs (and one fmi2GetInteger / fmi2GetBoolean if it has such outputs). The calls go
    to fmpy's loaded library with preallocated ctypes arrays; a status above fmi2Warning raises
    fmpy's FMICallException as fmpy itself does.
    """

    def __init__(self, name: str, fmu_path: Path, unzip_root: Path):
        self.name = name
        self.md = read_model_description(str(fmu_path))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.log: list[str] = []
        self._callbacks = logging_callbacks(self.log)
        folder = unzip_root / name
        with zipfile.ZipFile(fmu_path) as z:
            z.extractall(folder)
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=str(folder),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(loggingOn=True, callbacks=self._callbacks)
        outputs = [v for v in self.md.modelVariables if v.causality == "output"]
        self.reals = [v for v in outputs if v.type == "Real"]
        self.integers = [v for v in outputs if v.type in ("Integer", "Enumeration")]
        self.booleans = [v for v in outputs if v.type == "Boolean"]
        self.output_names = [v.name for v in (*self.reals, *self.integers, *self.booleans)]
        self.inputs: list = []  # (input variable, source component, source variable)

    def set_value(self, name: str, value) -> None:
        v = self.variables.get(name)
        if v is None:
            raise RunError(f"{self.name} has no variable {name!r}")
        if v.type == "Real":
            self.slave.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            self.slave.setInteger([v.valueReference], [int(float(value))])
        elif v.type == "Boolean":
            text = str(value).strip().lower()
            self.slave.setBoolean([v.valueReference], [text in ("true", "1", "1.0")])
        else:
            raise RunError(f"{self.name}.{name}: type {v.type} is not supported")

    def prepare(self, latest: np.ndarray, offset: int, sources: list[int]) -> None:
        """Allocate the batched calls' arrays. The Real outputs are read straight into `latest`
        (all components' outputs side by side) at `offset`; `sources` are the indices in `latest`
        of the outputs wired to this component's inputs."""
        dll, self._c = self.slave.dll, self.slave.component
        self._get_real, self._get_int, self._get_bool = dll.fmi2GetReal, dll.fmi2GetInteger, dll.fmi2GetBoolean
        self._set_real, self._do_step = dll.fmi2SetReal, dll.fmi2DoStep
        n, ni, nb = len(self.reals), len(self.integers), len(self.booleans)
        self._n = n
        self._out_vr = (fmi2ValueReference * n)(*[v.valueReference for v in self.reals])
        self._out = (fmi2Real * n).from_buffer(latest, offset * latest.itemsize)
        self._int_vr = (fmi2ValueReference * ni)(*[v.valueReference for v in self.integers])
        self._int = (fmi2Integer * ni)()
        self._int_np = np.frombuffer(self._int, dtype=np.int32)
        self._int_view = latest[offset + n : offset + n + ni]
        self._bool_vr = (fmi2ValueReference * nb)(*[v.valueReference for v in self.booleans])
        self._bool = (fmi2Boolean * nb)()  # recorded as the FMU gives them: fmi2True is 1, fmi2False 0
        self._bool_np = np.frombuffer(self._bool, dtype=np.int32)
        self._bool_view = latest[offset + n + ni : offset + n + ni + nb]
        self._in_vr = (fmi2ValueReference * len(self.inputs))(*[v.valueReference for v, _, _ in self.inputs])
        self._in = (fmi2Real * len(self.inputs))()
        self._in_view = np.frombuffer(self._in, dtype=np.float64)
        self._sources = np.array(sources, dtype=np.intp)
        self._latest = latest

    def _check(self, function: str, status: int) -> None:
        if status > fmi2Warning:
            raise FMICallException(function=function, status=status)

    def read_outputs(self) -> None:
        """Read every output into the shared row of latest values."""
        self._check("fmi2GetReal", self._get_real(self._c, self._out_vr, self._n, self._out))
        if self.integers:
            self._check("fmi2GetInteger", self._get_int(self._c, self._int_vr, len(self._int), self._int))
            self._int_view[:] = self._int_np
        if self.booleans:
            self._check("fmi2GetBoolean", self._get_bool(self._c, self._bool_vr, len(self._bool), self._bool))
            self._bool_view[:] = self._bool_np

    def write_inputs(self) -> None:
        if len(self._sources):
            np.take(self._latest, self._sources, out=self._in_view)
            self._check("fmi2SetReal", self._set_real(self._c, self._in_vr, len(self._in), self._in))

    def do_step(self, t: float, step: float) -> None:
        self._check("fmi2DoStep", self._do_step(self._c, t, step, fmi2True))


class Runner:
    """Load an SSP package, check it, and co-simulate it.

    Parameters
    ----------
    ssp : Path
        The .ssp archive.
    overrides : dict
        "component.variable" -> value, applied after the SSD's parameter bindings.
    """

    def __init__(self, ssp: Path, overrides: dict[str, float | bool] | None = None):
        self.ssp = Path(ssp)
        if not self.ssp.is_file():
            raise RunError(f"{self.ssp}: no such file")
        try:
            self.ssd = read_ssd(str(self.ssp))
        except zipfile.BadZipFile as error:
            raise RunError(f"{self.ssp}: not an SSP archive ({error})") from error
        except KeyError as error:
            raise RunError(f"{self.ssp}: no SystemStructure.ssd in the archive") from error
        except Exception as error:  # lxml schema and syntax errors
            raise RunError(f"{self.ssp}: {error}") from error
        self.overrides = dict(overrides or {})
        self.order = [c.name for c in self.ssd.system.elements]
        self.connectors = _ssd_connectors(self.ssp)
        self.parameters = _parameter_values(self.ssd)
        for key, value in self.overrides.items():
            component, _, variable = key.partition(".")
            if component not in self.order or not variable:
                raise RunError(f"--set {key}: no component {component!r} (components: {', '.join(self.order)})")
            self.parameters[(component, variable)] = value
        self.connections = [
            ((c.startElement, c.startConnector), (c.endElement, c.endConnector)) for c in self.ssd.system.connections
        ]

    def _check(self, components: dict[str, _Component]) -> None:
        for (sc, sv), (ec, ev) in self.connections:
            for comp, var in ((sc, sv), (ec, ev)):
                if (comp, var) not in self.connectors:
                    raise RunError(f"connection {sc}.{sv} -> {ec}.{ev}: {comp}.{var} is not a connector of the SSD")
                if var not in components[comp].variables:
                    raise RunError(f"connection {sc}.{sv} -> {ec}.{ev}: {comp} has no variable {var!r}")
            start, end = self.connectors[(sc, sv)], self.connectors[(ec, ev)]
            if start.unit != end.unit:
                raise RunError(
                    f"connection {sc}.{sv} -> {ec}.{ev} joins unequal units: {start.unit!r} and {end.unit!r}"
                )
            for connector in (start, end):
                fmu_unit = components[connector.component].variables[connector.name].unit
                if connector.unit is not None and fmu_unit is not None and connector.unit != fmu_unit:
                    raise RunError(
                        f"connection {sc}.{sv} -> {ec}.{ev}: connector {connector.component}.{connector.name} "
                        f"declares {connector.unit!r} but the FMU's variable is in {fmu_unit!r}"
                    )
        for component, variable in self.parameters:
            if variable not in components[component].variables:
                raise RunError(f"parameter {component}.{variable}: {component} has no such variable")

    def run(self, stop_time: float, step: float = 0.02, progress=None) -> Result:
        """Co-simulate from 0 to `stop_time` [s] with a fixed communication step [s]."""
        if not (math.isfinite(step) and step > 0.0):
            raise RunError(f"communication step {step} s: it must be finite and positive")
        if not (math.isfinite(stop_time) and stop_time > 0.0):
            raise RunError(f"stop time {stop_time} s: it must be finite and positive")
        unzip_root = Path(tempfile.mkdtemp(prefix="tecs_ssp_"))
        components: dict[str, _Component] = {}
        try:
            with zipfile.ZipFile(self.ssp) as z:
                z.extractall(unzip_root / "_ssp")
            for element in self.ssd.system.elements:
                source = unzip_root / "_ssp" / element.source
                if not source.is_file():
                    raise RunError(f"component {element.name}: {element.source} is not in the archive")
                components[element.name] = _Component(element.name, source, unzip_root)
            self._check(components)
            try:
                return self._simulate(components, stop_time, step, progress)
            except FMICallException as error:  # the stepping loop catches its own: this is initialization
                messages = [f"{c.name}: {m}" for c in components.values() for m in c.log if not m.startswith("[OK]")]
                raise RunError(f"initialization failed: {error}" + "".join(f"\n{m}" for m in messages[-5:])) from error
        finally:
            for component in components.values():
                with contextlib.suppress(FMICallException):  # an instance in error may refuse
                    component.slave.terminate()
                component.slave.freeInstance()
            shutil.rmtree(unzip_root, ignore_errors=True)

    def _simulate(self, components, stop_time, step, progress) -> Result:
        for (sc, sv), (ec, ev) in self.connections:
            end = components[ec]
            end.inputs.append((end.variables[ev], sc, sv))
        ordered = [components[name] for name in self.order]
        offsets, total = {}, 0
        for c in ordered:
            offsets[c.name] = total
            total += len(c.output_names)
        index = {(c.name, n): offsets[c.name] + k for c in ordered for k, n in enumerate(c.output_names)}
        latest = np.zeros(total)
        for c in ordered:
            c.prepare(latest, offsets[c.name], [index[(src, var)] for _, src, var in c.inputs])
            c.slave.setupExperiment(startTime=0.0, stopTime=stop_time)
        for (component, variable), value in self.parameters.items():
            components[component].set_value(variable, value)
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

        names = ["time"] + [f"{c.name}.{n}" for c in ordered for n in c.output_names]
        n_steps = int(math.floor(stop_time / step + 1e-9))
        rows = np.empty((n_steps + 1, len(names)))
        rows[0, 0] = 0.0
        rows[0, 1:] = latest
        done = 0
        error = ""
        for i in range(n_steps):
            t = i * step
            try:
                for c in ordered:
                    c.write_inputs()
                    c.do_step(t, step)
                    c.read_outputs()
            except FMICallException as failure:
                messages = [m for comp in ordered for m in comp.log if not m.startswith("[OK]")]
                detail = "\n".join(messages[-5:])
                error = f"t = {t:g} s: {c.name} stopped the run ({failure})" + (f"\n{detail}" if detail else "")
                break
            row = rows[i + 1]
            row[0] = (i + 1) * step
            row[1:] = latest
            done = i + 1
            if progress is not None:
                progress(done, n_steps)
        log = [f"{c.name}: {m}" for c in ordered for m in c.log]
        return Result(names, rows[: done + 1], complete=not error, error=error, log=log)
