"""The interface contract: every FMU variable with its causality, type, unit, description, valid range,
start value and initialization dependencies, in one place (SI units, radians).

The build generates each FMU's interface module and its `modelDescription.xml` (units, `min`/`max`,
`InitialUnknowns`) from it; the contract tests compare the built FMUs against it. What the ranges
and dependencies mean for a master: the README's "Using the FMUs in other tools" and "FMI
statuses at the edges".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from citation_plant.aircraft import (
    DEFAULT_AIRSPEED,
    DEFAULT_ALTITUDE,
    DEFAULT_MASS,
    ELEVATOR_COMMAND_RANGE,
    THROTTLE_COMMAND_RANGE,
    Aircraft,
)
from citation_plant.atmosphere import density_and_sound_speed
from citation_plant.data import CITATION_II
from jsbsim_plant import DEFAULT_AIRCRAFT as JSBSIM_DEFAULT_AIRCRAFT
from jsbsim_plant import DEFAULT_AIRSPEED as JSBSIM_DEFAULT_AIRSPEED
from jsbsim_plant import DEFAULT_ALTITUDE as JSBSIM_DEFAULT_ALTITUDE
from jsbsim_plant import DEFAULT_MASS as JSBSIM_DEFAULT_MASS
from jsbsim_plant import FLYABLE as JSBSIM_FLYABLE
from tecs_autopilot.fast_law import COMPENSATOR_PREFILTER, PAPER
from tecs_autopilot.signals import FAULT_BIT, Limits, Measurement, SensorLimits, TecsGains

# FMI unit name -> (declared type name, SI base-unit exponents)
UNITS: dict[str, tuple[str, dict[str, int]]] = {
    "1": ("Dimensionless", {}),
    "m": ("Length", {"m": 1}),
    "m2": ("Area", {"m": 2}),
    "m/s": ("Velocity", {"m": 1, "s": -1}),
    "m/s2": ("Acceleration", {"m": 1, "s": -2}),
    "rad": ("Angle", {"rad": 1}),
    "rad/s": ("AngularVelocity", {"rad": 1, "s": -1}),
    "kg": ("Mass", {"kg": 1}),
    "kg/s": ("MassFlowRate", {"kg": 1, "s": -1}),
    "kg.m2": ("MomentOfInertia", {"kg": 1, "m": 2}),
    "N": ("Force", {"kg": 1, "m": 1, "s": -2}),
    "1/s": ("Frequency", {"s": -1}),
    "s": ("Time", {"s": 1}),
    "rad/s2": ("AngularAcceleration", {"rad": 1, "s": -2}),
    "m/s3": ("Jerk", {"m": 1, "s": -3}),
}


@dataclass(frozen=True)
class Variable:
    """One FMU variable.

    `start` is the default of an input or parameter; None where the FMU computes it (an input
    whose default is the trim, an output, a calculated parameter).
    """

    name: str
    causality: str  # "input", "output", "parameter" or "calculatedParameter"
    unit: str  # a key of UNITS ("" for Boolean and Integer variables)
    description: str
    type: str = "Real"  # "Real", "Integer", "Boolean" or "String"
    start: float | bool | str | None = None
    valid: tuple[float, float] | None = None  # closed range of accepted values (inputs, parameters)
    # outputs, calculated parameters: the knowns they depend on at initialization; outputs: the inputs
    # they depend on without a step. None: not declared (the XML then says "depends on every known")
    depends_on: tuple[str, ...] | None = None
    feedthrough: tuple[str, ...] | None = None
    failed: bool | int | None = None  # Boolean, Integer outputs: the value after a failed start

    @property
    def variability(self) -> str:
        """FMI variability: "fixed" for a parameter, else "continuous" for a Real, "discrete" for the rest."""
        if self.causality in ("parameter", "calculatedParameter"):
            return "fixed"
        return "continuous" if self.type == "Real" else "discrete"

    @property
    def initial(self) -> str | None:
        """FMI `initial`: none for an input, `exact` for a parameter and for an output with a fixed
        start, `calculated` for what the FMU computes at initialization."""
        if self.causality == "input":
            return None
        if self.causality == "parameter" or (self.causality == "output" and self.start is not None):
            return "exact"
        return "calculated"

    def as_dict(self) -> dict:
        """Plain-data form, written into the FMU's generated interface module."""
        return {
            "name": self.name,
            "causality": self.causality,
            "variability": self.variability,
            "initial": self.initial,
            "type": self.type,
            "unit": self.unit,
            "description": self.description,
            "start": self.start,
            "valid": self.valid,
            "depends_on": None if self.depends_on is None else list(self.depends_on),
            "failed": self.failed,
        }


