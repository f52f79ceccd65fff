"""State and lifetime of the built FMUs (issue 6): the FMU state saved mid-run and restored
(in memory, serialized, into another instance) continues bit for bit; fmi2Reset and a new
initialization equal a fresh instance bit for bit; a state that is not the FMU's is refused, never
fmi2Fatal; 200 instantiate/free cycles in one process stay within a stated memory bound. The state
tests run on the FMUs that declare canGetAndSetFMUstate (not JSBSimAircraft); the reset and
lifetime tests on all."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap

import pytest
from fmi_instance import Instance
from fmi_status import status

from citation_plant import Aircraft
from tecs_cosim.build import SOURCES
from tecs_cosim.contract import FMUS

# The FMUs that declare canGetAndSetFMUstate (JSBSimAircraft does not: JSBSim has no state save).
STATEFUL = [source.model for source in SOURCES if source.can_get_and_set_state]

_PLANT_START = Aircraft(altitude=5000.0)
_MEASURED = Aircraft().outputs()


def _plant_inputs(k: int) -> dict:
    trim = _PLANT_START.trim_point
    return {
        "throttle_command": trim.throttle + (0.25 if (k // 20) % 2 else -0.1),
        "elevator_command": trim.elevator - (0.004 if (k // 30) % 2 else 0.0),
    }


def _controller_inputs(k: int) -> dict:
    m = {v.name: _MEASURED[v.name] for v in FMUS["TecsController"] if v.causality == "input" and v.name in _MEASURED}
    m["altitude"] -= 0.1 * k
    m["true_airspeed"] += 0.01 * k
    m["pitch_angle"] += 0.002 * math.sin(k / 7.0)
    if k % 45 == 44:
        m["mach"] = math.nan  # a lost measurement: the commands are held for a step
    return {**m, "altitude_setpoint": _MEASURED["altitude"] + 20.0, "airspeed_setpoint": _MEASURED["true_airspeed"]}


def _jsbsim_inputs(k: int) -> dict:
    # about the global5000's trim at 5000 m, 200 m/s (elevator -0.047 rad, 0.50 of maximum thrust)
    return {
        "throttle_command": 0.5 + (0.25 if (k // 20) % 2 else -0.1),
        "elevator_command": -0.047 - (0.004 if (k // 30) % 2 else 0.0),
    }


def _setpoint_inputs(k: int) -> dict:
    return {"altitude": 1000.0 + 5.0 * k, "mass": 6000.0 - 0.5 * k}


# model: (parameters, inputs before step k)
SCENARIOS = {
    "Aircraft3DoF": ({"initial_altitude": 5000.0, "fuel_burn": True}, _plant_inputs),
    "TecsController": ({"k_h": 0.04, "max_flight_path_angle": 0.1}, _controller_inputs),
    "SetpointSchedule": (
        {"climb_mode": True, "altitude_initial": 1000.0, "altitude_time_1": 0.5, "altitude_value_1": 3000.0},
        _setpoint_inputs,
    ),
    "JSBSimAircraft": ({"initial_altitude": 5000.0, "initial_airspeed": 200.0, "fuel_burn": True}, _jsbsim_inputs),
}
BEFORE, AFTER, DISTURB = 60, 90, 25  # steps before the save, after the restore, in between


@pytest.fixture
def make(fmu_dir, unzipped):
    """make(model, initialize=True) -> an Instance with the scenario's parameters and first inputs."""
    created = []

    def factory(model: str, initialize: bool = True) -> Instance:
        inst = Instance(fmu_dir / f"{model}.fmu", model.lower(), unzipped[model])
        created.append(inst)
        if initialize:
            _initialize(inst, model)
        return inst

    yield factory
    for inst in created:
        inst.close()


def _initialize(inst: Instance, model: str) -> None:
    parameters, inputs = SCENARIOS[model]
    inst.slave.setupExperiment(startTime=0.0)
    inst.slave.enterInitializationMode()
    inst.set(**parameters, **inputs(0))
    inst.slave.exitInitializationMode()
    inst.time = 0.0


def _outputs(inst: Instance) -> list:
    refs: dict[str, list[int]] = {}
    for v in inst.md.modelVariables:
        if v.causality == "output":
            refs.setdefault(v.type, []).append(v.valueReference)
    s = inst.slave
    reals, integers, booleans = (refs.get(kind, []) for kind in ("Real", "Integer", "Boolean"))
    return [*s.getReal(reals), *s.getInteger(integers), *s.getBoolean(booleans)]


def _run(inst: Instance, model: str, first: int, steps: int, shift: int = 0) -> list[list]:
    """Steps first .. first + steps - 1 with the scenario's inputs (of step k + shift); the outputs after each."""
    _, inputs = SCENARIOS[model]
    rows = []
    for k in range(first, first + steps):
        inst.set(**inputs(k + shift))
        assert inst.step() == 0, inst.log[-3:]
        rows.append(_outputs(inst))
    return rows


