"""The built Aircraft3DoF.fmu against the interface contract and the behaviour docs/design.md sets."""

import math
import subprocess
import sys

import numpy as np
import pytest
from fmi_instance import DISCARD, Instance
from fmpy import read_model_description, simulate_fmu

from citation_plant import Aircraft
from tecs_cosim.contract import variables
from tecs_cosim.plant_performance import ONE_ENGINE_SERVICE_CEILING_CLIMB_RATE, SERVICE_CEILING_CLIMB_RATE

MODEL = "Aircraft3DoF"


@pytest.fixture
def instance(plant_fmu):
    created = []

    def make(name="plant", **start):
        inst = Instance(plant_fmu, name).initialize(**start)
        created.append(inst)
        return inst

    yield make
    for inst in created:
        inst.close()


def test_input_starts_are_the_default_trim_and_outputs_carry_none(plant_fmu):
    """The outputs follow from the parameters (initial="calculated", issue 12): no start value; what
    they read at t = 0 is test_outputs_and_trim_exact_from_time_zero's."""
    md = read_model_description(str(plant_fmu))
    start = {v.name: float(v.start) for v in md.modelVariables if v.type == "Real" and v.start is not None}
    aircraft = Aircraft()
    assert start["elevator_command"] == aircraft.trim_point.elevator
    assert start["throttle_command"] == aircraft.trim_point.throttle
    for v in md.modelVariables:
        if v.causality in ("output", "calculatedParameter"):
            assert v.initial == "calculated" and v.start is None, v.name


def test_outputs_and_trim_exact_from_time_zero(instance):
    plant = instance(initial_altitude=3000.0, initial_airspeed=140.0, initial_mass=5500.0)
    reference = Aircraft(altitude=3000.0, true_airspeed=140.0, mass=5500.0)
    names = list(reference.outputs())
    assert plant.get(*names) == list(reference.outputs().values())
    trim = reference.trim_point
    assert plant.get("trim_elevator", "trim_throttle", "trim_angle_of_attack") == [
        trim.elevator,
        trim.throttle,
        trim.angle_of_attack,
    ]
    # Inputs the master has not set hold the trim of the parameters actually used.
    assert plant.get("elevator_command", "throttle_command") == [trim.elevator, trim.throttle]


def test_fmpy_simulate_with_defaults_flies_level(plant_fmu):
    """What `fmpy simulate dist/Aircraft3DoF.fmu --stop-time 120` does: inputs at their start."""
    result = simulate_fmu(str(plant_fmu), stop_time=120.0, step_size=0.02, output_interval=0.02)
    h, v = result["altitude"], result["true_airspeed"]
    assert result["time"][-1] == pytest.approx(120.0)
    # the trim is held: measured 0.0 m and 0.0 m/s; 1e-6 is round-off headroom (was 0.5 m, 0.05 m/s)
    assert abs(h - h[0]).max() < 1e-6
    assert abs(v - v[0]).max() < 1e-6


def test_fmpy_simulate_command_line(plant_fmu, tmp_path):
    out = tmp_path / "out.csv"
    cmd = [sys.executable, "-m", "fmpy", "simulate", str(plant_fmu), "--stop-time", "120", "--output-interval", "0.02"]
    subprocess.run([*cmd, "--output-file", str(out)], check=True, capture_output=True, timeout=120)
    rows = out.read_text().splitlines()
    header = [name.strip('"') for name in rows[0].split(",")]
    last = dict(zip(header, rows[-1].split(",")))
    first = dict(zip(header, rows[1].split(",")))
    assert len(rows) == 1 + 6001  # every 0.02 s step (without --output-interval fmpy writes every 0.16 s)
    assert first["trimmed"] == last["trimmed"] == "True"  # fmpy writes a Boolean as True or False
    first, last = ({k: float(x) for k, x in row.items() if k != "trimmed"} for row in (first, last))
    assert last["time"] == pytest.approx(120.0)
    # as above, through the CSV: measured 0.0 m and 0.0 m/s (was 0.5 m, 0.05 m/s)
    assert abs(last["altitude"] - first["altitude"]) < 1e-6
    assert abs(last["true_airspeed"] - first["true_airspeed"]) < 1e-6


