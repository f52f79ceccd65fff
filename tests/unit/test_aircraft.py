"""The stepping plant: trimmed start, input and envelope checks, actuators, determinism."""

import math

import pytest

from citation_plant import CITATION_II, Aircraft, EnvelopeError, InputError, TrimError
from tecs_cosim.contract import variables


def test_outputs_are_exactly_the_contract_outputs():
    """All but `trimmed`, the FMU's word on whether the model could start at all."""
    names = [v.name for v in variables("Aircraft3DoF", "output") if v.name != "trimmed"]
    assert list(Aircraft().outputs()) == names


def test_held_trim_flies_level_in_process():
    aircraft = Aircraft()
    start = aircraft.outputs()
    for _ in range(6000):
        aircraft.step(0.02, aircraft.trim_point.elevator, aircraft.trim_point.throttle)
    end = aircraft.outputs()
    # trim held 120 s: measured 0.0 m and 0.0 m/s; 1e-6 is round-off headroom
    assert abs(end["altitude"] - start["altitude"]) < 1e-6
    assert abs(end["true_airspeed"] - start["true_airspeed"]) < 1e-6


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 1e6, -3.0])
def test_bad_throttle_is_refused_and_state_kept(bad):
    aircraft = Aircraft()
    before = aircraft.get_state()
    with pytest.raises(InputError, match="throttle_command"):
        aircraft.step(0.02, 0.0, bad)
    assert aircraft.get_state() == before


@pytest.mark.parametrize("bad", [math.nan, math.inf, 10.0])
def test_bad_elevator_is_refused(bad):
    aircraft = Aircraft()
    with pytest.raises(InputError, match="elevator_command"):
        aircraft.step(0.02, bad, 0.5)


@pytest.mark.parametrize("dt", [0.0, -0.02, math.nan, math.inf])
def test_bad_step_size_is_refused(dt):
    aircraft = Aircraft()
    before = aircraft.get_state()
    with pytest.raises(InputError, match="step size"):
        aircraft.step(dt, 0.0, 0.5)
    assert aircraft.get_state() == before


def test_throttle_slightly_above_one_is_clipped_and_reported_once():
    aircraft = Aircraft()
    first = aircraft.step(0.02, aircraft.trim_point.elevator, 1.02)
    second = aircraft.step(0.02, aircraft.trim_point.elevator, 1.02)
    assert len(first) == 1 and "throttle_command" in first[0] and "clipped" in first[0]
    assert second == []
    assert aircraft.throttle_command == 1.0


def test_descending_through_sea_level_is_refused():
    aircraft = Aircraft(altitude=5.0, true_airspeed=120.0, flight_path_angle=-0.1)
    with pytest.raises(EnvelopeError, match="below sea level"):
        for _ in range(500):
            aircraft.step(0.02, aircraft.trim_point.elevator, aircraft.trim_point.throttle)
    assert aircraft.outputs()["altitude"] >= 0.0


def test_leaving_the_speed_domain_is_refused():
    aircraft = Aircraft(altitude=3000.0, true_airspeed=70.0)
    with pytest.raises(EnvelopeError, match="airspeed|angle of attack"):
        for _ in range(5000):  # full nose-up elevator at idle: the aircraft stalls and slows down
            aircraft.step(0.02, CITATION_II.elevator_min, 0.0)


def test_bad_initial_conditions():
    with pytest.raises(InputError, match="altitude"):
        Aircraft(altitude=-10.0)
    with pytest.raises(InputError, match="mass"):
        Aircraft(mass=9000.0)
    with pytest.raises(InputError, match="true_airspeed"):
        Aircraft(true_airspeed=math.nan)
    with pytest.raises(TrimError):
        Aircraft(altitude=0.0, true_airspeed=35.0)