# Valid ranges shared by several variables. Finite numbers only (they are written into the FMUs'
# generated interface modules as Python literals).
HALF_TURN = (-math.pi / 2.0, math.pi / 2.0)  # [rad] any attitude, path or surface angle
ALTITUDE_RANGE = (-10000.0, 50000.0)  # [m] setpoints, floors, measurements (below 0: a floor lifted)
AIRSPEED_RANGE = (0.0, 400.0)  # [m/s] setpoints (0: an unused segment's default)
DURATION_RANGE = (0.0, 1.0e9)  # [s] ramps (about 30 years)
TIME_RANGE = (-1.0e9, 1.0e9)  # [s] segment starts (< 0: unused)
GAIN_RANGE = 10.0  # |gain| [SI] at most; the paper's largest is 0.65
DATA_SPREAD = 10.0  # aircraft data: within this factor of the Citation II's value


def _data_parameter(field: str, unit: str, description: str, valid: tuple[float, float] | None = None) -> Variable:
    """A parameter of the aircraft data; positive data are valid within DATA_SPREAD of the Citation's."""
    value = getattr(CITATION_II, field)
    if valid is None:
        valid = (value / DATA_SPREAD, value * DATA_SPREAD)
    return Variable(field, "parameter", unit, description, start=value, valid=valid)


# The plant's valid domain (its trim and envelope checks refuse anything beyond).
_PLANT_ALTITUDE = (0.0, CITATION_II.max_altitude)
_PLANT_AIRSPEED = (CITATION_II.min_airspeed, CITATION_II.max_mach * density_and_sound_speed(0.0)[1])
_PLANT_MASS = (CITATION_II.basic_empty_mass / DATA_SPREAD, CITATION_II.max_takeoff_mass * DATA_SPREAD)
# Both plants trim themselves at initialization onto this flight path angle.
_INITIAL_FLIGHT_PATH_ANGLE = Variable(
    "initial_flight_path_angle",
    "parameter",
    "rad",
    "Flight path angle of the trimmed start",
    start=0.0,
    valid=HALF_TURN,
)
_THRUST_LINE_ANGLE = (-math.pi / 4.0, math.pi / 4.0)  # [rad] beyond 45 deg the thrust mostly lifts


# Every plant's part of the contract: the commands it takes (PLANT_INPUTS) and what it computes
# (plant_outputs: the autopilot reads twelve of these outputs, the setpoint source altitude and
# mass). Aircraft3DoF and JSBSimAircraft share them; their parameters are their own.
PLANT_INPUTS: tuple[Variable, ...] = (
    Variable(
        "elevator_command",
        "input",
        "rad",
        "Elevator command, trailing edge down positive (default: trim)",
        valid=ELEVATOR_COMMAND_RANGE,
    ),
    Variable(
        "throttle_command",
        "input",
        "1",
        "Throttle command in [0, 1], the fraction of the maximum thrust (default: trim)",
        valid=THROTTLE_COMMAND_RANGE,
    ),
)