@pytest.mark.parametrize("model", STATEFUL)
@pytest.mark.parametrize("how", ["in memory", "serialized", "into another instance"])
def test_state_saved_mid_run_continues_bit_for_bit(make, model, how):
    expected = _run(make(model), model, 0, BEFORE + AFTER)  # uninterrupted
    subject = make(model)
    _run(subject, model, 0, BEFORE)
    saved_time = subject.time
    state = subject.slave.getFMUstate()
    serialized = subject.slave.serializeFMUstate(state)
    _run(subject, model, BEFORE, DISTURB, shift=1000)  # other inputs: the run goes elsewhere
    assert _outputs(subject) != expected[BEFORE + DISTURB - 1]
    if how == "in memory":
        target, restored = subject, state
    elif how == "serialized":
        target, restored = subject, subject.slave.deSerializeFMUstate(serialized)
    else:
        target = make(model)  # initialized, never stepped
        restored = target.slave.deSerializeFMUstate(serialized)
    assert status(target.slave, "setFMUstate", restored) == "OK"
    target.time = saved_time
    assert _outputs(target) == expected[BEFORE - 1]
    assert _run(target, model, BEFORE, AFTER) == expected[BEFORE:]
    assert not [line for line in target.log if line.startswith(("[ERROR]", "[DISCARD]"))]
    target.slave.freeFMUstate(restored)


def _first_real_parameter(model: str) -> str:
    return next(v.name for v in FMUS[model] if v.causality == "parameter" and v.type == "Real")


def _start_value(v):
    if v.type == "String":
        return v.start
    return v.start.lower() == "true" if v.type == "Boolean" else float(v.start)


@pytest.mark.parametrize("model", FMUS)
def test_reset_and_initialize_again_equals_a_fresh_instance(make, model):
    fresh = _run(make(model), model, 0, BEFORE)
    subject = make(model)
    _run(subject, model, 0, BEFORE, shift=500)
    assert status(subject.slave, "reset") == "OK"
    for v in subject.md.modelVariables:  # back to the start values, as after fmi2Instantiate
        if v.causality in ("input", "parameter") and v.start is not None:
            get = {
                "Boolean": subject.slave.getBoolean,
                "String": subject.slave.getString,
                "Integer": subject.slave.getInteger,
            }.get(v.type, subject.slave.getReal)
            value = get([v.valueReference])[0]
            assert (value.decode() if isinstance(value, bytes) else value) == _start_value(v), v.name
    _initialize(subject, model)
    assert _run(subject, model, 0, BEFORE) == fresh


@pytest.mark.parametrize("model", FMUS)
def test_reset_after_a_failed_start_gives_a_working_instance(make, model):
    fresh = _run(make(model), model, 0, 10)
    subject = make(model, initialize=False)
    subject.slave.setupExperiment(startTime=0.0)
    subject.slave.enterInitializationMode()
    subject.set(**{_first_real_parameter(model): math.nan})
    subject.slave.exitInitializationMode()
    assert subject.step() == 2
    assert status(subject.slave, "reset") == "OK"
    _initialize(subject, model)
    assert _run(subject, model, 0, 10) == fresh


@pytest.mark.parametrize("model", STATEFUL)
def test_state_of_an_instance_that_could_not_start_is_kept_never_fatal(make, model):
    """Before the fix, fmi2SetFMUstate rebuilt the model from the NaN parameter: an exception, fmi2Fatal."""
    subject = make(model, initialize=False)
    subject.slave.setupExperiment(startTime=0.0)
    subject.slave.enterInitializationMode()
    subject.set(**{_first_real_parameter(model): math.nan})
    subject.slave.exitInitializationMode()
    state = subject.slave.getFMUstate()
    blob = subject.slave.serializeFMUstate(state)
    assert status(subject.slave, "setFMUstate", state) == "OK"
    assert status(subject.slave, "setFMUstate", subject.slave.deSerializeFMUstate(blob)) == "OK"
    assert subject.step() == 2  # still refused: the state is one that could not start
    # A state of a good instance brings it back: an FMU state holds the parameters too.
    good = make(model)
    _run(good, model, 0, 10)
    good_blob = good.slave.serializeFMUstate(good.slave.getFMUstate())
    expected = _run(good, model, 10, 20)
    assert status(subject.slave, "setFMUstate", subject.slave.deSerializeFMUstate(good_blob)) == "OK"
    subject.time = 10 * 0.02
    assert _run(subject, model, 10, 20) == expected


