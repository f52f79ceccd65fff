"""Swappability: a different plant FMU that meets the plant's contract replaces Aircraft3DoF in the
SSP, and the TECS autopilot still flies it to its setpoints; a conventional autopilot FMU replaces
TecsController and flies the real plant."""

import zipfile
from pathlib import Path

import numpy as np
from pythonfmu import FmuBuilder

from tecs_cosim.runner import Runner

SUBSTITUTES = Path(__file__).parent / "substitutes"


def _swap(package: Path, original: str, script: Path, dest: Path) -> Path:
    """A copy of an .ssp with resources/<original>.fmu replaced by an FMU built from `script`."""
    fmu = Path(FmuBuilder.build_FMU(script, dest=dest))
    swapped = dest / f"swapped-{fmu.stem}.ssp"
    with zipfile.ZipFile(package) as zin, zipfile.ZipFile(swapped, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                data = data.replace(f"resources/{original}.fmu".encode(), f"resources/{fmu.name}".encode())
            if item.filename != f"resources/{original}.fmu":
                zout.writestr(item, data)
        zout.write(fmu, f"resources/{fmu.name}")
    return swapped


def _fly(swapped: Path, label: str):
    """Run the airspeed step of a swapped package: (altitude, airspeed, final airspeed setpoint)."""
    result = Runner(swapped).run(300.0)
    assert result.complete, result.error
    h, v = result["aircraft.altitude"], result["aircraft.true_airspeed"]
    target = result["setpoints.airspeed_setpoint"][-1]
    print(
        f"\n{label}: airspeed {v[0]:.2f} -> {v[-1]:.2f} m/s (setpoint {target:.2f}), "
        f"worst altitude deviation {np.abs(h - h[0]).max():.2f} m"
    )
    return h, v, target


def test_tecs_flies_a_substitute_plant_to_its_setpoints(fmu_dir, tmp_path):
    # The SSD still declares all the Aircraft3DoF outputs as connectors; only those connected
    # must exist in the substitute, and every connection is checked against it.
    swapped = _swap(fmu_dir / "airspeed-step.ssp", "Aircraft3DoF", SUBSTITUTES / "point_mass_plant.py", tmp_path)
    h, v, target = _fly(swapped, "substitute plant")
    assert abs(v[-1] - target) < 0.1
    assert np.abs(h - h[0]).max() < 5.0
    assert abs(h[-1] - h[0]) < 0.5


def test_a_conventional_autopilot_flies_the_real_plant(fmu_dir, tmp_path):
    swapped = _swap(
        fmu_dir / "airspeed-step.ssp", "TecsController", SUBSTITUTES / "conventional_autopilot.py", tmp_path
    )
    h, v, target = _fly(swapped, "conventional autopilot")
    assert abs(v[-1] - target) < 0.2
    assert abs(h[-1] - h[0]) < 2.0