def test_fuel_burn_drift_is_the_slow_one_of_the_mass_loss(plant_fmu):
    burn = simulate_fmu(str(plant_fmu), stop_time=120.0, step_size=0.02, start_values={"fuel_burn": True})
    burnt = burn["mass"][0] - burn["mass"][-1]
    used = np.trapezoid(burn["fuel_flow"], burn["time"])
    dh = burn["altitude"][-1] - burn["altitude"][0]
    dv = burn["true_airspeed"][-1] - burn["true_airspeed"][0]
    print(f"\nfuel burn on, 120 s: {burnt:.2f} kg burnt, altitude {dh:+.2f} m, airspeed {dv:+.3f} m/s")
    # trapezoids on the 0.02 s samples against the integrated mass: measured 6.8e-11 relative (6.7e-11
    # with RK4); 1e-8 (was 1e-3)
    assert burnt == pytest.approx(used, rel=1e-8)
    assert 10.0 < burnt < 25.0  # about 520 kg/h
    # Lighter at the same controls: the aircraft climbs slowly; nothing else moves it.
    assert 0.0 < dh < 10.0
    assert abs(dv) < 0.5


def test_two_instances_are_independent(instance):
    a, b = instance("a"), instance("b")
    a.set(throttle_command=1.0)
    for _ in range(200):
        assert a.step() == 0
        assert b.step() == 0
    va, vb = a.get("true_airspeed")[0], b.get("true_airspeed")[0]
    assert va > vb + 0.5  # 4 s at full throttle: measured 1.30 m/s faster
    # the other instance holds the trim (measured identical)
    assert vb == pytest.approx(Aircraft().outputs()["true_airspeed"], abs=1e-9)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 50.0])
def test_bad_input_is_discarded_with_its_name_and_state_kept(instance, bad):
    plant = instance()
    for _ in range(10):
        plant.step()
    names = [v.name for v in variables(MODEL, "output") if v.type == "Real"]
    before = plant.get(*names)
    plant.set(throttle_command=bad)
    assert plant.step() == DISCARD
    assert any("DISCARD" in line and "throttle_command" in line for line in plant.log)
    assert plant.get(*names) == before
    plant.set(throttle_command=0.8)
    assert plant.step() == 0  # the master can recover


@pytest.mark.parametrize("dt", [0.0, -0.02])
def test_bad_step_size_is_discarded(instance, dt):
    plant = instance()
    assert plant.step(dt) == DISCARD
    assert any("step size" in line for line in plant.log)


def test_throttle_just_above_one_is_clipped_and_logged_once(instance):
    plant = instance()
    plant.set(throttle_command=1.02)
    for _ in range(5):
        assert plant.step() == 0
    clipped = [line for line in plant.log if "clipped" in line]
    assert len(clipped) == 1 and "throttle_command" in clipped[0] and clipped[0].startswith("[WARNING]")


def test_leaving_the_valid_domain_is_refused_with_a_message(instance):
    plant = instance(initial_altitude=20.0, initial_airspeed=120.0, initial_flight_path_angle=-0.1)
    statuses = [plant.step() for _ in range(200)]
    assert DISCARD in statuses
    assert any("below sea level" in line for line in plant.log)
    assert plant.get("altitude")[0] >= 0.0


def test_failed_initialization_is_logged_and_steps_refused(instance):
    plant = instance(initial_altitude=-5.0)
    assert any("[ERROR]" in line and "altitude" in line for line in plant.log)
    assert plant.step() == DISCARD


COMPUTED = [v.name for v in variables(MODEL) if v.causality in ("output", "calculatedParameter") and v.type == "Real"]


