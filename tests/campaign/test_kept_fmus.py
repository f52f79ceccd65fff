"""A worker keeps each package's FMUs between cases (one extraction per package, FMUs reset instead
of instantiated again): every run is still bit for bit the run `tecs-cosim run` makes, whatever
came before it in the process, a refused trim and an FMU error mid-run included."""

import fmpy.fmi2

import tecs_cosim.fmu_instance
import tecs_cosim.runner
from tecs_cosim.campaign import flight
from tecs_cosim.campaign.flight import fly, release_kept
from tecs_cosim.runner import RunError, Runner

STOP = 40.0  # [s]
STEP = 0.02  # [s]
PAPER_POINT = {"aircraft.initial_altitude": 7000.0, "aircraft.initial_airspeed": 168.62768279372554}
NO_TRIM = {"aircraft.initial_altitude": 12000.0, "aircraft.initial_airspeed": 205.0}  # beyond the thrust: no trim
BELOW_SEA_LEVEL = {  # the plant stops the run when the descent reaches 0 m
    "aircraft.initial_altitude": 200.0,
    "aircraft.initial_airspeed": 120.0,
    "setpoints.altitude_initial": -1000.0,
    "autopilot.min_altitude": -2000.0,
}
NOT_A_NUMBER = {"autopilot.k_h": "fast"}  # refused by the runner once the FMUs are there
OTHER_POINT = {"aircraft.initial_altitude": 3000.0, "aircraft.initial_mass": 5000.0, "autopilot.k_ecp": 0.8}


def _counting(monkeypatch, owner, name: str) -> list:
    calls = []
    original = getattr(owner, name)

    def counted(*args, **kwargs):
        calls.append(args[:1])
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, name, counted)
    return calls


def test_kept_fmus_fly_every_case_bit_equal_to_a_fresh_runner(fmu_dir, monkeypatch):
    release_kept()
    extractions = _counting(monkeypatch, tecs_cosim.runner, "extract")  # the package
    fmu_extractions = _counting(monkeypatch, tecs_cosim.fmu_instance, "extract")  # each FMU
    instantiations = _counting(monkeypatch, fmpy.fmi2.FMU2Slave, "instantiate")
    sequence = [
        ("airspeed-step", PAPER_POINT),
        ("airspeed-step", NO_TRIM),
        ("airspeed-step", OTHER_POINT),
        ("airspeed-step", NOT_A_NUMBER),
        ("airspeed-step", BELOW_SEA_LEVEL),
        ("altitude-step", OTHER_POINT),
        ("airspeed-step", OTHER_POINT),
        ("airspeed-step", PAPER_POINT),
    ]
    outcomes = []
    kept_counts = []
    for scenario, overrides in sequence:
        ssp = fmu_dir / f"{scenario}.ssp"
        before = (len(extractions) + len(fmu_extractions), len(instantiations))
        try:
            kept = fly(ssp, overrides, STOP, STEP)
        except RunError as error:
            kept = error
        kept_counts.append((len(extractions) + len(fmu_extractions) - before[0], len(instantiations) - before[1]))
        try:
            fresh = Runner(ssp, overrides).run(STOP, STEP)
        except RunError as error:
            fresh = error
        assert type(kept) is type(fresh), (scenario, overrides)
        if isinstance(fresh, RunError):
            assert str(kept) == str(fresh)
            outcomes.append("refused")
            continue
        assert kept.names == fresh.names
        assert kept.values.shape == fresh.values.shape
        assert kept.values.tobytes() == fresh.values.tobytes(), (scenario, overrides)  # bit for bit
        assert (kept.complete, kept.error, kept.stopped_by, kept.log) == (
            fresh.complete,
            fresh.error,
            fresh.stopped_by,
            fresh.log,
        )
        outcomes.append("complete" if fresh.complete else "stopped")
    assert outcomes == ["complete", "refused", "complete", "refused", "stopped", "complete", "complete", "complete"]
    # (extractions: the package and its 3 FMUs; instantiations of the 3 FMUs) made by each kept run:
    # the first run of a package makes both; after a refused or stopped run the FMUs are made anew
    # from the files already extracted; after a complete run they are reset
    assert kept_counts == [(4, 3), (0, 0), (0, 3), (0, 0), (0, 3), (4, 3), (0, 3), (0, 0)]


def test_a_rebuilt_package_is_extracted_again(fmu_dir, tmp_path):
    release_kept()
    ssp = tmp_path / "airspeed-step.ssp"
    ssp.write_bytes((fmu_dir / "airspeed-step.ssp").read_bytes())
    first = fly(ssp, PAPER_POINT, 2.0, STEP)
    kept = flight._KEPT[(str(ssp), "fmi")][1]
    assert fly(ssp, PAPER_POINT, 2.0, STEP).values.tobytes() == first.values.tobytes()
    assert flight._KEPT[(str(ssp), "fmi")][1] is kept
    ssp.write_bytes((fmu_dir / "airspeed-step.ssp").read_bytes())  # rebuilt: a new modification time
    second = fly(ssp, PAPER_POINT, 2.0, STEP)
    assert flight._KEPT[(str(ssp), "fmi")][1] is not kept and not kept.root.exists()
    assert second.values.tobytes() == first.values.tobytes()
    root = flight._KEPT[(str(ssp), "fmi")][1].root
    release_kept()
    assert not flight._KEPT and not root.exists()
