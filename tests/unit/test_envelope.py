"""The envelope protection (tecs_autopilot.envelope): the protected airspeed range, the rate of the
protection minimum fed forward, the altitude floor, and the energy rate command below the minimum
speed."""

import math

import pytest

from citation_plant import Aircraft
from tecs_autopilot import (
    EnvelopeProtection,
    GainSchedule,
    Limits,
    Measurement,
    Setpoint,
)
from tecs_autopilot.envelope import (
    FLOOR_RELEASE,
    STALL_SLOPE_SPAN,
    energy_rate_command,
    floor_protection,
    min_airspeed_rate,
    speed_limits,
)
from tecs_cosim.closed_loop import PROFILE_PATH, measurement

SCHEDULE = GainSchedule.load(PROFILE_PATH)
LIMITS = Limits()


def _measured(**changes) -> Measurement:
    return measurement(Aircraft().outputs())._replace(**changes)


def test_the_airspeed_command_stays_within_the_protected_range():
    protection = EnvelopeProtection(SCHEDULE, LIMITS)
    m = _measured()
    v_min, v_max = speed_limits(SCHEDULE, LIMITS, m.altitude, m.mass, m.true_airspeed, m.mach)
    assert v_min < m.true_airspeed < v_max
    for setpoint, expected in ((0.0, v_min), (1e3, v_max), (m.true_airspeed, m.true_airspeed)):
        envelope = protection.envelope(Setpoint(m.altitude, setpoint), m)
        assert envelope.airspeed_command == expected
        assert (envelope.min_airspeed, envelope.max_airspeed) == (v_min, v_max)
        assert not envelope.underspeed and not envelope.overspeed
    assert protection.envelope(Setpoint(-500.0, m.true_airspeed), m).altitude_command == LIMITS.min_altitude
    slow = _measured(true_airspeed=0.5 * v_min)  # Mach kept: the speed of sound halves, so does V_max
    assert protection.envelope(Setpoint(m.altitude, m.true_airspeed), slow).underspeed


def test_the_command_at_the_protection_minimum_carries_its_rate():
    protection = EnvelopeProtection(SCHEDULE, LIMITS)
    level = _measured(flight_path_angle=0.0)
    climbing = level._replace(flight_path_angle=0.1)
    # a setpoint the protection does not limit: no rate, level or climbing (the paper's law as it is)
    assert protection.envelope(Setpoint(level.altitude, level.true_airspeed), climbing).airspeed_command_rate == 0.0
    assert protection.envelope(Setpoint(level.altitude, 0.0), level).airspeed_command_rate == 0.0
    riding = protection.envelope(Setpoint(level.altitude, 0.0), climbing)
    assert riding.airspeed_command == riding.min_airspeed
    # V_min rises with altitude: the climb rate times the stall table's slope, times the margin
    h, mass, span = climbing.altitude, climbing.mass, STALL_SLOPE_SPAN
    slope = (SCHEDULE.stall_speed(h + span, mass) - SCHEDULE.stall_speed(h - span, mass)) / (2.0 * span)
    climb_rate = climbing.true_airspeed * math.sin(0.1)
    assert slope > 0.0
    # round-off: the protection's own product, in another order (measured 0; 1.4e-14 below)
    assert riding.airspeed_command_rate == pytest.approx(LIMITS.stall_margin * slope * climb_rate, rel=1e-12)
    descending = protection.envelope(Setpoint(level.altitude, 0.0), level._replace(flight_path_angle=-0.1))
    # round-off: the same rate, mirrored (measured identical)
    assert descending.airspeed_command_rate == pytest.approx(-riding.airspeed_command_rate, rel=1e-12)
    # inside a 1 km cell of the table the slope is the cell's own
    inside = (SCHEDULE.stall_speed(7600.0, mass) - SCHEDULE.stall_speed(7400.0, mass)) / 200.0
    cell = (SCHEDULE.stall_speed(8000.0, mass) - SCHEDULE.stall_speed(7000.0, mass)) / 1000.0
    # round-off of two differences of a linear table (measured 1.4e-14 relative)
    assert inside == pytest.approx(cell, rel=1e-9)
    assert min_airspeed_rate(SCHEDULE, LIMITS, 7500.0, mass, 1.0) == pytest.approx(LIMITS.stall_margin * cell, rel=1e-9)


def test_below_the_minimum_speed_a_descent_takes_no_thrust_away():
    protection = EnvelopeProtection(SCHEDULE, LIMITS)
    m = _measured()
    normal = protection.envelope(Setpoint(m.altitude, m.true_airspeed), m)
    slow = normal._replace(underspeed=True)
    assert energy_rate_command(0.01, -0.05, normal) == 0.01 - 0.05
    assert energy_rate_command(0.01, -0.05, slow) == 0.01
    assert energy_rate_command(0.01, 0.05, slow) == 0.01 + 0.05


def test_the_altitude_protection_engages_near_the_floor_only_when_the_path_is_given_away():
    lim = Limits(floor_anticipation=0.0)  # the band alone
    top = lim.min_altitude + lim.floor_band
    assert floor_protection(None, 60.0, lim, -0.02, -0.01, 150.0) == 60.0  # sinking faster than commanded
    assert floor_protection(None, 60.0, lim, -0.005, -0.01, 150.0) is None  # following the descent
    assert floor_protection(None, 0.0, lim, 0.05, 0.15, 150.0) is None  # climbing below the floor (max-climb)
    assert floor_protection(None, top + 1.0, lim, -0.1, 0.0, 150.0) is None  # above the band
    # latched: it stays engaged whatever the path does until it leaves the band by FLOOR_RELEASE
    assert floor_protection(60.0, top + FLOOR_RELEASE - 0.1, lim, 0.05, 0.0, 150.0) == 60.0
    assert floor_protection(60.0, top + FLOOR_RELEASE + 0.1, lim, 0.05, 0.0, 150.0) is None


def test_the_altitude_protection_engages_earlier_by_the_height_the_excess_descent_costs():
    """Above the band it engages once the altitude less floor_anticipation x V (gamma_c - gamma) is
    within it, and then stays engaged until the aircraft climbs FLOOR_RELEASE above where it engaged."""
    lim = Limits()
    top = lim.min_altitude + lim.floor_band
    speed, gamma_c, gamma = 190.0, -0.01, -0.05  # 7.6 m/s of descent beyond the command
    lead = lim.floor_anticipation * speed * (gamma_c - gamma)
    assert lead == pytest.approx(53.2)
    assert floor_protection(None, top + lead - 0.1, lim, gamma, gamma_c, speed) == top + lead - 0.1
    assert floor_protection(None, top + lead + 0.1, lim, gamma, gamma_c, speed) is None
    assert floor_protection(None, top + lead - 0.1, lim, gamma_c, gamma_c, speed) is None  # on the commanded path
    engaged_at = top + lead - 0.1
    assert floor_protection(engaged_at, engaged_at + FLOOR_RELEASE - 0.1, lim, 0.0, 0.0, speed) == engaged_at
    assert floor_protection(engaged_at, engaged_at + FLOOR_RELEASE + 0.1, lim, 0.0, 0.0, speed) is None
