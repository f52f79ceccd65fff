"""Swappability: a different plant FMU that meets the plant's contract replaces Aircraft3DoF in the
SSP, and the TECS autopilot still flies it to its setpoints."""

import zipfile
from pathlib import Path

import numpy as np
from pythonfmu import FmuBuilder

from tecs_cosim.runner import Runner

SUBSTITUTE = Path(__file__).parent / "substitutes" / "point_mass_plant.py"


def test_tecs_flies_a_substitute_plant_to_its_setpoints(fmu_dir, tmp_path):
    plant = FmuBuilder.build_FMU(SUBSTITUTE, dest=tmp_path)
    swapped = tmp_path / "swapped.ssp"
    with zipfile.ZipFile(fmu_dir / "airspeed-step.ssp") as zin, zipfile.ZipFile(swapped, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                data = data.replace(b"resources/Aircraft3DoF.fmu", b"resources/PointMassPlant.fmu")
            if item.filename != "resources/Aircraft3DoF.fmu":
                zout.writestr(item, data)
        zout.write(plant, "resources/PointMassPlant.fmu")
    # The SSD still declares all the Aircraft3DoF outputs as connectors; only those connected
    # must exist in the substitute, and every connection is checked against it.
    result = Runner(swapped).run(300.0)
    assert result.complete, result.error
    h, v = result["aircraft.altitude"], result["aircraft.true_airspeed"]
    target = result["setpoints.airspeed_setpoint"][-1]
    print(
        f"\nsubstitute plant: airspeed {v[0]:.2f} -> {v[-1]:.2f} m/s (setpoint {target:.2f}), "
        f"worst altitude deviation {np.abs(h - h[0]).max():.2f} m"
    )
    assert abs(v[-1] - target) < 0.1
    assert np.abs(h - h[0]).max() < 5.0
    assert abs(h[-1] - h[0]) < 0.5