_AIRCRAFT3DOF_PARAMETERS: tuple[Variable, ...] = (
    Variable(
        "initial_altitude",
        "parameter",
        "m",
        "Altitude of the trimmed start",
        start=DEFAULT_ALTITUDE,
        valid=_PLANT_ALTITUDE,
    ),
    Variable(
        "initial_airspeed",
        "parameter",
        "m/s",
        "True airspeed of the trimmed start",
        start=DEFAULT_AIRSPEED,
        valid=_PLANT_AIRSPEED,
    ),
    Variable("initial_mass", "parameter", "kg", "Gross mass at the start", start=DEFAULT_MASS, valid=_PLANT_MASS),
    _INITIAL_FLIGHT_PATH_ANGLE,
    Variable("fuel_burn", "parameter", "", "Engines consume fuel: mass and Iyy vary", type="Boolean", start=False),
    Variable(
        "engines_operating",
        "parameter",
        "",
        "Engines operating, 2 or 1: with 1, half the thrust, the windmilling and the rudder trim drag",
        type="Integer",
        start=CITATION_II.engines_operating,
        valid=(1, 2),  # checked by the plant (the FMI plumbing checks Real ranges only)
    ),
    Variable(
        "engine_failure_time",
        "parameter",
        "s",
        "Time at which one engine fails in flight (at the nearest communication point); negative: never",
        start=-1.0,
        valid=(-1.0, 1.0e6),  # -1 is never; 1e6 s (11.6 days) is beyond any flight
    ),
    _data_parameter("wing_area", "m2", "Wing reference area S"),
    _data_parameter("mean_aerodynamic_chord", "m", "Mean aerodynamic chord c"),
    _data_parameter("basic_empty_mass", "kg", "Basic empty mass BEW"),
    _data_parameter("max_fuel_mass", "kg", "Maximum fuel mass MFW"),
    _data_parameter("max_takeoff_mass", "kg", "Maximum take-off mass MTOW"),
    _data_parameter("iyy_empty", "kg.m2", "Pitch moment of inertia with no fuel"),
    _data_parameter("iyy_full", "kg.m2", "Pitch moment of inertia with full fuel"),
    _data_parameter("max_thrust_sea_level", "N", "Maximum thrust of both engines at sea level, static"),
    _data_parameter("thrust_line_angle", "rad", "Thrust line angle mu_T to the body x axis", _THRUST_LINE_ANGLE),
    _data_parameter("thrust_eccentricity", "m", "Thrust line eccentricity e_T; pitching moment T e_T", (-10.0, 10.0)),
)


def _trim_knowns(parameters: tuple[Variable, ...]) -> tuple[str, ...]:
    """The parameters a plant's trim depends on: every one but fuel_burn can stop the trim (all have
    valid ranges, or name the aircraft), so every value the plant computes at initialization depends
    on them; fuel_burn only sets the fuel flow."""
    return tuple(v.name for v in parameters if v.name != "fuel_burn")


def _trimmed(name: str, causality: str, unit: str, description: str, depends_on, **extra) -> Variable:
    """A value of the plant's trimmed start: computed at initialization from the parameters; an
    output is computed by a step from the state, not from the inputs."""
    feedthrough = () if causality == "output" else None
    return Variable(name, causality, unit, description, depends_on=depends_on, feedthrough=feedthrough, **extra)


def plant_outputs(trim: tuple[str, ...]) -> tuple[Variable, ...]:
    """The calculated parameters and outputs of every plant, given the parameters its trim depends on."""
    return (
        _trimmed("trim_elevator", "calculatedParameter", "rad", "Elevator of the trimmed start", trim),
        _trimmed("trim_throttle", "calculatedParameter", "1", "Throttle of the trimmed start", trim),
        _trimmed("trim_angle_of_attack", "calculatedParameter", "rad", "Angle of attack of the trimmed start", trim),
        _trimmed("altitude", "output", "m", "Geopotential altitude above sea level", trim),
        _trimmed("true_airspeed", "output", "m/s", "True airspeed V", trim),
        _trimmed("flight_path_angle", "output", "rad", "Flight path angle gamma = theta - alpha", trim),
        _trimmed("airspeed_rate", "output", "m/s2", "Rate of change of true airspeed dV/dt", trim),
        _trimmed("climb_rate", "output", "m/s", "Rate of climb dh/dt", trim),
        _trimmed("pitch_angle", "output", "rad", "Pitch angle theta", trim),
        _trimmed("pitch_rate", "output", "rad/s", "Pitch rate q", trim),
        _trimmed("angle_of_attack", "output", "rad", "Angle of attack alpha", trim),
        _trimmed("mach", "output", "1", "Flight Mach number", trim),
        _trimmed("mass", "output", "kg", "Gross mass", trim),
        _trimmed("fuel_mass", "output", "kg", "Fuel mass on board", trim),
        _trimmed("fuel_flow", "output", "kg/s", "Fuel mass flow of all engines", (*trim, "fuel_burn")),
        _trimmed("thrust", "output", "N", "Thrust of all engines", trim),
        _trimmed("max_thrust", "output", "N", "Maximum thrust available at the current altitude and Mach", trim),
        _trimmed("elevator", "output", "rad", "Elevator deflection (servo output)", trim),
        _trimmed("throttle", "output", "1", "Engine power setting (after the spool lag); thrust / max_thrust", trim),
        _trimmed("body_velocity_u", "output", "m/s", "Body-axis velocity component u", trim),
        _trimmed("body_velocity_w", "output", "m/s", "Body-axis velocity component w", trim),
        _trimmed("ground_distance", "output", "m", "Horizontal distance flown", trim),
        _trimmed(
            "trimmed",
            "output",
            "",
            "The plant trimmed at initialization and flies; false after a failed initialization (every "
            "Real output and calculated parameter then reads NaN and every step is refused)",
            trim,
            type="Boolean",
            failed=False,
        ),
    )