def _trimmed(plant) -> bool:
    return plant.slave.getBoolean([plant.vr["trimmed"]])[0]


@pytest.mark.parametrize(
    ("parameters", "message"),
    [({"initial_airspeed": 230.0}, "trim throttle"), ({"initial_altitude": -5.0}, "initial_altitude")],
    ids=["no trim", "out of range"],
)
def test_a_failed_start_reads_nan_and_trimmed_false(plant_fmu, parameters, message):
    """Issue 13 §2: a failed trim must not look like a trim. Before, trim_throttle read 0.8103 (the
    default trim's) after the trim at 230 m/s had failed."""
    plant = Instance(plant_fmu, "plant")
    try:
        plant.slave.setupExperiment(startTime=0.0)
        plant.slave.enterInitializationMode()
        assert _trimmed(plant) and all(math.isfinite(x) for x in plant.get(*COMPUTED))
        plant.set(**parameters)
        assert not _trimmed(plant)  # already in initialization mode, as a master reads it there
        assert all(math.isnan(x) for x in plant.get(*COMPUTED))
        plant.slave.exitInitializationMode()
        assert any("[ERROR]" in line and message in line for line in plant.log)
        assert not _trimmed(plant)
        assert all(math.isnan(x) for x in plant.get(*COMPUTED))
        assert plant.step() == DISCARD
        failed = plant.slave.serializeFMUstate(plant.slave.getFMUstate())
        # a good instance given the failed state reads as failed; its own state brings it back
        good = Instance(plant_fmu, "good").initialize()
        try:
            flying = good.slave.serializeFMUstate(good.slave.getFMUstate())
            expected = good.get(*COMPUTED)
            good.slave.setFMUstate(good.slave.deSerializeFMUstate(failed))
            assert not _trimmed(good) and all(math.isnan(x) for x in good.get(*COMPUTED))
            good.slave.setFMUstate(good.slave.deSerializeFMUstate(flying))
            assert _trimmed(good) and good.get(*COMPUTED) == expected
        finally:
            good.close()
        plant.slave.reset()
        plant.initialize()
        assert _trimmed(plant) and plant.get(*COMPUTED) == expected
    finally:
        plant.close()


def test_reset_gives_a_fresh_start(instance):
    plant = instance()
    fresh = plant.get("altitude", "true_airspeed", "throttle_command")
    plant.set(throttle_command=1.0)
    for _ in range(100):
        plant.step()
    plant.slave.reset()
    plant.initialize()
    assert plant.get("altitude", "true_airspeed", "throttle_command") == fresh


@pytest.mark.parametrize("serialize", [False, True])
def test_saved_state_continues_bit_for_bit(instance, serialize):
    plant = instance(fuel_burn=True)
    names = [v.name for v in variables(MODEL, "output") if v.type == "Real"]
    plant.set(throttle_command=0.95)
    for _ in range(50):
        plant.step()
    state = plant.slave.getFMUstate()
    if serialize:
        state = plant.slave.deSerializeFMUstate(plant.slave.serializeFMUstate(state))
    t0 = plant.time
    plant.set(elevator_command=-0.02)
    for _ in range(100):
        plant.step()
    uninterrupted = plant.get(*names)
    plant.set(elevator_command=0.05)  # disturb, then go back
    for _ in range(30):
        plant.step()
    plant.slave.setFMUstate(state)
    plant.time = t0
    plant.set(elevator_command=-0.02)
    for _ in range(100):
        plant.step()
    assert plant.get(*names) == uninterrupted


def test_fixed_parameter_set_after_initialization_is_ignored_with_an_error(instance):
    plant = instance()
    plant.set(initial_altitude=3000.0)
    assert any("[ERROR]" in line and "initial_altitude" in line for line in plant.log)
    assert plant.get("initial_altitude") == [7000.0]
    assert plant.step() == 0


