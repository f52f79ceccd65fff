"""FMI plumbing shared by the project's FMU wrappers, written once.

`build_fmus.py` copies this module's source into every FMU's generated interface module (a name
unique to that FMU, so two FMUs of different versions never share it in one interpreter), after
the FMU's part of the contract, `VARIABLES`. A wrapper subclasses `InterfaceSlave` and provides
`start()` (build the model from the parameters), `advance(time, step)` and the model's state.

Behaviour it gives every FMU (DESIGN.md, "Behaviour at the edges"): inputs and parameters are kept
as set; a fixed parameter set after initialization is ignored with an error in the log; a model
that cannot start is logged as an error and every step is refused (fmi2Discard), because
pythonfmu turns an exception during initialization into fmi2Fatal and ignores return values; an
expected model error during a step is logged with the model's message and refuses the step.
"""

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean}


class InterfaceSlave(Fmi2Slave):
    """An Fmi2Slave whose variables come from the contract (`variables`, a list of dicts)."""

    variables: list = []
    expected_errors: tuple = ()  # exceptions of the model that refuse a step or a start

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.values = {v["name"]: v["start"] for v in self.variables if v["causality"] in ("input", "parameter")}
        self.outputs: dict = {}  # outputs and calculated parameters, kept current by the wrapper
        self.inputs_set: set = set()
        self.initialized = False
        self.stale = False  # a parameter changed since the model was built
        self.failure = ""  # why the model could not start; every step is then refused
        self.start()
        for v in self.variables:
            self._register(v)
        # Fast paths for Real traffic (pythonfmu's get_real/set_real call a Python getter or
        # setter per variable): per value reference, where its value lives.
        self._reals = [
            (var.causality == Fmi2Causality.output or var.causality == Fmi2Causality.calculatedParameter, var.name)
            if isinstance(var, Real)
            else None
            for var in self.vars.values()
        ]
        self._inputs = {v["name"] for v in self.variables if v["causality"] == "input"}
        outputs = [var for var in self.vars.values() if var.causality == Fmi2Causality.output]
        self._integer_outputs = {var.value_reference: var.name for var in outputs if isinstance(var, Integer)}
        self._boolean_outputs = {var.value_reference: var.name for var in outputs if isinstance(var, Boolean)}

    def _register(self, v: dict) -> None:
        name = v["name"]
        if v["causality"] in ("input", "parameter"):

            def getter():
                return self.values[name]

            def setter(value):
                self._set(v, value)
        else:

            def getter():
                if self.stale:
                    self._restart()
                return self.outputs[name]

            setter = None
        self.register_variable(
            _TYPES[v["type"]](
                name,
                causality=Fmi2Causality[v["causality"]],
                variability=Fmi2Variability[v["variability"]],
                initial=Fmi2Initial[v["initial"]] if v["initial"] else None,
                description=v["description"],
                getter=getter,
                setter=setter,
            )
        )

    def get_real(self, vrs):
        if self.stale:
            self._restart()
        reals, outputs, values = self._reals, self.outputs, self.values
        result = []
        for vr in vrs:
            entry = reals[vr]
            if entry is None:
                raise TypeError(f"Variable with valueReference={vr} is not of type Real!")
            result.append(float(outputs[entry[1]] if entry[0] else values[entry[1]]))
        return result

    def get_integer(self, vrs):
        names = self._integer_outputs
        if not all(vr in names for vr in vrs):
            return super().get_integer(vrs)  # parameters, or the generic path's error
        outputs = self.outputs
        return [int(outputs[names[vr]]) for vr in vrs]

    def get_boolean(self, vrs):
        names = self._boolean_outputs
        if not all(vr in names for vr in vrs):
            return super().get_boolean(vrs)
        outputs = self.outputs
        return [bool(outputs[names[vr]]) for vr in vrs]

    def set_real(self, vrs, values):
        reals, inputs = self._reals, self._inputs
        for vr, value in zip(vrs, values):
            entry = reals[vr]
            if entry is None or entry[0]:
                super().set_real([vr], [value])  # the generic path says what is wrong
            elif entry[1] in inputs:
                self.values[entry[1]] = value
                self.inputs_set.add(entry[1])
            else:
                self._set(next(v for v in self.variables if v["name"] == entry[1]), value)

    def _set(self, v: dict, value) -> None:
        name = v["name"]
        if v["causality"] == "parameter" and self.initialized:
            self.log(
                f"{name} is a fixed parameter: the value {value} set after initialization is ignored", Fmi2Status.error
            )
            return
        self.values[name] = value
        if v["causality"] == "input":
            self.inputs_set.add(name)
        else:
            self.stale = True

    def _restart(self) -> None:
        """Rebuild the model from the current values (outputs then match the parameters, also
        when a master reads them during initialization mode)."""
        self.stale = False
        try:
            self.start()
            self.failure = ""
        except self.expected_errors as error:
            self.failure = f"initialization failed: {error}"

    def exit_initialization_mode(self):
        self._restart()
        if self.failure:
            self.log(self.failure, Fmi2Status.error)
        self.initialized = True

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self.failure:
            self.log(f"t = {current_time:.6g} s: step refused, {self.failure}", Fmi2Status.discard)
            return False
        try:
            notes = self.advance(current_time, step_size)
        except self.expected_errors as error:
            self.log(f"t = {current_time:.6g} s: {error}", Fmi2Status.discard)
            return False
        for note in notes:
            self.log(f"t = {current_time:.6g} s: {note}", Fmi2Status.warning)
        return True

    def _get_fmu_state(self) -> dict:
        return {
            "values": dict(self.values),
            "inputs_set": sorted(self.inputs_set),
            "initialized": self.initialized,
            "failure": self.failure,
            "model": self.model_state(),
        }

    def _set_fmu_state(self, state: dict) -> None:
        parameters = [v["name"] for v in self.variables if v["causality"] == "parameter"]
        restart = any(state["values"][n] != self.values[n] for n in parameters)
        self.values = dict(state["values"])
        self.inputs_set = set(state["inputs_set"])
        self.initialized, self.failure = state["initialized"], state["failure"]
        if restart:
            self.start()
        self.restore_model_state(state["model"])

    # What a wrapper provides
    def start(self) -> None:
        """Build the model from `self.values` and fill `self.outputs`; may raise expected_errors."""
        raise NotImplementedError

    def advance(self, current_time: float, step_size: float) -> list:
        """Advance the model by one step from the inputs in `self.values`; return log notes."""
        raise NotImplementedError

    def model_state(self):
        raise NotImplementedError

    def restore_model_state(self, state) -> None:
        raise NotImplementedError