AIRCRAFT3DOF: tuple[Variable, ...] = (
    *PLANT_INPUTS,
    *_AIRCRAFT3DOF_PARAMETERS,
    *plant_outputs(_trim_knowns(_AIRCRAFT3DOF_PARAMETERS)),
)

# The JSBSim plant's domain: any jet of the package, Mach 2 at altitude included (faults beyond).
_JSBSIM_ALTITUDE = (0.0, 25000.0)  # [m]
_JSBSIM_AIRSPEED = (30.0, 700.0)  # [m/s]
_JSBSIM_MASS = (100.0, 1.0e6)  # [kg]; the model's own empty and maximum masses are checked at the start

_JSBSIM_PARAMETERS: tuple[Variable, ...] = (
    Variable(
        "aircraft",
        "parameter",
        "",
        f"JSBSim model flown, one of: {', '.join(JSBSIM_FLYABLE)}",
        type="String",
        start=JSBSIM_DEFAULT_AIRCRAFT,
    ),
    Variable(
        "initial_altitude",
        "parameter",
        "m",
        "Geopotential altitude of the trimmed start",
        start=JSBSIM_DEFAULT_ALTITUDE,
        valid=_JSBSIM_ALTITUDE,
    ),
    Variable(
        "initial_airspeed",
        "parameter",
        "m/s",
        "True airspeed of the trimmed start",
        start=JSBSIM_DEFAULT_AIRSPEED,
        valid=_JSBSIM_AIRSPEED,
    ),
    Variable(
        "initial_mass",
        "parameter",
        "kg",
        "Gross mass at the start, set exactly through payload and fuel",
        start=JSBSIM_DEFAULT_MASS,
        valid=_JSBSIM_MASS,
    ),
    _INITIAL_FLIGHT_PATH_ANGLE,
    Variable("fuel_burn", "parameter", "", "Engines drain the tanks: the mass varies", type="Boolean", start=False),
)

JSBSIM_AIRCRAFT: tuple[Variable, ...] = (
    *PLANT_INPUTS,
    *_JSBSIM_PARAMETERS,
    *plant_outputs(_trim_knowns(_JSBSIM_PARAMETERS)),
)


_GAINS, _LIMITS, _SENSOR_LIMITS = TecsGains(), Limits(), SensorLimits()


# Sign conventions of the TECS core (tecs_core.py): proportional gains <= 0, all others >= 0.
_NEGATIVE_GAIN, _POSITIVE_GAIN = (-GAIN_RANGE, 0.0), (0.0, GAIN_RANGE)


def _gain(field: str, unit: str, description: str, valid: tuple[float, float]) -> Variable:
    return Variable(field, "parameter", unit, description, start=getattr(_GAINS, field), valid=valid)


def _limit(field: str, unit: str, description: str, valid: tuple[float, float]) -> Variable:
    return Variable(field, "parameter", unit, description, start=getattr(_LIMITS, field), valid=valid)


def _sensor(field: str, unit: str, description: str) -> Variable:
    return Variable(
        field,
        "parameter",
        unit,
        f"Sensor faults: {description}",
        start=getattr(_SENSOR_LIMITS, field),
        valid=(0.0, 1.0e6),  # non-negative: zero makes the check its strictest
    )


SENSOR_FAULT_BITS = ", ".join(f"{bit} {name}" for name, bit in FAULT_BIT.items())


