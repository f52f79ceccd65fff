"""The JSBSim plant FMU flown by the Citation's autopilot: the airspeed-step package with the
aircraft component replaced by JSBSimAircraft.fmu at a trim point of each jet (the global5000 at
7000 m, 200 m/s, 32 t, the 737 at 7000 m, 210 m/s, 48 t; the step +2 m/s from there), through
`tecs-cosim run --replace --trim`.

Only "runs to the end without an FMU error" is asserted: the autopilot flies them with the
Citation's gain schedule and airframe data, which do not suit these airframes (the jets' own
profiles fly the scenarios `<jet>-airspeed-step` and `<jet>-altitude-step` within the paper's
requirements: test_scenarios.py). The requirement figures are printed."""

import json
import subprocess
import sys

import pytest

CASES = {"global5000": (32000.0, 200.0), "737": (48000.0, 210.0)}  # mass [kg], airspeed [m/s] at 7000 m


@pytest.mark.parametrize("jet", sorted(CASES))
def test_autopilot_flies_a_jsbsim_jet_to_the_end_of_the_airspeed_step(fmu_dir, tmp_path, jet):
    mass, airspeed = CASES[jet]
    out = tmp_path / "results"
    run = subprocess.run(
        [
            *(sys.executable, "-m", "tecs_cosim.cli", "run", "airspeed-step", "--dist", str(fmu_dir)),
            *("--replace", f"aircraft={fmu_dir / 'JSBSimAircraft.fmu'}", "--set-string", f"aircraft.aircraft={jet}"),
            *("--trim", f"altitude=7000,airspeed={airspeed},mass={mass}", "--out", str(out)),
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    print(f"\n{jet}, {mass:.0f} kg, {airspeed} m/s:\n{run.stdout}{run.stderr}")
    summary = json.loads((out / "airspeed-step.json").read_text())
    for requirement in summary["requirements"]:
        print(requirement)
    assert summary["complete"] and not summary["stopped_by"], run.stderr
    assert run.returncode in (0, 1), run.stderr  # 1: a requirement failed, expected with this schedule
    assert "error:" not in run.stderr
