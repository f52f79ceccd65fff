"""Faults and bad input at the FMI entry points of the three built FMUs (issue 6).

NaN, infinities, huge and negative values and values just outside the contract's valid range on
every Real input and parameter; bad step sizes; calls in an order FMI 2.0 does not allow. Every
case gives the status of the README's table ("Faults at the FMI entry points"), never fmi2Fatal,
with a log message that names the variable, and the instance stays usable. The variables come
from the contract, never from hand lists.
"""

from __future__ import annotations

import math

import pytest
from fmi_instance import Instance
from fmi_status import status

from citation_plant import Aircraft
from tecs_cosim.contract import FMUS, variables

BAD = (math.nan, math.inf, -math.inf, 1.0e300, -1.0e300, -1.0)
GOOD_FEED = {  # inputs set before every step: valid, and such that the inputs matter
    "Aircraft3DoF": {},  # the trim commands (the inputs' defaults)
    "TecsController": {
        v.name: Aircraft().outputs()[v.name]
        for v in variables("TecsController", "input")
        if not v.name.endswith("_setpoint")
    },
    "SetpointSchedule": {"altitude": 5000.0, "mass": 6000.0},
    "JSBSimAircraft": {},  # the trim commands
}
START = {"Aircraft3DoF": {}, "TecsController": {}, "SetpointSchedule": {"climb_mode": True}, "JSBSimAircraft": {}}


def _real(causality: str, checked: bool | None = None) -> list[tuple[str, str]]:
    """(model, name) of every Real variable of a causality; `checked`: only those with (without) a range."""
    return [
        (model, v.name)
        for model, table in FMUS.items()
        for v in table
        if v.causality == causality and v.type == "Real" and (checked is None or (v.valid is not None) == checked)
    ]


def _variable(model: str, name: str):
    return next(v for v in FMUS[model] if v.name == name)


def _bad_values(model: str, name: str) -> list[float]:
    """BAD and, for a variable with a range, the nearest doubles outside it."""
    valid = _variable(model, name).valid
    edges = [] if valid is None else [math.nextafter(valid[0], -math.inf), math.nextafter(valid[1], math.inf)]
    return [*BAD, *edges]


def _cases(pairs: list[tuple[str, str]]) -> list:
    return [
        pytest.param(model, name, value, id=f"{model}-{name}-{value!r}")
        for model, name in pairs
        for value in _bad_values(model, name)
    ]


def _outside(model: str, name: str, value: float) -> bool:
    valid = _variable(model, name).valid
    return not (valid[0] <= value <= valid[1])


def _outputs(inst: Instance) -> list:
    """Every output, Real, Integer and Boolean, as the master reads them."""
    by_type: dict[str, list[int]] = {}
    for v in inst.md.modelVariables:
        if v.causality == "output":
            by_type.setdefault(v.type, []).append(v.valueReference)
    slave = inst.slave
    return [
        *slave.getReal(by_type.get("Real", [])),
        *slave.getInteger(by_type.get("Integer", [])),
        *slave.getBoolean(by_type.get("Boolean", [])),
    ]


def _lines(inst: Instance, *words: str) -> list[str]:
    return [line for line in inst.log if all(w in line for w in words)]


@pytest.fixture
def make(fmu_dir, unzipped):
    """make(model, initialize=True, **parameters) -> Instance; closed after the test."""
    created = []

    def factory(model: str, initialize: bool = True, **parameters) -> Instance:
        inst = Instance(fmu_dir / f"{model}.fmu", model.lower(), unzipped[model])
        created.append(inst)
        if initialize:
            inst.slave.setupExperiment(startTime=0.0)
            inst.slave.enterInitializationMode()
            inst.set(**START[model], **GOOD_FEED[model], **parameters)
            inst.slave.exitInitializationMode()
        return inst

    yield factory
    for inst in created:
        inst.close()


def _run(inst: Instance, model: str, steps: int) -> list:
    for _ in range(steps):
        inst.set(**GOOD_FEED[model])
        assert inst.step() == 0, inst.log[-3:]
    return _outputs(inst)


def test_contract_gives_every_checked_variable_a_finite_range_holding_its_default():
    for model, table in FMUS.items():
        for v in table:
            if v.type != "Real" or v.causality not in ("input", "parameter"):
                continue
            checked = v.causality == "parameter" or model != "TecsController"  # the autopilot judges its inputs
            assert (v.valid is not None) == checked, f"{model}.{v.name}"
            if v.valid is not None:
                low, high = v.valid
                assert math.isfinite(low) and math.isfinite(high) and low < high, f"{model}.{v.name}"
                assert v.start is None or low <= v.start <= high, f"{model}.{v.name}: default outside its range"


