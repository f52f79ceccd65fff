"""The gain design that needs only the plant FMU (FMI calls only), cross-checked on Aircraft3DoF
against the in-process design of our Python model, and the autopilot built from it flown through
the runner at the paper's point.

Measured (the small grid below, on a loaded 2-core machine): the FMU-only design takes 8.5 s for
its 9 nodes and its 9 stall cells (about 10 trims each), about 0.5 s per grid point; on the full
grid (273 nodes, 63 stall cells) 101 s, 0.37 s per node with the stall table.
"""

import json
import shutil
import time
import warnings

import numpy as np
import pytest
from fmpy import read_model_description

from tecs_cosim.build import build_autopilot
from tecs_cosim.cli import main
from tecs_cosim.gain_design import MIN_GAIN_MARGIN, MIN_PHASE_MARGIN, TRIMMED, Grid, design_schedule, write_profile
from tecs_cosim.plant_fmu import FmuPlant
from tecs_cosim.plant_performance import best_climb
from tecs_cosim.plant_python import PythonModelPlant
from tecs_cosim.runner import Runner
from tecs_cosim.scenarios import SCENARIOS
from tecs_cosim.ssp import pack

GRID = Grid(
    altitudes=(5000.0, 7000.0, 9000.0),
    airspeeds=(140.0, 170.0, 200.0),  # 200 m/s is beyond the thrust available at 6000 kg: not trimmed
    stall_altitudes=(0.0, 7000.0, 14000.0),  # 14 km is above the ceiling: no level trim
    stall_masses=(5126.0, 6000.0, 6713.0),
)
MASS_RANGE = (4073.0, 6713.0)


@pytest.fixture(scope="module")
def designs(plant_fmu):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        started = time.perf_counter()
        fmu = design_schedule(FmuPlant(plant_fmu, mass_range=MASS_RANGE), GRID, "fmu-citation")
        seconds = time.perf_counter() - started
        python = design_schedule(PythonModelPlant(), GRID, "python-citation")
    print(
        f"\nFMU-only design: {seconds:.1f} s for {len(GRID.altitudes) * len(GRID.airspeeds)} nodes and the stall table"
    )
    return fmu, python


def _both_trimmed(fmu, python):
    return [
        (i, j)
        for i, row in enumerate(fmu["status"])
        for j, status in enumerate(row)
        if status == TRIMMED and python["status"][i][j] == TRIMMED
    ]


def test_fmu_only_design_agrees_with_the_in_process_design(designs):
    """Measured at the six nodes both trim, with the plant's integration (one 0.02 s substep per
    step: the actuators exact, the airframe by Heun's method, second order; the FMU's pulse
    responses carry its discretization, the in-process design linearizes the continuous model):
    the throttle gains within 4.1e-8 (relative), the pitch gains within 1.3e-3 (k_p, k_i) and
    4.9e-3 (k_q), k_n within 6.2e-5, pitch crossover equal, the throttle phase margin within 4.1e-6
    deg, the pitch phase margin within 3.5e-2 deg and its gain margin within 0.16 dB. With RK4,
    the integration before (fourth order), the pitch gains agreed within 2.9e-6 and the margins
    within 1.7e-4 deg and 9.6e-5 dB: the pitch loop's crossover, a few rad/s, is where a second-order
    step of 0.02 s moves the response by some tenths of a percent (its relative frequency error
    goes as (h omega)^2), and nowhere do the requirements resolve it (the plant README's
    integration table). Bounds: ten times the measured figures, rounded up."""
    fmu, python = designs
    nodes = _both_trimmed(fmu, python)
    assert len(nodes) == 6, fmu["status"]  # the 200 m/s column needs a throttle above 1: the FMU does not trim
    worst = {}
    for name in fmu["gains"]:
        worst[name] = max(abs(fmu["gains"][name][i][j] / python["gains"][name][i][j] - 1.0) for i, j in nodes)
    for name in ("pitch_crossover", "throttle_phase_margin", "pitch_phase_margin", "pitch_gain_margin"):
        worst[name] = max(abs(fmu["achieved"][name][i][j] - python["achieved"][name][i][j]) for i, j in nodes)
    print("\n" + "\n".join(f"{name}: {value:.2e}" for name, value in worst.items()))
    # the docstring's bounds, ten times the measured, rounded up (relative; measured 6.2e-5, 4.1e-8,
    # 4.0e-8, 1.3e-3, 1.3e-3, 4.9e-3)
    assert worst["pitch_gain"] < 7e-4  # k_n
    bounds = {"throttle_kp": 5e-7, "throttle_ki": 5e-7, "pitch_kp": 2e-2, "pitch_ki": 2e-2, "pitch_kq": 5e-2}
    for name, bound in bounds.items():
        assert worst[name] < bound, name
    assert worst["pitch_crossover"] < 1e-9  # [rad/s] measured equal
    assert worst["throttle_phase_margin"] < 5e-5 and worst["pitch_phase_margin"] < 0.4  # [deg] measured 4.1e-6, 3.5e-2
    assert worst["pitch_gain_margin"] < 2.0  # [dB] measured 0.16
    for i, j in nodes:  # and the FMU-only design keeps the design's own margins
        assert fmu["achieved"]["pitch_phase_margin"][i][j] >= MIN_PHASE_MARGIN
        assert fmu["achieved"]["pitch_gain_margin"][i][j] >= MIN_GAIN_MARGIN


