"""The in-process engine (`tecs_cosim.in_process`, a campaign's `engine = "python"`) flies every run
bit for bit as `tecs-cosim run` flies it through FMI: every value at every step, the log, the error
and how the run ended, over runs of both laws, a hostile flight, an engine failure, a refused trim,
a parameter the runner refuses, an FMU error mid-run, and a run it hands back to FMI (a message with
a `%`, which fmpy's logger proxy formats)."""

from pathlib import Path

import pytest

from tecs_cosim import in_process
from tecs_cosim.campaign import flight
from tecs_cosim.campaign.flight import fly, release_kept, run_case
from tecs_cosim.campaign.hostile import PACKAGE
from tecs_cosim.campaign.run import engine_of
from tecs_cosim.campaign.spec import Campaign, CampaignError
from tecs_cosim.flight_properties import FlightCase
from tecs_cosim.runner import Instances, RunError, Runner

STEP = 0.02  # [s]
REGRESSIONS = Path(__file__).parent.parent / "property" / "regressions"
HOSTILE = FlightCase.from_json((REGRESSIONS / "resilience-descent-below-the-floor-203.json").read_text())
FAST_LAW = {"autopilot.law": "compensator-prefilter"}
OTHER_POINT = {"aircraft.initial_altitude": 3000.0, "aircraft.initial_mass": 5000.0, "autopilot.k_ecp": 0.8}
NO_TRIM = {"aircraft.initial_altitude": 12000.0, "aircraft.initial_airspeed": 205.0}
BELOW_SEA_LEVEL = {
    "aircraft.initial_altitude": 200.0,
    "aircraft.initial_airspeed": 120.0,
    "setpoints.altitude_initial": -1000.0,
    "autopilot.min_altitude": -2000.0,
}
# (package, overrides, stop time [s], the outcome through FMI, in process to the end or handed to FMI)
RUNS = [
    ("airspeed-step", {}, 40.0, "complete", "in process"),
    ("altitude-step", FAST_LAW | OTHER_POINT, 40.0, "complete", "in process"),
    (PACKAGE, HOSTILE.overrides(), 150.0, "complete", "in process"),
    (PACKAGE, HOSTILE.overrides() | FAST_LAW, 150.0, "complete", "in process"),
    ("engine-failure", FAST_LAW, 50.0, "complete", "in process"),  # the failure's warning logged at 40 s
    ("airspeed-step", NO_TRIM, 40.0, "refused", "in process"),
    ("airspeed-step", {"autopilot.k_h": "fast"}, 40.0, "refused", "in process"),
    ("airspeed-step", BELOW_SEA_LEVEL, 200.0, "stopped", "in process"),
    ("airspeed-step", {"autopilot.law": "50%%"}, 2.0, "stopped", "handed to FMI"),
    ("airspeed-step", {}, 40.0, "complete", "in process"),  # after a run handed to FMI
]


def _run(function, *args, **kwargs):
    try:
        return function(*args, **kwargs)
    except RunError as error:
        return error


def _alone(ssp, overrides: dict, stop: float, engine: str):
    return Runner(ssp, overrides).run(stop, STEP, engine=engine)


def _same(a, b) -> str:
    """'' if the two outcomes are the same bit for bit, else what differs."""
    if type(a) is not type(b):
        return f"{type(a).__name__} against {type(b).__name__}"
    if isinstance(a, RunError):
        return "" if str(a) == str(b) else f"{a} against {b}"
    if a.names != b.names or a.values.shape != b.values.shape:
        return f"columns or rows: {a.values.shape} against {b.values.shape}"
    if a.values.tobytes() != b.values.tobytes():
        return "values"
    if (a.complete, a.error, a.stopped_by, a.log) != (b.complete, b.error, b.stopped_by, b.log):
        return f"end or log: {(a.complete, a.error, a.stopped_by)} against {(b.complete, b.error, b.stopped_by)}"
    return ""


def _outcome(result) -> str:
    return "refused" if isinstance(result, RunError) else "complete" if result.complete else "stopped"