# The plant's outputs at its default trim (7000 m, Mach 0.54, 6000 kg, level): the start values of
# the controller's measured inputs, so that the controller alone (fmpy simulate) flies a valid flight.
DEFAULT_FLIGHT: dict[str, float] = Aircraft().outputs()


def _measured(name: str) -> Variable:
    """A controller input fed by the plant output of the same name, with its unit; its start is
    the plant's value at the default trim."""
    plant = next(v for v in AIRCRAFT3DOF if v.name == name and v.causality == "output")
    return Variable(
        name,
        "input",
        plant.unit,
        f"Measured: {plant.description[0].lower()}{plant.description[1:]}",
        start=DEFAULT_FLIGHT[name],
    )


_CONTROLLER_KNOWNS: tuple[Variable, ...] = (
    Variable("altitude_setpoint", "input", "m", "Altitude setpoint", start=DEFAULT_ALTITUDE),
    Variable("airspeed_setpoint", "input", "m/s", "True airspeed setpoint", start=DEFAULT_AIRSPEED),
    *(_measured(name) for name in Measurement._fields),
    _gain(
        "k_tp",
        "1",
        "TECS thrust channel, proportional gain on the energy rate E_dot = V_dot/g + gamma",
        _NEGATIVE_GAIN,
    ),
    _gain("k_ti", "1/s", "TECS thrust channel, integral gain on the energy rate error", _POSITIVE_GAIN),
    _gain("k_ep", "rad", "TECS pitch channel, proportional gain on gamma - V_dot/g (= -L_dot)", _NEGATIVE_GAIN),
    _gain("k_ei", "rad/s", "TECS pitch channel, integral gain on the distribution rate error", _POSITIVE_GAIN),
    _gain("k_h", "1/s", "Altitude error to vertical speed command", _POSITIVE_GAIN),
    _gain("k_v", "1/s", "Airspeed error to acceleration command", _POSITIVE_GAIN),
    _gain("k_ecp", "1", "Share K_ECP of the available energy rate the path may take at full thrust", (0.0, 1.0)),
    Variable(
        "law",
        "parameter",
        "",
        f"Control law: {PAPER} (the paper's PI, flown with k_tp .. k_v) or {COMPENSATOR_PREFILTER} (faster: "
        "a prefilter and a compensator on the TECS core, its gains from the aircraft profile; k_ecp still applies)",
        type="String",
        start=PAPER,
    ),
    _limit("min_altitude", "m", "Floor of the altitude setpoint, protected", ALTITUDE_RANGE),
    _limit("floor_band", "m", "Height above min_altitude where the altitude protection may engage", (0.0, 10000.0)),
    _limit(
        "floor_anticipation",
        "s",
        "The altitude protection engages once the altitude less this time x the descent rate beyond "
        "the commanded path is below min_altitude + floor_band",
        (0.0, 60.0),
    ),
    _limit("max_flight_path_angle", "rad", "Limit of the flight path angle command", (0.0, HALF_TURN[1])),
    _limit("max_acceleration", "m/s2", "Limit of the acceleration command", (0.0, 20.0)),
    _limit("min_pitch", "rad", "Lower limit of the pitch command", HALF_TURN),
    _limit("max_pitch", "rad", "Upper limit of the pitch command", HALF_TURN),
    _limit("elevator_min", "rad", "Lower limit of the elevator command (trailing edge up)", HALF_TURN),
    _limit("elevator_max", "rad", "Upper limit of the elevator command (trailing edge down)", HALF_TURN),
    _limit("stall_margin", "1", "Protected minimum airspeed as a multiple of the 1-g stall speed", (1.0, 3.0)),
    _limit("max_operating_mach", "1", "Maximum operating Mach number M_MO", (0.0, 1.0)),
    _limit("mach_margin", "1", "Protected maximum airspeed: Mach M_MO minus this margin", (0.0, 0.5)),
    Variable(
        "hold_elevator_command",
        "parameter",
        "rad",
        "Elevator command before a valid measurement",
        start=0.0,
        valid=HALF_TURN,
    ),
    Variable(
        "hold_throttle_command",
        "parameter",
        "1",
        "Throttle command before a valid measurement",
        start=0.0,
        valid=(0.0, 1.0),
    ),
    _sensor("confirmation_time", "s", "a faulted signal is used again once it has been valid this long"),
    _sensor("freeze_time", "s", "bit-identical this long while a redundant signal says it moved: frozen"),
    _sensor("disagreement_time", "s", "memory of the disagreement between a signal and its integrated rate"),
    _sensor("altitude_tolerance", "m", "altitude against the integral of V sin(gamma)"),
    _sensor("airspeed_tolerance", "m/s", "true airspeed against the integral of airspeed_rate"),
    _sensor("pitch_tolerance", "rad", "pitch angle against the integral of pitch_rate; elevator resolution"),
    _sensor("max_path_rate", "rad/s", "largest rate of change of the flight path angle"),
    _sensor("max_airspeed_jerk", "m/s3", "largest rate of change of airspeed_rate"),
    _sensor("max_pitch_acceleration", "rad/s2", "largest rate of change of the pitch rate"),
    _sensor("max_elevator_rate", "rad/s", "largest rate of the elevator"),
    _sensor("max_spool_rate", "1/s", "largest rate of the throttle and of thrust / max_thrust"),
    _sensor("thrust_tolerance", "1", "thrust against throttle x max_thrust, and max_thrust's step, per max_thrust"),
    _sensor("sound_speed_tolerance", "m/s", "largest step of the speed of sound true_airspeed / mach"),
    _sensor("mass_tolerance", "kg", "largest step of the measured mass"),
)
# At initialization the autopilot engages on its measurement (the commands become the measured
# elevator and throttle), or holds hold_*_command while it is not valid; any parameter can stop the
# start (each has a valid range, and the order of the limits is checked). The setpoints are first
# read in a step.
_ENGAGEMENT = tuple(v.name for v in _CONTROLLER_KNOWNS if v.causality == "parameter" or v.name in Measurement._fields)


