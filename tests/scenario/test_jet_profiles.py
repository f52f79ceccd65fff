"""The committed aircraft profiles of the JSBSim jets: the autopilot built from each flies the
paper's two steps at a reference point of its jet (7000 m; the global5000 at 200 m/s and 32 t,
the 737 at 210 m/s and 48 t) within the paper's requirements, through the runner, with
JSBSimAircraft.fmu in place of Aircraft3DoF.

Measured: +2 m/s step, worst altitude deviation 1.472 m (global5000) and 1.391 m (737); +10 m
step, worst airspeed deviation 0.0223 and 0.0207 m/s. Bounds: the paper's, 1.6 m and 0.2 m/s."""

import shutil
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

from tecs_cosim.build import build_autopilot
from tecs_cosim.closed_loop import PROFILE_PATH
from tecs_cosim.runner import Runner
from tecs_cosim.scenarios import SCENARIOS
from tecs_cosim.ssp import pack, parameter_values, to_text

JETS = {"global5000": (32000.0, 200.0), "737": (48000.0, 210.0)}  # mass [kg], true airspeed [m/s] at 7000 m
STEPS = {"airspeed-step": ("airspeed_value_1", 2.0), "altitude-step": ("altitude_value_1", 10.0)}
_NS = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}


def _jet_package(name: str, dist: Path, jet: str, dest: Path) -> Path:
    """The scenario's package from `dist` with JSBSimAircraft flying `jet` at its reference trim and
    the setpoints moved with it (the step kept)."""
    mass, airspeed = JETS[jet]
    aircraft = {"aircraft": jet, "initial_altitude": 7000.0, "initial_airspeed": airspeed, "initial_mass": mass}
    variable, step = STEPS[name]
    moved = {"altitude_initial": 7000.0, "airspeed_initial": airspeed}
    moved[variable] = (7000.0 if variable.startswith("altitude") else airspeed) + step
    package = dest / f"{name}.ssp"  # the name selects the scenario's requirements
    with zipfile.ZipFile(dist / f"{name}.ssp") as zin, zipfile.ZipFile(package, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                data = data.replace(b"resources/Aircraft3DoF.fmu", b"resources/JSBSimAircraft.fmu")
            elif item.filename == f"resources/{name}/aircraft.ssv":
                data = to_text(parameter_values(name, "JSBSimAircraft", aircraft)).encode()
            elif item.filename == f"resources/{name}/setpoints.ssv":
                root = ET.fromstring(data.decode())
                values = {
                    p.get("name"): float(p.find("ssv:Real", _NS).get("value"))
                    for p in root.iterfind(".//ssv:Parameter", _NS)
                }
                data = to_text(parameter_values(name, "SetpointSchedule", values | moved)).encode()
            if item.filename != "resources/Aircraft3DoF.fmu":
                zout.writestr(item, data)
        zout.write(dist / "JSBSimAircraft.fmu", "resources/JSBSimAircraft.fmu")
    return package


@pytest.fixture(scope="module")
def jet_packages(fmu_dir, tmp_path_factory):
    """`jet_packages(jet)`: a folder with the two steps' packages for the jet, built once."""
    made = {}

    def make(jet):
        if jet not in made:
            dist = tmp_path_factory.mktemp(f"jet_{jet}")
            build_autopilot(PROFILE_PATH.with_name(f"{jet}.json"), dist)
            for model in ("Aircraft3DoF", "SetpointSchedule", "JSBSimAircraft"):
                shutil.copy2(fmu_dir / f"{model}.fmu", dist)
            out = dist / "jet"
            out.mkdir()
            for name in STEPS:
                _jet_package(name, pack(name, dist, dist).parent, jet, out)
            made[jet] = out
        return made[jet]

    return make


@pytest.mark.parametrize("jet", sorted(JETS))
@pytest.mark.parametrize("name", sorted(STEPS))
def test_the_jets_profile_meets_the_papers_requirements(jet_packages, jet, name):
    result = Runner(jet_packages(jet) / f"{name}.ssp").run(SCENARIOS[name].stop_time)
    assert result.complete, result.error
    requirements = SCENARIOS[name].requirements(result)
    for r in requirements:
        print(f"\n{jet} {name}: {r.name}: {r.value:.4g} {r.unit} ({r.comparison} {r.limit:.4g})")
    assert all(r.passed for r in requirements), [(r.name, r.value) for r in requirements]
    assert result["autopilot.sensor_fault"].max() == 0