# Parameters ---------------------------------------------------------------------------------


@pytest.mark.parametrize(("model", "name", "value"), _cases(_real("parameter")))
def test_bad_parameter_stops_the_start_with_its_name_never_fatal(make, model, name, value):
    inst = make(model, initialize=False)
    slave = inst.slave
    assert status(slave, "setupExperiment", startTime=0.0) == "OK"
    assert status(slave, "enterInitializationMode") == "OK"
    inst.set(**START[model], **GOOD_FEED[model])
    assert status(slave, "setReal", [inst.vr[name]], [value]) == "OK"
    assert status(slave, "exitInitializationMode") == "OK"  # pythonfmu ignores what Python returns
    steps = [status(slave, "doStep", currentCommunicationPoint=0.02 * k, communicationStepSize=0.02) for k in range(3)]
    if _outside(model, name, value):
        errors = _lines(inst, "[ERROR]", f"{name} = {value!r}")
        assert errors, inst.log
        assert steps == ["DISCARD"] * 3
        assert len(_lines(inst, "[DISCARD]", "step refused", name)) == 3, inst.log
        # Usable again where FMI says so: fmi2Reset, then a proper initialization.
        assert status(slave, "reset") == "OK"
        inst.initialize(**START[model], **GOOD_FEED[model])
        assert inst.step() == 0, inst.log[-3:]
    else:  # inside its range: the model may still refuse it, then the log names it
        assert set(steps) <= {"OK", "WARNING", "DISCARD"}, inst.log
        if "DISCARD" in steps or _lines(inst, "[ERROR]"):
            assert _lines(inst, "[ERROR]", name), inst.log


# Inputs -------------------------------------------------------------------------------------


@pytest.mark.parametrize(("model", "name", "value"), _cases(_real("input", checked=True)))
def test_bad_input_refuses_the_step_with_its_name_and_keeps_the_state(make, model, name, value):
    subject, reference = make(model), make(model)
    before = _run(subject, model, 5)
    assert _run(reference, model, 5) == before
    good = subject.get(name)[0]
    subject.set(**{name: value})
    result = status(subject.slave, "doStep", currentCommunicationPoint=subject.time, communicationStepSize=0.02)
    if _outside(model, name, value):
        assert result == "DISCARD"
        assert _lines(subject, "[DISCARD]", "step refused", f"{name} = {value!r}"), subject.log
        assert _outputs(subject) == before  # the state is as it was
        subject.set(**{name: good})  # the master recovers: a good value, the step again
        assert _run(subject, model, 3) == _run(reference, model, 3)
    else:  # a value the model takes (clipped) or whose consequence it refuses
        assert result in ("OK", "WARNING", "DISCARD"), subject.log
        if result == "DISCARD" or _lines(subject, "[WARNING]"):
            assert _lines(subject, name) or _lines(subject, "leaving the valid domain"), subject.log


@pytest.mark.parametrize(("model", "name", "value"), _cases(_real("input", checked=False)))
def test_controller_input_never_fatal_and_a_non_finite_one_is_named(make, model, name, value):
    """The autopilot's own handling (holding, refused setpoints) belongs to its input checks; what
    every FMU owes the master: no fmi2Error or fmi2Fatal, and a non-finite value named in the log."""
    inst = make(model)
    _run(inst, model, 2)
    good = inst.get(name)[0]
    inst.set(**{name: value})
    result = status(inst.slave, "doStep", currentCommunicationPoint=inst.time, communicationStepSize=0.02)
    assert result in ("OK", "WARNING", "DISCARD"), inst.log
    if not math.isfinite(value):
        assert _lines(inst, name, repr(value)), inst.log
    inst.set(**{name: good})
    assert status(inst.slave, "doStep", currentCommunicationPoint=inst.time, communicationStepSize=0.02) in (
        "OK",
        "WARNING",
    ), inst.log


# Step sizes and communication points --------------------------------------------------------