def test_elevator_servo_rate_limit_and_engine_lag():
    aircraft = Aircraft()
    trim = aircraft.trim_point
    aircraft.step(0.1, trim.elevator + math.radians(10.0), trim.throttle)
    # 10 deg asked, the servo moves at most 20 deg/s: 2 deg in 0.1 s
    assert aircraft.state[7] - trim.elevator == pytest.approx(math.radians(2.0), rel=1e-9)
    aircraft = Aircraft()
    aircraft.step(CITATION_II.engine_time_constant, trim.elevator, 1.0)
    # first-order lag: 63.2 % of the way after one time constant (the lag is integrated exactly:
    # round-off, measured 1.8e-16 relative)
    assert (aircraft.state[8] - trim.throttle) / (1.0 - trim.throttle) == pytest.approx(1 - math.exp(-1), rel=1e-12)


def test_fuel_burn_reduces_mass_and_inertia():
    aircraft = Aircraft(fuel_burn=True)
    flow = aircraft.condition.fuel_flow
    print(f"\nfuel flow at 7000 m / M 0.54 trim: {flow * 3600:.0f} kg/h")
    assert 300.0 < flow * 3600 < 700.0  # the TSFC model of docs/aircraft-data.md gives about 520 kg/h here
    for _ in range(500):
        aircraft.step(0.02, aircraft.trim_point.elevator, aircraft.trim_point.throttle)
    # the flow drifts with the mass over the 10 s: measured 2.4e-10 relative; 1e-8 leaves 40x
    assert aircraft.outputs()["mass"] == pytest.approx(6000.0 - flow * 10.0, rel=1e-8)


def test_same_inputs_same_results_bit_for_bit():
    def run():
        aircraft = Aircraft(fuel_burn=True)
        for i in range(300):
            aircraft.step(0.02, aircraft.trim_point.elevator + 0.01 * math.sin(i / 10), 0.9)
        return aircraft.get_state()

    assert run() == run()


def test_substeps_are_at_most_20_ms():
    a, b = Aircraft(), Aircraft()
    a.step(0.05, 0.0, 0.9)  # three substeps of 0.05/3 s
    for _ in range(3):
        b.step(0.05 / 3.0, 0.0, 0.9)
    # round-off: the same three substeps (measured identical)
    assert a.state == pytest.approx(b.state, rel=1e-12, abs=1e-12)


def _pulsed_flight(seconds: float = 30.0) -> list[tuple[float, float]]:
    """Altitude [m] and true airspeed [m/s] of an open-loop flight with elevator and throttle
    pulses (the short period, the phugoid and the rate-limited servo all excited)."""
    aircraft = Aircraft(fuel_burn=True)
    trim = aircraft.trim_point
    trace = []
    for i in range(round(seconds / 0.02)):
        t = i * 0.02
        elevator = trim.elevator + (math.radians(-2.0) if 1.0 <= t < 2.0 else 0.0)
        throttle = 1.0 if 5.0 <= t < 15.0 else trim.throttle
        aircraft.step(0.02, elevator, throttle)
        out = aircraft.outputs()
        trace.append((out["altitude"], out["true_airspeed"]))
    return trace


def test_integration_error_against_a_1_ms_reference(monkeypatch):
    """The plant's integration against itself on 1 ms substeps (which differs from RK4 on 1 ms
    substeps by 1.1e-5 m here): the bounds are 1 % of the finest figures the requirements judge
    (altitude within 1.6 m, airspeed within 0.2 m/s), so 16 mm and 2 mm/s (measured with the chosen
    0.02 s substep: 4.3e-3 m and 2.4e-4 m/s in this flight, most of it from the 1 s elevator
    pulse, which drives the servo into its rate limit and the airframe into its fastest motion;
    1.1e-3 m with 0.01 s; RK4 on 0.02 s, the integration before, 2.3e-3 m; in the four scenarios
    at most 7.6e-4 m and 5.0e-5 m/s)."""
    import citation_plant.dynamics as dynamics

    chosen = _pulsed_flight()
    monkeypatch.setattr(dynamics, "MAX_SUBSTEP", 0.001)
    reference = _pulsed_flight()
    assert chosen != reference  # the reference did integrate differently
    # 1 % of the requirements' 1.6 m and 0.2 m/s (docstring); measured 4.3e-3 m and 2.4e-4 m/s
    assert max(abs(a[0] - b[0]) for a, b in zip(chosen, reference, strict=True)) < 0.016
    assert max(abs(a[1] - b[1]) for a, b in zip(chosen, reference, strict=True)) < 0.002
