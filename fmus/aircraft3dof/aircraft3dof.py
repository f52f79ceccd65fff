"""FMI 2.0 co-simulation wrapper of the Citation II plant. Thin: the physics is in citation_plant.

The variables are registered from `aircraft3dof_interface`, the module `build_fmus.py` generates
from the project's interface contract. The plant trims itself from its parameters when
initialization ends; inputs the master has not set hold the trim commands.
"""

from dataclasses import replace

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

from aircraft3dof_interface import VARIABLES
from citation_plant import CITATION_II, Aircraft, PlantError, TrimError

_TYPES = {"Real": Real, "Boolean": Boolean}
_DATA_FIELDS = set(CITATION_II.__dataclass_fields__)


class Aircraft3DoF(Fmi2Slave):
    """Nonlinear 3-DoF longitudinal Cessna Citation II with actuators and fuel burn."""

    author = "TECS co-simulation project"
    description = "Cessna Citation II nonlinear 3-DoF longitudinal plant, trimmed at initialization"
    version = "0.1.0"
    license = "MIT"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._parameters = {v["name"]: v["start"] for v in VARIABLES if v["causality"] == "parameter"}
        self._inputs_set: set[str] = set()
        self._failure = ""  # why initialization failed; every step is then refused
        self._initialized = False
        self._start_plant()
        for v in VARIABLES:
            self._register(v)

    def _register(self, v: dict) -> None:
        name, causality = v["name"], v["causality"]
        if causality == "input":
            getter, setter = (lambda: self._inputs[name]), (lambda value: self._set_input(name, value))
        elif causality == "parameter":
            getter, setter = (lambda: self._parameters[name]), (lambda value: self._set_parameter(name, value))
        elif causality == "calculatedParameter":
            getter, setter = (lambda: self._calculated[name]), None
        else:
            getter, setter = (lambda: self._outputs[name]), None
        self.register_variable(
            _TYPES[v["type"]](
                name,
                causality=Fmi2Causality[causality],
                variability=Fmi2Variability[v["variability"]],
                initial=Fmi2Initial[v["initial"]] if v["initial"] else None,
                description=v["description"],
                getter=getter,
                setter=setter,
            )
        )

    def _set_parameter(self, name: str, value) -> None:
        if self._initialized:
            self.log(
                f"{name} is a fixed parameter: the value {value} set after initialization is ignored", Fmi2Status.error
            )
            return
        self._parameters[name] = value

    def _set_input(self, name: str, value: float) -> None:
        self._inputs[name] = value
        self._inputs_set.add(name)

    def _start_plant(self) -> None:
        """Trim the plant from the parameters; inputs not set by the master take the trim."""
        p = self._parameters
        data = replace(CITATION_II, **{k: float(x) for k, x in p.items() if k in _DATA_FIELDS})
        self._aircraft = Aircraft(
            altitude=p["initial_altitude"],
            true_airspeed=p["initial_airspeed"],
            mass=p["initial_mass"],
            fuel_burn=bool(p["fuel_burn"]),
            flight_path_angle=p["initial_flight_path_angle"],
            data=data,
        )
        trim = self._aircraft.trim_point
        self._calculated = {
            "trim_elevator": trim.elevator,
            "trim_throttle": trim.throttle,
            "trim_angle_of_attack": trim.angle_of_attack,
        }
        trim_inputs = {"elevator_command": trim.elevator, "throttle_command": trim.throttle}
        old = getattr(self, "_inputs", {})
        self._inputs = {k: (old[k] if k in self._inputs_set else x) for k, x in trim_inputs.items()}
        self._outputs = self._aircraft.outputs()

    def exit_initialization_mode(self):
        # pythonfmu turns an exception here into fmi2Fatal and ignores return values, so a failed
        # trim is logged as an error and every later step is refused (fmi2Discard).
        try:
            self._start_plant()
            self._failure = ""
        except (PlantError, TrimError) as error:
            self._failure = f"initialization failed: {error}"
            self.log(self._failure, Fmi2Status.error)
        self._initialized = True

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self._failure:
            self.log(f"t = {current_time:.6g} s: step refused, {self._failure}", Fmi2Status.discard)
            return False
        try:
            notes = self._aircraft.step(step_size, self._inputs["elevator_command"], self._inputs["throttle_command"])
        except PlantError as error:
            self.log(f"t = {current_time:.6g} s: {error}", Fmi2Status.discard)
            return False
        for note in notes:
            self.log(f"t = {current_time:.6g} s: {note}", Fmi2Status.warning)
        self._outputs = self._aircraft.outputs()
        return True

    def _get_fmu_state(self) -> dict:
        return {
            "inputs": dict(self._inputs),
            "inputs_set": sorted(self._inputs_set),
            "parameters": dict(self._parameters),
            "plant": self._aircraft.get_state(),
        }

    def _set_fmu_state(self, state: dict) -> None:
        self._inputs_set = set(state["inputs_set"])
        if state["parameters"] != self._parameters:
            self._parameters = dict(state["parameters"])
            self._start_plant()
        self._inputs = dict(state["inputs"])
        self._aircraft.set_state(state["plant"])
        self._outputs = self._aircraft.outputs()
