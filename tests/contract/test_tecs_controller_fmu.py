"""The built TecsController.fmu: bumpless engagement, holding, bad input, state."""

import math

import pytest
from fmi_instance import DISCARD, Instance

from citation_plant import Aircraft
from tecs_cosim.contract import variables

MEASURED = [v.name for v in variables("TecsController", "input") if not v.name.endswith("_setpoint")]
OUTPUTS = [v.name for v in variables("TecsController", "output") if v.type == "Real"]


def _measured(outputs: dict) -> dict:
    return {name: outputs[name] for name in MEASURED}


@pytest.fixture
def controller(fmu_dir):
    """make(measurement or None, **start): an instance initialized with those inputs."""
    created = []

    def make(measurement, **start):
        inst = Instance(fmu_dir / "TecsController.fmu", "tecs")
        inst.slave.setupExperiment(startTime=0.0)
        inst.slave.enterInitializationMode()
        inst.set(**(_measured(measurement) if measurement else {}), **start)
        inst.slave.exitInitializationMode()
        created.append(inst)
        return inst

    yield make
    for inst in created:
        inst.close()


def _holding(inst) -> bool:
    return inst.slave.getBoolean([inst.vr["holding"]])[0]


def test_engages_bumpless_when_initialized_with_a_measurement(controller):
    aircraft = Aircraft()
    inst = controller(aircraft.outputs())
    trim = aircraft.trim_point
    assert inst.get("elevator_command", "throttle_command") == [trim.elevator, trim.throttle]
    assert not _holding(inst)
    assert inst.step() == 0
    assert inst.get("elevator_command")[0] == pytest.approx(trim.elevator, abs=1e-12)
    assert inst.get("throttle_command")[0] == pytest.approx(trim.throttle, abs=1e-12)


def test_holds_its_commands_on_zero_inputs_then_engages(controller):
    """What fmpy's simulate_ssp does: every connection is 0.0 before the first step."""
    inst = controller(None, hold_elevator_command=0.01, hold_throttle_command=0.7)
    for _ in range(3):
        assert inst.step() == 0
        assert inst.get("elevator_command", "throttle_command") == [0.01, 0.7]
        assert _holding(inst)
    aircraft = Aircraft()
    inst.set(**_measured(aircraft.outputs()))
    assert inst.step() == 0
    assert not _holding(inst)
    assert inst.get("throttle_command")[0] == pytest.approx(aircraft.trim_point.throttle, abs=1e-9)


def test_a_lost_measurement_holds_the_commands_and_says_so(controller):
    outputs = Aircraft().outputs()
    inst = controller(outputs)
    inst.step()
    before = inst.get("elevator_command", "throttle_command")
    inst.set(true_airspeed=math.nan)
    assert inst.step() == 0
    assert _holding(inst)
    assert inst.get("elevator_command", "throttle_command") == before
    assert any("held" in line and "true_airspeed" in line for line in inst.log)
    inst.set(true_airspeed=outputs["true_airspeed"])
    assert inst.step() == 0 and not _holding(inst)


@pytest.mark.parametrize("name", ["altitude_setpoint", "airspeed_setpoint"])
def test_non_finite_setpoint_is_discarded_with_its_name(controller, name):
    inst = controller(Aircraft().outputs())
    inst.step()
    before = inst.get(*OUTPUTS)
    inst.set(**{name: math.inf})
    assert inst.step() == DISCARD
    assert any("DISCARD" in line and name in line for line in inst.log)
    assert inst.get(*OUTPUTS) == before


def test_bad_step_size_is_discarded(controller):
    inst = controller(Aircraft().outputs())
    assert inst.step(0.0) == DISCARD
    assert any("step size" in line for line in inst.log)


def test_saved_state_continues_bit_for_bit(controller):
    outputs = Aircraft().outputs()
    inst = controller(outputs, airspeed_setpoint=outputs["true_airspeed"] + 5.0)
    for _ in range(20):
        inst.step()
    state = inst.slave.deSerializeFMUstate(inst.slave.serializeFMUstate(inst.slave.getFMUstate()))
    for _ in range(50):
        inst.step()
    expected = inst.get(*OUTPUTS)
    inst.slave.setFMUstate(state)
    for _ in range(50):
        inst.step()
    assert inst.get(*OUTPUTS) == expected