@pytest.mark.parametrize("engines", [2, 1])
def test_published_climb_figures_through_the_fmu(instance, engines):
    """The FMU trimmed at the in-process best sea-level climb (6033 kg) needs full throttle and holds
    that climb rate; the in-process figure is checked against the published one in
    tests/unit/test_performance.py (bound: the calibration target, 5 % / 10 %)."""
    from dataclasses import replace

    from citation_plant import CITATION_II
    from tecs_cosim.calibration import GROSS_MASS, TARGETS
    from tecs_cosim.plant_performance import best_climb
    from tecs_cosim.plant_python import PythonModelPlant

    data = replace(CITATION_II, engines_operating=engines)
    climb = best_climb(PythonModelPlant(data), 0.0, GROSS_MASS, data.max_operating_mach)
    target = TARGETS[0] if engines == 2 else TARGETS[3]
    assert abs(climb.climb_rate - target.published) <= target.tolerance
    plant = instance(
        initial_altitude=0.0,
        initial_airspeed=climb.true_airspeed,
        initial_mass=GROSS_MASS,
        initial_flight_path_angle=math.asin(climb.climb_rate / climb.true_airspeed),
        engines_operating=engines,
    )
    # the same model in and out of the FMU: its trim solver's tolerance, not a modelling margin
    assert plant.get("trim_throttle")[0] == pytest.approx(1.0, abs=1e-6)
    assert plant.get("climb_rate")[0] == pytest.approx(climb.climb_rate, rel=1e-9)
    for _ in range(50):  # 1 s at the trim commands
        assert plant.step() == 0
    rate, speed = plant.get("climb_rate", "true_airspeed")
    # The climb thins the air: about 0.0013 (m/s)/m at sea level over the 17 m climbed, 0.02 m/s;
    # 0.05 m/s leaves twice that.
    assert rate == pytest.approx(climb.climb_rate, abs=0.05)
    assert speed == pytest.approx(climb.true_airspeed, abs=0.05)


def test_engines_operating_other_than_two_or_one_refuses_to_start(instance):
    plant = instance(engines_operating=3)
    assert plant.step() == DISCARD
    assert any("engines_operating = 3" in line for line in plant.log), plant.log


def test_engine_failure_in_flight_through_the_fmu(instance):
    """One engine fails at the communication point nearest engine_failure_time: the flight from there
    is the in-process one with fail_engine() at that step (the run-down, the windmilling and the
    rudder trim drag included), it is logged once, and a state saved before the failure flies it
    again after a restore."""
    plant = instance(engine_failure_time=0.5)
    reference = Aircraft()
    names = list(reference.outputs())
    trim = reference.trim_point
    saved = None
    for k in range(200):  # 4 s at the trim commands; the step from 0.5 s flies one engine
        if k == 10:
            saved = plant.slave.getFMUstate(), plant.time
        if k == 25:
            assert reference.fail_engine()
        assert plant.step() == 0
        reference.step(0.02, trim.elevator, trim.throttle)
        assert plant.get(*names) == list(reference.outputs().values())
    assert reference.data.engines_operating == 1
    assert sum("one engine failed" in line for line in plant.log) == 1, plant.log
    after = plant.get(*names)
    plant.slave.setFMUstate(saved[0])
    plant.time = saved[1]
    for _ in range(190):
        assert plant.step() == 0
    assert plant.get(*names) == after


def test_no_engine_failure_by_default(instance):
    plant = instance()
    reference = Aircraft()
    for _ in range(100):
        assert plant.step() == 0
        reference.step(0.02, reference.trim_point.elevator, reference.trim_point.throttle)
    assert plant.get("max_thrust") == [reference.outputs()["max_thrust"]]