def _command(name: str, unit: str, description: str, **extra) -> Variable:
    """An output of the autopilot: set at its engagement, then by each step (never by an input
    without a step)."""
    return Variable(name, "output", unit, description, depends_on=_ENGAGEMENT, feedthrough=(), **extra)


TECS_CONTROLLER: tuple[Variable, ...] = (
    *_CONTROLLER_KNOWNS,
    _command("elevator_command", "rad", "Elevator command"),
    _command("throttle_command", "1", "Throttle command"),
    _command("flight_path_angle_command", "rad", "Flight path angle command gamma_c"),
    _command("acceleration_command", "1", "Normalized acceleration command (V_dot/g)_c"),
    _command("pitch_command", "rad", "Pitch command theta_c to the pitch controller"),
    _command("thrust_command", "N", "Thrust command T_c to the throttle controller"),
    _command("airspeed_command", "m/s", "Airspeed command after envelope protection"),
    _command("energy_rate_error", "1", "Specific energy rate error E_dot - E_dot_c"),
    _command("distribution_rate_error", "1", "Energy distribution rate error L_dot - L_dot_c"),
    _command(
        "control_priority", "", "Control priority: 0 normal, 1 SoECP, 2 PoECP, 3 altitude protection", type="Integer"
    ),
    _command("thrust_limited", "", "The thrust integrator is at full thrust or idle", type="Boolean"),
    _command(
        "holding",
        "",
        "The TECS core is held: no valid measurement yet, or a sensor it cannot do without is faulted",
        type="Boolean",
        failed=True,
    ),
    _command(
        "sensor_fault",
        "",
        f"Faulted measured signals, the sum of: {SENSOR_FAULT_BITS} (0: none)",
        type="Integer",
    ),
)

SETPOINT_SEGMENTS = 6  # steps or ramps per setpoint channel


def _segments(channel: str, unit: str, valid: tuple[float, float]) -> list[Variable]:
    out = []
    for k in range(1, SETPOINT_SEGMENTS + 1):
        out += [
            Variable(
                f"{channel}_time_{k}",
                "parameter",
                "s",
                f"Start of {channel} segment {k} (< 0: unused)",
                start=-1.0,
                valid=TIME_RANGE,
            ),
            Variable(
                f"{channel}_value_{k}", "parameter", unit, f"Target of {channel} segment {k}", start=0.0, valid=valid
            ),
            Variable(
                f"{channel}_ramp_{k}",
                "parameter",
                "s",
                "Duration of the ramp to it (0: a step)",
                start=0.0,
                valid=DURATION_RANGE,
            ),
        ]
    return out