def test_points_the_fmu_cannot_trim_are_reported_and_take_the_nearest_gains(designs):
    fmu, _ = designs
    for i, row in enumerate(fmu["status"]):
        assert row[2].startswith("not trimmed (") and "trim throttle" in row[2], row[2]
        for name, table in fmu["gains"].items():
            assert table[i][2] == table[i][1], name  # the nearest designed speed of the altitude


def test_stall_speed_is_the_lowest_level_trim(designs):
    """The FMU's lowest level trim lies above the CL_max stall speed by what the plant's own Newton
    trim cannot reach (it diverges within 2-5 % of the stall): measured 1.040-1.042 at 0 and
    7000 m. Bound: 1.0 to 1.06 (the measured figure plus 0.02). At 14 km no level trim exists: carried
    up by the ISA density ratio."""
    fmu, python = designs
    ratios = []
    for k, mass in enumerate(GRID.stall_masses):
        for n, altitude in enumerate(GRID.stall_altitudes):
            status = fmu["stall"]["status"][k][n]
            if altitude < 10000.0:
                assert status == "found", (mass, altitude, status)
                ratios.append(fmu["stall"]["speeds"][k][n] / python["stall"]["speeds"][k][n])
    print(f"\nFMU lowest trim / CL_max stall speed: {min(ratios):.3f} .. {max(ratios):.3f}")
    # the docstring's bound, the measured 1.040-1.042 plus 0.02 (measured 1.039-1.042 here)
    assert min(ratios) >= 1.0 and max(ratios) <= 1.06
    statuses = [row[2] for row in fmu["stall"]["status"][1:]]
    assert all(s.startswith("from 7000 m by the ISA density ratio") for s in statuses), statuses


@pytest.fixture(scope="module")
def fmu_profile_dist(designs, fmu_dir, tmp_path_factory):
    """A dist folder with the autopilot built from the FMU-only profile and the scenario packages."""
    dist = tmp_path_factory.mktemp("fmu_profile_dist")
    profile = dist / "fmu-citation.json"
    write_profile(designs[0], profile)
    build_autopilot(profile, dist)
    for model in ("Aircraft3DoF", "SetpointSchedule"):
        shutil.copy2(fmu_dir / f"{model}.fmu", dist)
    for name in ("airspeed-step", "altitude-step"):
        pack(name, dist, dist)
    return dist


@pytest.mark.parametrize("name", ["airspeed-step", "altitude-step"])
def test_autopilot_from_the_fmu_only_design_meets_the_papers_requirements(fmu_profile_dist, name):
    result = Runner(fmu_profile_dist / f"{name}.ssp").run(SCENARIOS[name].stop_time)
    assert result.complete, result.error
    requirements = SCENARIOS[name].requirements(result)
    for r in requirements:
        print(f"\n{name}: {r.name}: {r.value:.4g} {r.unit} ({r.comparison} {r.limit:.4g})")
    assert all(r.passed for r in requirements), [(r.name, r.value) for r in requirements]


def test_the_built_autopilot_says_which_profile(fmu_profile_dist, fmu_dir):
    built = read_model_description(str(fmu_profile_dist / "TecsController.fmu"))
    default = read_model_description(str(fmu_dir / "TecsController.fmu"))
    assert "aircraft profile 'fmu-citation'" in built.description
    assert "aircraft profile 'citation2'" in default.description
    assert built.guid != default.guid
    assert [v.name for v in built.modelVariables] == [v.name for v in default.modelVariables]