@pytest.mark.parametrize(
    "engines",
    [
        2,
        pytest.param(
            1, marks=pytest.mark.xfail(strict=True, reason="one-engine ceiling (50 ft/min) 6698 m, published 7681 m")
        ),
    ],
)
def test_published_ceiling_through_the_fmu(instance, engines):
    """At the in-process service ceiling (the best climb speed's climb rate falls to 100 ft/min with
    both engines, to 50 ft/min with one; 6033 kg) the FMU trims at full throttle; that ceiling is
    within its calibration target (300 m / 500 m) of the published one."""
    from tecs_cosim.calibration import TARGETS

    rate = SERVICE_CEILING_CLIMB_RATE if engines == 2 else ONE_ENGINE_SERVICE_CEILING_CLIMB_RATE
    ceiling, throttle = _ceiling_through_the_fmu(instance, engines, rate)
    # the ceiling's root search stops within 1 m: 1 m of height is 5e-4 of throttle there
    assert throttle == pytest.approx(1.0, abs=1e-3)
    target = TARGETS[1] if engines == 2 else TARGETS[4]
    assert abs(ceiling - target.published) <= target.tolerance


def test_one_engine_absolute_ceiling_through_the_fmu_is_below_the_target(instance):
    """The FMU flies level at full throttle at the in-process one-engine absolute ceiling (0 ft/min,
    6033 kg), and that ceiling (measured 7062 m) is still below the published one-engine ceiling less
    its tolerance (7681 - 500 m): no climb-rate definition meets the target at P1's gross weight."""
    from tecs_cosim.calibration import TARGETS

    ceiling, throttle = _ceiling_through_the_fmu(instance, 1, 0.0)
    # the ceiling's root search stops within 1 m: 1 m of height is 5e-4 of throttle there
    assert throttle == pytest.approx(1.0, abs=1e-3)
    assert ceiling < TARGETS[4].published - TARGETS[4].tolerance, ceiling


def _ceiling_through_the_fmu(instance, engines, rate):
    """(in-process ceiling [m], the FMU's trim throttle there) at 6033 kg, with `engines` engines,
    where the best climb speed gives the climb rate `rate` [m/s]."""
    from dataclasses import replace

    from citation_plant import CITATION_II
    from tecs_cosim.calibration import GROSS_MASS
    from tecs_cosim.plant_performance import best_climb, service_ceiling
    from tecs_cosim.plant_python import PythonModelPlant

    data = replace(CITATION_II, engines_operating=engines)
    model = PythonModelPlant(data)
    ceiling = service_ceiling(model, GROSS_MASS, data.max_operating_mach, climb_rate=rate)
    climb = best_climb(model, ceiling, GROSS_MASS, data.max_operating_mach)
    plant = instance(
        initial_altitude=ceiling,
        initial_airspeed=climb.true_airspeed,
        initial_mass=GROSS_MASS,
        initial_flight_path_angle=math.asin(rate / climb.true_airspeed),
        engines_operating=engines,
    )
    return ceiling, plant.get("trim_throttle")[0]


def test_published_fastest_level_flight_through_the_fmu(instance):
    """At the in-process fastest level flight (6033 kg) the FMU trims level at full throttle; that
    speed is within 3 % of the published cruise speed."""
    from citation_plant import CITATION_II
    from tecs_cosim.calibration import GROSS_MASS, TARGETS
    from tecs_cosim.plant_performance import fastest_level_flight
    from tecs_cosim.plant_python import PythonModelPlant

    altitude, speed = fastest_level_flight(
        PythonModelPlant(CITATION_II), GROSS_MASS, CITATION_II.max_mach, CITATION_II.min_airspeed
    )
    plant = instance(initial_altitude=altitude, initial_airspeed=speed, initial_mass=GROSS_MASS)
    # the speed's root search stops within 1e-4 m/s, the altitude's golden section within metres:
    # headroom for both in the trim throttle at full thrust
    assert plant.get("trim_throttle")[0] == pytest.approx(1.0, abs=1e-3)
    assert abs(speed - TARGETS[2].published) <= TARGETS[2].tolerance