@pytest.mark.parametrize("model", STATEFUL)
@pytest.mark.parametrize("kind", ["unreadable bytes", "another FMU's state"])
def test_a_state_that_is_not_the_fmus_is_refused_never_fatal(make, model, kind):
    subject, reference = make(model), make(model)
    _run(subject, model, 0, BEFORE)
    _run(reference, model, 0, BEFORE)
    good, saved_time = subject.slave.getFMUstate(), subject.time
    if kind == "unreadable bytes":
        blob = b"\xff\x00 not a state"
    else:
        other = make(next(m for m in STATEFUL if m != model))
        blob = other.slave.serializeFMUstate(other.slave.getFMUstate())
    bad = subject.slave.deSerializeFMUstate(blob)  # an exception here would be fmi2Fatal
    assert status(subject.slave, "setFMUstate", bad) == "OK"
    assert [line for line in subject.log if line.startswith("[ERROR] fmi2SetFMUstate")], subject.log
    assert subject.step() == 2  # refused, not run on a state it does not have
    assert status(subject.slave, "setFMUstate", good) == "OK"  # a valid state: usable again
    subject.time = saved_time
    assert _run(subject, model, BEFORE, 20) == _run(reference, model, BEFORE, 20)


# Lifetime -----------------------------------------------------------------------------------

CYCLES, WARM_UP = 200, 10
# Bounds on the growth of the resident set (VmRSS), chosen from measurement (README, "FMI statuses
# at the edges"): 200 instantiate/free cycles after the first 10 grew it by 3868-4116 KiB
# (Aircraft3DoF, SetpointSchedule) and 5316-5328 KiB (TecsController), 19-27 KiB per cycle; 200 fmi2Reset
# cycles by 0-1808 KiB; 200 state round trips by 0-24 KiB. The instance cycles leak inside pythonfmu
# 0.7.0: each fmi2Instantiate compiles and runs the wrapper script again, and its class stays
# referenced from C (the FMU's own instances are all freed: asserted below).
BOUND_KIB = {"instantiate/free": 8192, "reset": 3072, "state": 512}

_LIFETIME = textwrap.dedent(
    """
    import gc, json, sys, tempfile, time
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    def rss_kib():
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmRSS"))

    fmu, cycles, warm_up, stateful = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4] == "1"
    md = read_model_description(fmu)
    model = md.coSimulation.modelIdentifier
    folder = extract(fmu, unzipdir=tempfile.mkdtemp())

    def instance():
        slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=model, instanceName="cycle")
        slave.instantiate(loggingOn=False)
        return slave

    def fly(slave):
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        for k in range(10):
            slave.doStep(0.02 * k, 0.02)

    out, started = {}, time.perf_counter()
    for i in range(cycles + warm_up):
        if i == warm_up:
            before = rss_kib()
        slave = instance()
        fly(slave)
        slave.terminate()
        slave.freeInstance()
    gc.collect()
    out["instantiate/free"] = rss_kib() - before
    out["alive after free"] = sum(type(o).__name__ == model for o in gc.get_objects())
    out["classes alive"] = sum(isinstance(o, type) and o.__name__ == model for o in gc.get_objects())
    out["resources in sys.path"] = sys.path.count(str(folder) + "/resources")
    out["seconds"] = time.perf_counter() - started

    slave = instance()
    for i in range(cycles + warm_up):
        if i == warm_up:
            before = rss_kib()
        fly(slave)
        slave.reset()
    out["reset"] = rss_kib() - before
    fly(slave)
    for i in range(cycles + warm_up if stateful else 0):  # only where canGetAndSetFMUstate
        if i == warm_up:
            before = rss_kib()
        state = slave.getFMUstate()
        copy = slave.deSerializeFMUstate(slave.serializeFMUstate(state))
        slave.setFMUstate(copy)
        slave.freeFMUstate(state)
        slave.freeFMUstate(copy)
    if stateful:
        out["state"] = rss_kib() - before
    slave.terminate()
    slave.freeInstance()
    gc.collect()
    out["alive at the end"] = sum(type(o).__name__ == model for o in gc.get_objects())
    out["total seconds"] = time.perf_counter() - started
    print(json.dumps(out))
    sys.stdout.flush()
    import os
    os._exit(0)  # pythonfmu's static destructors after finalization can corrupt the heap (conftest)
    """
)


@pytest.mark.parametrize("model", FMUS)
def test_instantiate_free_cycles_stay_within_the_memory_bound(fmu_dir, model):
    stateful = str(int(model in STATEFUL))
    run = subprocess.run(
        [sys.executable, "-c", _LIFETIME, str(fmu_dir / f"{model}.fmu"), str(CYCLES), str(WARM_UP), stateful],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    measured = json.loads(run.stdout.strip().splitlines()[-1])
    print(f"\n{model}: {json.dumps(measured)}")
    assert measured["alive after free"] == 0 and measured["alive at the end"] == 0
    assert measured["resources in sys.path"] == 1  # pythonfmu adds it per instance; the plumbing keeps one
    for kind, bound in BOUND_KIB.items():
        if kind == "state" and model not in STATEFUL:
            continue
        assert measured[kind] <= bound, f"{model}: {kind} x {CYCLES} grew the RSS by {measured[kind]} KiB > {bound}"