def test_design_gains_command_on_a_plant_fmu(plant_fmu, tmp_path, capsys):
    out = tmp_path / "tiny.json"
    code = main(
        [
            "design-gains",
            "--plant",
            str(plant_fmu),
            "--grid",
            "altitudes=7000,8000",
            "--grid",
            "airspeeds=160,250",
            "--grid",
            "stall_altitudes=0,7000",
            "--set",
            "fuel_burn=false",  # read as the FMU's Boolean
            "--limit",
            "max_operating_mach=0.7",
            "--out",
            str(out),
        ]
    )
    text = capsys.readouterr().out
    assert code == 0, text
    assert "250.0 m/s: not trimmed" in text and "pitch_phase_margin: worst" in text
    profile = json.loads(out.read_text())
    assert profile["name"] == "tiny" and profile["parameters"]["max_operating_mach"] == 0.7
    assert profile["reference_mass"] == 6000.0  # the FMU's initial_mass start value
    assert np.shape(profile["gains"]["pitch_gain"]) == (2, 2)


# Measured: the FMU's full-throttle climb rate within 1.3e-5 m/s of the model's at these points (its
# secant iteration stops within 1e-6 of throttle 1), in 4 to 6 trims each; the bound is 8 x that.
CLIMB_RATE_TOLERANCE = 1e-4  # [m/s]


@pytest.mark.parametrize(
    ("altitude", "airspeed", "mass"),
    [(0.0, 100.0, 6000.0), (3000.0, 120.0, 5000.0), (11000.0, 160.0, 6713.0), (13000.0, 200.0, 6713.0)],
)
def test_full_throttle_climb_of_the_fmu_is_the_models(plant_fmu, altitude, airspeed, mass):
    """The climb design's query through FMI calls only (the flight path angle at which the FMU's
    trim needs full throttle) gives the Python model's steady climb, descents included."""
    fmu = FmuPlant(plant_fmu)
    try:
        got = fmu.climb_rate(altitude, airspeed, mass)
    finally:
        fmu.close()
    assert got == pytest.approx(PythonModelPlant().climb_rate(altitude, airspeed, mass), abs=CLIMB_RATE_TOLERANCE)


def test_no_steady_flight_is_minus_infinity_through_the_fmu(plant_fmu):
    fmu = FmuPlant(plant_fmu)
    try:
        assert fmu.climb_rate(7000.0, 60.0, 6000.0) == -np.inf  # below the stall: no trim at all
    finally:
        fmu.close()


def test_best_climb_through_the_fmu_is_the_models(plant_fmu):
    """Measured at 7000 m, 6000 kg: best-climb speed 6.2e-5 m/s and climb rate 3.9e-6 m/s from the
    model's (419 trims); bounds 0.01 m/s and 1e-4 m/s. The FMU's own stall speed (the lowest trim,
    76.1 m/s, against the model's CL_max figure 73.2 m/s) only bounds the search."""
    fmu = FmuPlant(plant_fmu)
    try:
        got = best_climb(fmu, 7000.0, 6000.0, 0.72)
    finally:
        fmu.close()
    want = best_climb(PythonModelPlant(), 7000.0, 6000.0, 0.72)
    # measured 6.2e-5 m/s (the docstring); 1e-3 m/s is 16x that (was 0.01)
    assert got.true_airspeed == pytest.approx(want.true_airspeed, abs=1e-3)
    assert got.climb_rate == pytest.approx(want.climb_rate, abs=CLIMB_RATE_TOLERANCE)


@pytest.mark.parametrize("jet", ["global5000", "737"])
def test_the_jets_fast_law_is_the_design_on_their_fmu(fmu_dir, jet):
    """The committed `fast_law` of each jet's profile is what `design-gains --plant ... --fast-law-at`
    designs on JSBSimAircraft.fmu at its reference point (7000 m; 200 m/s, 210 m/s), and keeps the
    design's margins."""
    from tecs_cosim.build import profile_path
    from tecs_cosim.fast_law_design import design_fast_law

    committed = json.loads(profile_path(jet).read_text())
    at = committed["fast_law"]["designed_at"]
    plant = FmuPlant(fmu_dir / "JSBSimAircraft.fmu", {"aircraft": jet}, reference_mass=committed["reference_mass"])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            designed = design_fast_law(plant, at["altitude"], at["true_airspeed"])
    finally:
        plant.close()
    assert at["mass"] == committed["reference_mass"]
    for name in ("k_tp", "k_ti", "k_ep", "k_ei", "k_h", "k_v", "prefilter_frequency"):
        # round-off headroom: the committed profile is this design's output (measured identical)
        assert committed["fast_law"][name] == pytest.approx(designed[name], rel=1e-9), name
    achieved, targets = designed["achieved"], designed["targets"]
    for loop in ("energy", "distribution", "distribution_reserve"):
        assert achieved[f"{loop}_phase_margin_deg"] >= targets["min_phase_margin_deg"], loop
        gain_margin = achieved[f"{loop}_gain_margin_db"]
        assert gain_margin is None or gain_margin >= targets["min_gain_margin_db"], loop