_SETPOINT_KNOWNS: tuple[Variable, ...] = (
    Variable("altitude", "input", "m", "Measured altitude (climb mode)", start=0.0, valid=ALTITUDE_RANGE),
    # 0 is allowed: a master that has no value yet feeds 0.0 (fmpy's simulate_ssp does).
    Variable("mass", "input", "kg", "Measured gross mass (climb mode)", start=0.0, valid=(0.0, 1.0e5)),
    Variable(
        "altitude_initial",
        "parameter",
        "m",
        "Altitude setpoint at t = 0",
        start=DEFAULT_ALTITUDE,
        valid=ALTITUDE_RANGE,
    ),
    Variable(
        "airspeed_initial",
        "parameter",
        "m/s",
        "Airspeed setpoint at t = 0",
        start=DEFAULT_AIRSPEED,
        valid=AIRSPEED_RANGE,
    ),
    Variable(
        "climb_mode",
        "parameter",
        "",
        "Airspeed setpoint = minimum-time-to-climb speed towards the altitude setpoint",
        type="Boolean",
        start=False,
    ),
    *_segments("altitude", "m", ALTITUDE_RANGE),
    *_segments("airspeed", "m/s", AIRSPEED_RANGE),
)
# Every parameter but climb_mode has a valid range and can stop the start; in climb mode the
# airspeed setpoint is read from the table at the measured altitude and mass.
_PROGRAMS = tuple(v.name for v in _SETPOINT_KNOWNS if v.causality == "parameter" and v.name != "climb_mode")

SETPOINT_SCHEDULE: tuple[Variable, ...] = (
    *_SETPOINT_KNOWNS,
    Variable("altitude_setpoint", "output", "m", "Altitude setpoint", depends_on=_PROGRAMS, feedthrough=()),
    Variable(
        "airspeed_setpoint",
        "output",
        "m/s",
        "True airspeed setpoint",
        depends_on=(*_PROGRAMS, "climb_mode", "altitude", "mass"),
        feedthrough=(),  # the climb speed is looked up in a step
    ),
)

# The plant contract: what any plant FMU must offer to be designed for (`tecs-cosim design-gains
# --plant`) and flown by the autopilot, with the units of Aircraft3DoF's variables of these names
# (the plant README says what else it asks: trimming at initialization, outputs valid then).
PLANT_CONTRACT: dict[str, tuple[str, ...]] = {
    "input": ("elevator_command", "throttle_command"),
    "parameter": ("initial_altitude", "initial_airspeed", "initial_mass"),
    "output": (*Measurement._fields, "angle_of_attack"),  # what the autopilot measures; alpha for the design
}


def plant_contract_units(causality: str) -> dict[str, str]:
    """The plant contract's variables of one causality, name -> unit."""
    units = {v.name: v.unit for v in AIRCRAFT3DOF if v.causality == causality}
    return {name: units[name] for name in PLANT_CONTRACT[causality]}


FMUS: dict[str, tuple[Variable, ...]] = {
    "Aircraft3DoF": AIRCRAFT3DOF,
    "TecsController": TECS_CONTROLLER,
    "SetpointSchedule": SETPOINT_SCHEDULE,
    "JSBSimAircraft": JSBSIM_AIRCRAFT,
}


def variables(fmu: str, causality: str | None = None) -> tuple[Variable, ...]:
    """The contract's variables of one FMU, optionally of one causality."""
    return tuple(v for v in FMUS[fmu] if causality is None or v.causality == causality)


def markdown_table(fmu: str) -> str:
    """The FMU's variables as a Markdown table (the FMU READMEs carry it; a test keeps it current)."""
    lines = ["| variable | causality | unit | default | valid | description |", "|---|---|---|---|---|---|"]
    for v in FMUS[fmu]:
        default = "" if v.start is None else (f"{v.start:.6g}" if v.type == "Real" else str(v.start).lower())
        if v.type == "String":
            default = str(v.start)
        valid = "" if v.valid is None else f"[{v.valid[0]:.6g}, {v.valid[1]:.6g}]"
        lines.append(f"| `{v.name}` | {v.causality} | {v.unit or '-'} | {default} | {valid} | {v.description} |")
    return "\n".join(lines)