@pytest.mark.parametrize("model", FMUS)
@pytest.mark.parametrize(
    ("time", "step"),
    [(0.1, 0.0), (0.1, -0.02), (0.1, -1.0e300), (0.1, math.nan), (0.1, math.inf), (0.1, -math.inf), (math.nan, 0.02)],
)
def test_bad_step_size_or_time_is_refused_and_changes_nothing(make, model, time, step):
    subject, reference = make(model), make(model)
    before = _run(subject, model, 5)
    _run(reference, model, 5)
    subject.set(**GOOD_FEED[model])
    assert status(subject.slave, "doStep", currentCommunicationPoint=time, communicationStepSize=step) == "DISCARD"
    assert _lines(subject, "[DISCARD]", "step size", repr(step)), subject.log
    assert _outputs(subject) == before
    assert _run(subject, model, 3) == _run(reference, model, 3)


# Calls in an order FMI 2.0 does not allow ------------------------------------------------------


@pytest.mark.parametrize("model", FMUS)
def test_do_step_before_initialization_is_refused_and_changes_nothing(make, model):
    subject = make(model, initialize=False)
    assert status(subject.slave, "doStep", currentCommunicationPoint=0.0, communicationStepSize=0.02) == "DISCARD"
    subject.slave.setupExperiment(startTime=0.0)
    subject.slave.enterInitializationMode()
    assert status(subject.slave, "doStep", currentCommunicationPoint=0.0, communicationStepSize=0.02) == "DISCARD"
    assert len(_lines(subject, "[ERROR]", "fmi2DoStep", "before")) == 2, subject.log
    subject.set(**START[model], **GOOD_FEED[model])
    subject.slave.exitInitializationMode()
    assert _run(subject, model, 5) == _run(make(model), model, 5)


@pytest.mark.parametrize("model", FMUS)
def test_do_step_after_terminate_is_refused(make, model):
    inst = make(model)
    _run(inst, model, 2)
    assert status(inst.slave, "terminate") == "OK"
    assert status(inst.slave, "doStep", currentCommunicationPoint=inst.time, communicationStepSize=0.02) == "DISCARD"
    assert _lines(inst, "[ERROR]", "fmi2DoStep", "after fmi2Terminate"), inst.log


@pytest.mark.parametrize("model", FMUS)
def test_initializing_again_mid_run_is_ignored_with_an_error(make, model):
    """Before the fix a second fmi2ExitInitializationMode rebuilt the model: the run restarted."""
    subject, reference = make(model), make(model)
    _run(subject, model, 5)
    for call in ("setupExperiment", "enterInitializationMode", "exitInitializationMode"):
        assert status(subject.slave, call) == "OK"
    assert len(_lines(subject, "[ERROR]", "FMI 2.0 does not allow it")) == 3, subject.log
    assert _run(subject, model, 5) == _run(reference, model, 10)


@pytest.mark.parametrize("model", FMUS)
def test_exit_initialization_without_enter_is_ignored_with_an_error(make, model):
    inst = make(model, initialize=False)
    inst.slave.setupExperiment(startTime=0.0)
    assert status(inst.slave, "exitInitializationMode") == "OK"
    assert _lines(inst, "[ERROR]", "fmi2ExitInitializationMode", "before fmi2EnterInitializationMode"), inst.log
    assert inst.step() == 2  # still not initialized
    inst.slave.enterInitializationMode()
    inst.set(**START[model], **GOOD_FEED[model])
    inst.slave.exitInitializationMode()
    assert _run(inst, model, 3) == _run(make(model), model, 3)


def _other_valid_value(v) -> float | bool | str:
    if v.type == "Boolean":
        return not v.start
    if v.type == "String":
        return "737"  # the only String parameter: JSBSimAircraft's aircraft
    low, high = v.valid
    if v.type == "Integer":
        return low if v.start != low else high
    return 0.5 * (v.start + (high if v.start < high else low))


@pytest.mark.parametrize(
    ("model", "name"),
    [(model, v.name) for model, table in FMUS.items() for v in table if v.causality == "parameter"],
)
def test_fixed_parameter_set_after_initialization_is_ignored_with_an_error(make, model, name):
    """FMI 2.0 expects fmi2Error; pythonfmu can only return fmi2OK or fmi2Fatal from a set, and
    fmi2Fatal would end the co-simulation: the value is ignored, the log says so."""
    v = _variable(model, name)
    subject, reference = make(model), make(model)
    _run(subject, model, 2)
    kind = v.type if v.type in ("Boolean", "String", "Integer") else "Real"
    before = getattr(subject.slave, f"get{kind}")([subject.vr[name]])
    other = _other_valid_value(v)
    assert status(subject.slave, f"set{kind}", [subject.vr[name]], [other]) == "OK"
    assert _lines(subject, "[ERROR]", name, "fixed parameter", "ignored"), subject.log
    after = getattr(subject.slave, f"get{kind}")([subject.vr[name]])
    assert after == before
    assert _run(subject, model, 3) == _run(reference, model, 5)


