"""Aircraft profiles: the Citation's states the law's defaults, a bad profile is refused, and two
TecsController FMUs built with different profiles fly their own data in one process (they share
the autopilot's modules, never their resources)."""

import json
from dataclasses import fields

import pytest
from fmi_instance import Instance

from tecs_autopilot import AircraftProfile, Autopilot, Limits, SensorLimits, TecsGains
from tecs_autopilot.signals import FAULT_BIT, PHYSICAL_RANGES
from tecs_cosim.build import build_autopilot
from tecs_cosim.cli import main
from tecs_cosim.closed_loop import PROFILE_PATH
from tecs_cosim.contract import variables

CITATION = json.loads(PROFILE_PATH.read_text())
TRIM = dict(  # a level trim at 7000 m of a heavy airframe (the measured inputs)
    altitude=7000.0,
    true_airspeed=168.6,
    flight_path_angle=0.0,
    airspeed_rate=0.0,
    pitch_angle=0.03,
    pitch_rate=0.0,
    mach=0.54,
    mass=150000.0,
    thrust=100000.0,
    max_thrust=200000.0,
    elevator=0.0,
    throttle=0.5,
)


def test_the_citation_profile_states_the_laws_defaults():
    """In-process flights on Limits() and SensorLimits() fly what the Citation's FMU flies."""
    profile = AircraftProfile(CITATION)
    defaults = {f.name: getattr(Limits(), f.name) for f in fields(Limits)}
    defaults |= {f.name: getattr(SensorLimits(), f.name) for f in fields(SensorLimits)}
    assert profile.parameters and all(defaults[n] == v for n, v in profile.parameters.items())
    assert profile.physical_ranges == PHYSICAL_RANGES
    starts = {v.name: v.start for v in variables("TecsController", "parameter")}
    assert all(starts[n] == v for n, v in profile.parameters.items())


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"format": "schedule"}, "not an aircraft profile"),
        ({"parameters": {"k_tp": -0.5}}, "not autopilot parameters"),
        ({"physical_ranges": {"mass": [2e5, 1.0]}}, "low end must be below"),
        ({"reference_mass": 9000.0}, "outside mass_range"),
        ({"altitudes": [0.0]}, "at least two points"),
        ({"gains": {}}, "missing or malformed"),
    ],
)
def test_a_bad_profile_is_refused(change, message):
    with pytest.raises(ValueError, match=message):
        AircraftProfile({**CITATION, **change})


def test_build_autopilot_refuses_a_parameter_outside_the_contract(tmp_path):
    profile = tmp_path / "bad.json"
    profile.write_text(json.dumps({**CITATION, "parameters": {"max_operating_mach": 1.5}}))
    with pytest.raises(ValueError, match="max_operating_mach = 1.5 is outside its valid range"):
        build_autopilot(profile, tmp_path)
    assert main(["build-autopilot", "--profile", str(profile), "--dest", str(tmp_path)]) == 2


def test_the_physical_ranges_are_the_profiles():
    """A 150 t measurement is outside the Citation's physical range of mass, inside a heavy
    airframe's: the one autopilot holds its commands, the other flies."""
    from tecs_autopilot import Measurement, Setpoint

    heavy = AircraftProfile({**CITATION, "physical_ranges": {"mass": [1.0, 4e5], "max_thrust": [1.0, 1e7]}})
    m = Measurement(**TRIM)
    citation = Autopilot(AircraftProfile(CITATION).schedule, TecsGains(), Limits())
    other = Autopilot(heavy.schedule, TecsGains(), Limits(), physical_ranges=heavy.physical_ranges)
    citation.update(0.02, Setpoint(7000.0, 168.6), m)
    other.update(0.02, Setpoint(7000.0, 168.6), m)
    assert citation.diagnostics.sensor_fault == FAULT_BIT["mass"] and citation.diagnostics.holding
    assert other.diagnostics.sensor_fault == 0 and not other.diagnostics.holding


@pytest.fixture(scope="module")
def heavy_autopilot(tmp_path_factory):
    dest = tmp_path_factory.mktemp("heavy")
    profile = dest / "heavy.json"
    table = {
        **CITATION,
        "name": "heavy",
        "parameters": {**CITATION["parameters"], "max_operating_mach": 0.82},
        "physical_ranges": {"mass": [1.0, 4e5], "thrust": [-1e4, 1e7], "max_thrust": [1.0, 1e7]},
    }
    profile.write_text(json.dumps(table))
    assert main(["build-autopilot", "--profile", str(profile), "--dest", str(dest)]) == 0
    return dest / "TecsController.fmu"


def test_two_profiles_in_one_process_fly_their_own_data(fmu_dir, heavy_autopilot):
    citation = Instance(fmu_dir / "TecsController.fmu", "citation")
    heavy = Instance(heavy_autopilot, "heavy")
    again = Instance(fmu_dir / "TecsController.fmu", "citation-again")  # after the heavy one was loaded
    try:
        for instance in (citation, heavy, again):
            instance.initialize(**TRIM)
            assert instance.step() == 0
        assert citation.get("max_operating_mach") == again.get("max_operating_mach") == [0.72]
        assert heavy.get("max_operating_mach") == [0.82]
        fault = citation.md.modelVariables[[v.name for v in citation.md.modelVariables].index("sensor_fault")]
        assert citation.slave.getInteger([fault.valueReference]) == [FAULT_BIT["mass"]]  # 150 t: outside
        assert heavy.slave.getInteger([fault.valueReference]) == [0]
    finally:
        for instance in (citation, heavy, again):
            instance.close()