def test_in_process_runs_are_the_fmi_runs_bit_for_bit(fmu_dir, monkeypatch):
    release_kept()
    made, fell_back = [], []
    monkeypatch.setattr(in_process.PythonSlave, "__init__", _counted(in_process.PythonSlave.__init__, made))
    run_on = Runner._run

    def watched(self, *args, **kwargs):
        try:
            return run_on(self, *args, **kwargs)
        except in_process.Fallback as error:
            fell_back.append(str(error))
            raise

    monkeypatch.setattr(Runner, "_run", watched)
    seen = []
    for package, overrides, stop, _, _ in RUNS:
        ssp = fmu_dir / f"{package}.ssp"
        before = len(fell_back)
        kept = _run(fly, ssp, overrides, stop, STEP, engine="python")  # FMUs kept between runs
        alone = _run(_alone, ssp, overrides, stop, "python")  # FMUs made for the run
        handed = len(fell_back) - before
        fmi = _run(_alone, ssp, overrides, stop, "fmi")  # what `tecs-cosim run` flies
        for result in (kept, alone):
            assert not _same(result, fmi), (package, overrides, _same(result, fmi))
        seen.append((_outcome(fmi), "handed to FMI" if handed == 2 else "in process" if handed == 0 else handed))
    assert seen == [(expected, way) for _, _, _, expected, way in RUNS]
    assert len(made) >= 3 * 2  # the FMUs were made in process (kept, and anew after the failed runs)
    assert all("logger proxy" in message for message in fell_back)


def _counted(function, calls: list):
    def counted(*args, **kwargs):
        calls.append(args[1:2])
        return function(*args, **kwargs)

    return counted


def test_a_campaign_case_is_the_same_row_with_either_engine(fmu_dir):
    release_kept()
    runs = [
        {"scenario": s, "ssp": str(fmu_dir / f"{s}.ssp"), "overrides": OTHER_POINT | FAST_LAW, "stop_time": 30.0}
        for s in ("airspeed-step", "altitude-step")
    ]
    rows = {}
    for engine in ("fmi", "python", "fmi", "python"):
        row = run_case({"runs": runs, "step": STEP, "engine": engine})["row"]
        timing = {k for k in row if k.endswith("wall_time") or k == "worker"}
        rows.setdefault(engine, []).append({k: v for k, v in row.items() if k not in timing})
    assert rows["fmi"][0]["status"] == "ok"
    assert rows["fmi"][0] == rows["python"][0] == rows["fmi"][1] == rows["python"][1]
    assert {engine for _, engine in flight._KEPT} == {"fmi", "python"}


def test_an_unknown_engine_is_refused(fmu_dir):
    with pytest.raises(ValueError, match="engine 'native'"):
        Instances(Runner(fmu_dir / "airspeed-step.ssp"), "native")


def test_the_engine_comes_from_the_command_line_else_the_file_else_fmi():
    plain = {"scenarios": ["airspeed-step"], "grid": {"altitude": [3000.0]}}
    assert engine_of(Campaign.from_dict(plain)) == "fmi"
    assert engine_of(Campaign.from_dict(plain | {"engine": "python"})) == "python"
    assert engine_of(Campaign.from_dict(plain | {"engine": "python"}), "fmi") == "fmi"
    with pytest.raises(CampaignError, match="engine 'native': one of fmi, python"):
        engine_of(Campaign.from_dict(plain | {"engine": "native"}))


def test_tecs_cosim_run_with_the_in_process_engine_writes_the_fmi_run_files(fmu_dir, tmp_path):
    """`tecs-cosim run --engine python`: the exit code, the CSV and the JSON those of the FMI run."""
    from tecs_cosim.cli import main

    outcomes = {}
    for engine in ("fmi", "python"):
        out = tmp_path / engine
        args = ["run", "altitude-step", "--dist", str(fmu_dir), "--stop-time", "40", "--out", str(out)]
        code = main([*args, "--set", "autopilot.law=compensator-prefilter", "--engine", engine])
        outcomes[engine] = [code, *((out / f"altitude-step.{suffix}").read_bytes() for suffix in ("csv", "json"))]
    assert outcomes["fmi"] == outcomes["python"]