def _not_settable(model: str) -> list:
    return [v.name for v in FMUS[model] if v.causality in ("output", "calculatedParameter")]


@pytest.mark.parametrize(("model", "name"), [(model, name) for model in FMUS for name in _not_settable(model)])
def test_setting_an_output_is_ignored_with_an_error(make, model, name):
    """Before the fix, pythonfmu called the missing setter: an exception, fmi2Fatal."""
    v = _variable(model, name)
    subject, reference = make(model), make(model)
    _run(subject, model, 2)
    method = {"Real": "setReal", "Integer": "setInteger", "Boolean": "setBoolean"}[v.type]
    assert status(subject.slave, method, [subject.vr[name]], [1]) == "OK"
    assert _lines(subject, "[ERROR]", name, "the value is ignored"), subject.log
    assert _run(subject, model, 3) == _run(reference, model, 5)


@pytest.mark.parametrize("model", FMUS)
def test_set_of_an_unknown_reference_or_the_wrong_type_is_ignored_with_an_error(make, model):
    subject, reference = make(model), make(model)
    _run(subject, model, 2)
    real = next(v.name for v in FMUS[model] if v.type == "Real" and v.causality in ("input", "parameter"))
    unknown = len(subject.md.modelVariables) + 7
    for method, vr, value in (
        ("setReal", unknown, 1.0),
        ("setBoolean", subject.vr[real], True),
        ("setInteger", subject.vr[real], 3),
        ("setBoolean", unknown, True),
    ):
        assert status(subject.slave, method, [vr], [value]) == "OK"
    assert len(_lines(subject, "[ERROR]", "the value is ignored")) == 4, subject.log
    assert _lines(subject, f"value reference {unknown}")
    assert _lines(subject, real, "is not a Boolean")
    assert _run(subject, model, 3) == _run(reference, model, 5)


def test_each_instance_log_reaches_its_own_sink(make):
    """fmpy's logger proxy keeps one logger per process; before the fix the messages of every
    instance went to the sink of the instance created last (the runner's log named the wrong FMU)."""
    first, second = make("Aircraft3DoF"), make("SetpointSchedule")
    first.set(throttle_command=math.nan)
    second.set(mass=-1.0)
    assert first.step() == 2 and second.step() == 2
    assert [line for line in first.log if "step refused" in line] == _lines(first, "throttle_command = nan")
    assert [line for line in second.log if "step refused" in line] == _lines(second, "mass = -1.0")
    assert len(_lines(first, "step refused")) == len(_lines(second, "step refused")) == 1


@pytest.mark.parametrize("model", FMUS)
def test_get_of_an_unknown_reference_or_the_wrong_type_gives_no_value_with_an_error(make, model):
    """Before the fix: an exception in pythonfmu's getter, fmi2Fatal."""
    subject, reference = make(model), make(model)
    _run(subject, model, 2)
    real = next(v.name for v in FMUS[model] if v.type == "Real" and v.causality == "output")
    boolean = next(v.name for v in FMUS[model] if v.type == "Boolean")
    unknown = len(subject.md.modelVariables) + 7
    slave = subject.slave
    for method, vr in (("getReal", unknown), ("getReal", subject.vr[boolean]), ("getInteger", subject.vr[real])):
        assert status(slave, method, [vr]) == "OK"
    assert status(slave, "getBoolean", [subject.vr[real]]) == "OK"
    assert len(_lines(subject, "[ERROR]", "fmi2Get")) == 4, subject.log
    value = slave.getReal([subject.vr[real]])[0]
    got = slave.getReal([subject.vr[real], unknown])
    assert got[0] == value and math.isnan(got[1])
    assert slave.getInteger([subject.vr[real]]) == [0] and slave.getBoolean([subject.vr[real]]) == [False]
    assert _lines(subject, f"value reference {unknown}") and _lines(subject, real, "is not a Boolean")
    assert _run(subject, model, 3) == _run(reference, model, 5)
