"""``mission.cruise_speed_limit_mps``: legs within it, and its fit from flown durations."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.mission.calibrate import cruise_speed_limit, MIN_FLIGHTS
from uav_power_estimator.core.mission.energy import (
    mission_energy, Physics, simulated_flight, UniformSpeedEnergy)
from uav_power_estimator.core.mission.plan import parse_waypoint_csv
from uav_power_estimator.core.mission.return_home import ReturnEstimator

ROOT = Path(__file__).resolve().parents[2]
PLAN = ('east_m,north_m,up_m,speed_mps,hold_s\n0,0,30,12,0\n600,0,30,12,0\n'
        '600,300,30,4,0\n0,0,30,12,0\n')


def _limited(config, limit, **mission):
    return dataclasses.replace(config, mission=dataclasses.replace(
        config.mission, cruise_speed_limit_mps=limit, **mission))


@pytest.fixture(scope='module')
def config():
    """Load the shipped Matrice 100 with no speed fraction, so speeds are as commanded."""
    loaded = load_config(ROOT / 'config' / 'dji_matrice100.yaml')
    return _limited(loaded, 0.0, speed_fraction=1.0)


def _peaks(flight):
    return [round(s.peak, 9) for s in flight.segments
            if abs(s.direction[2]) < 1e-9 and s.length_m > 1.0]


def test_a_leg_commanded_above_the_limit_flies_at_it_and_slower_legs_do_not_change(config):
    mission = parse_waypoint_csv(PLAN)
    free = simulated_flight(mission, config, Physics.of(config))
    limited = simulated_flight(mission, _limited(config, 10.0), Physics.of(config))
    assert _peaks(free) == [12.0, 4.0, 12.0]
    assert _peaks(limited) == [10.0, 4.0, 10.0]
    commanded_at_limit = simulated_flight(
        parse_waypoint_csv(PLAN.replace(',12,', ',10,')), config, Physics.of(config))
    assert limited.duration_s == pytest.approx(commanded_at_limit.duration_s, rel=1e-12)
    assert limited.duration_s > free.duration_s
    # A limit above every commanded speed changes nothing.
    above = simulated_flight(mission, _limited(config, 15.0), Physics.of(config))
    assert above.duration_s == free.duration_s


def test_the_uniform_speed_energy_keeps_the_limit_as_the_simulation_does(config):
    limited = _limited(config, 9.0)
    mission = parse_waypoint_csv(PLAN)
    physics = Physics.of(limited)
    energy = UniformSpeedEnergy(mission_energy(mission, limited, physics=physics),
                                limited.mission, physics)
    for speed in (5.0, 9.0, 11.0):
        expected = mission_energy(mission, limited, speed_mps=speed).simulated_j
        assert energy(speed) == pytest.approx(expected, rel=1e-9)
    assert energy(11.0) == pytest.approx(energy(9.0), rel=1e-12)


def test_the_return_home_flies_within_the_limit(config):
    fast = _limited(config, 0.0, return_speed_mps=12.0)
    assert ReturnEstimator(fast, Physics.of(fast)).speed_mps == 12.0
    limited = _limited(config, 10.5, return_speed_mps=12.0)
    assert ReturnEstimator(limited, Physics.of(limited)).speed_mps == 10.5


def _flights(fast_lag, *, fast=5, slow=5, reached_at=11.0):
    """
    Flights at 10 m/s that last 3 % longer than planned, and at 12 m/s that fly ``reached_at``.

    A plan's cruise lasts 1200 m over its speed; the fast ones' measured durations are those
    of plans at ``reached_at``, times 1 + ``fast_lag``.
    """
    tops = [10.0] * slow + [12.0] * fast

    def planned_s(i, limit):
        speed = min(tops[i], limit) if limit > 0.0 else tops[i]
        return 60.0 + 1200.0 / speed

    measured = [1.03 * planned_s(i, 0.0) for i in range(slow)]
    measured += [(1.0 + fast_lag) * planned_s(slow + i, reached_at) for i in range(fast)]
    return tops, measured, planned_s


def test_the_limit_is_the_highest_step_that_puts_the_fastest_flights_with_the_others():
    tops, measured, planned_s = _flights(0.03)
    limit, slowed = cruise_speed_limit(tops, measured, planned_s)
    # 12 m/s down in steps of 1 % of it: the first at or under 11 m/s is 91 % of it.
    assert limit == pytest.approx(12.0 * 0.91)
    assert slowed == 5


def test_no_limit_when_the_fastest_flights_last_no_longer_than_the_others():
    tops, measured, planned_s = _flights(0.02, reached_at=12.0)
    assert cruise_speed_limit(tops, measured, planned_s) == (0.0, 0)


def test_no_limit_from_too_few_flights_or_when_none_down_to_the_floor_gets_there():
    tops, measured, planned_s = _flights(0.03, fast=MIN_FLIGHTS - 1)
    assert cruise_speed_limit(tops, measured, planned_s) == (0.0, 0)
    tops, measured, planned_s = _flights(0.03, reached_at=6.0)  # half their speed
    assert cruise_speed_limit(tops, measured, planned_s) == (0.0, 0)
    assert cruise_speed_limit([], [], planned_s) == (0.0, 0)


def test_the_optimal_energy_takes_the_error_model_of_the_plan_flown_at_that_speed(config):
    from uav_power_estimator.core.mission.report import plan_report
    mission = parse_waypoint_csv(PLAN)
    free = plan_report(mission, config)
    # A limit below the optimum binds. The legs fly the commanded speed times
    # mission.speed_fraction, so the fastest command worth flying is the limit / 1.1: the
    # optimum is no faster, and its plan takes the error model of a plan within the limit.
    limit = free.optimal_speed_mps * 0.8
    limited = _limited(config, limit, speed_fraction=1.1, energy_error_mean=0.03,
                       limited_error_mean=0.2)
    report = plan_report(mission, limited)
    speed = report.optimal_speed_mps
    assert speed * 1.1 <= limit * (1.0 + 1e-9)
    assert speed == pytest.approx(limit / 1.1, abs=0.05)
    flown = mission_energy(mission, limited, speed_mps=speed)
    assert flown.expected_j == pytest.approx(flown.simulated_j * 1.03, rel=1e-12)
    assert report.optimal_energy_j == pytest.approx(flown.expected_j, rel=1e-6)


def test_a_command_at_the_limit_over_the_fraction_is_at_the_limit_not_above(config):
    import random
    rng = random.Random(4)
    for _ in range(2000):
        limit, fraction = rng.uniform(3.0, 25.0), rng.uniform(0.8, 1.2)
        settings = dataclasses.replace(config.mission, cruise_speed_limit_mps=limit,
                                       speed_fraction=fraction)
        assert not settings.above_limit(limit / fraction * fraction)
        assert settings.above_limit(limit * 1.001)
    assert not dataclasses.replace(config.mission, cruise_speed_limit_mps=0.0).above_limit(99.0)


def test_the_air_speed_limit_slows_the_legs_against_the_wind(config):
    """PLAN flies east at 12, north at 4 and home (west-south-west) at 12; air limit 11."""
    from uav_power_estimator.core.mission.energy import Wind
    airy = _limited(config, 0.0, air_speed_limit_mps=11.0)
    mission = parse_waypoint_csv(PLAN)
    east = Wind(east_mps=3.0)  # the air moves east: behind the first leg
    flight = simulated_flight(mission, airy, Physics.of(airy, east))
    home = math.atan2(-300.0, -600.0)
    along, across = 3.0 * math.cos(home), -3.0 * math.sin(home)
    assert _peaks(flight) == pytest.approx([
        12.0,  # 11 through the air and 3 behind: the command is the cap
        4.0,  # far within the limit
        along + math.sqrt(11.0 ** 2 - across ** 2)], abs=1e-9)  # against it and across
    assert flight.duration_s > simulated_flight(mission, airy,
                                                Physics.of(airy)).duration_s
    # No wind, no air limit, or the ground limit alone: the legs as before, float for float.
    for settings, wind in ((airy, Wind()), (config, east), (_limited(config, 11.0), east)):
        before = simulated_flight(mission, settings, Physics.of(settings))
        assert _peaks(simulated_flight(mission, settings, Physics.of(settings, wind))) == \
            _peaks(before)
    # Both limits: the lower of the two on each leg.
    both = _limited(config, 11.5, air_speed_limit_mps=11.0)
    assert _peaks(simulated_flight(mission, both, Physics.of(both, east)))[0] == 11.5
    # The energy at one speed keeps the wind's limit as the simulation does.
    physics = Physics.of(airy, east)
    energy = UniformSpeedEnergy(mission_energy(mission, airy, physics=physics), airy.mission,
                                physics)
    for speed in (5.0, 9.0, 13.0):
        assert energy(speed) == pytest.approx(mission_energy(
            mission, airy, speed_mps=speed, physics=physics).simulated_j, rel=1e-12)


def test_a_wind_the_vehicle_cannot_beat_leaves_it_creeping(config):
    from uav_power_estimator.core.mission.straight_legs import (
        ground_speed_limit, MIN_GROUND_SPEED_MPS)
    dx, dy = np.array([100.0, 0.0, 0.0, 0.0]), np.array([0.0, 100.0, 0.0, -100.0])
    got = ground_speed_limit(dx, dy, 10.0, (-12.0, 0.0))
    # East into 12 m/s: held to the least; north across 12: the track cannot be held;
    # a vertical leg has no horizontal part; south across it too.
    assert got.tolist() == [MIN_GROUND_SPEED_MPS, MIN_GROUND_SPEED_MPS, 10.0,
                            MIN_GROUND_SPEED_MPS]
    assert ground_speed_limit(dx, dy, 10.0) == 10.0
    behind = ground_speed_limit(np.array([-5.0]), np.array([0.0]), 10.0, (-6.0, 0.0))
    assert behind.tolist() == [16.0]


@pytest.mark.parametrize('count', [1, 9000])
def test_in_a_wind_the_straight_legs_equal_the_scalar_trapezoids(count):
    import random
    from uav_power_estimator.core.mission.settings import MissionSettings
    from uav_power_estimator.core.mission.simulate import leg_limits, straight_segments, trapezoid
    rng = random.Random(5)
    settings = MissionSettings(cruise_speed_limit_mps=10.0, air_speed_limit_mps=9.0)
    wind = (4.0, -2.5)
    rows = [(rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(-40, 40),
             rng.uniform(0.5, 15), rng.uniform(0.5, 6), rng.uniform(0.5, 4))
            for _ in range(count)]
    starts = [(0.0, 0.0, 50.0)] * count
    made = straight_segments(np.array(rows, dtype=np.float64).T, starts, list(range(count)),
                             settings, wind=wind)
    for i, (dx, dy, dz, horizontal, climb, descent) in enumerate(rows):
        speed, accel = leg_limits((0.0, 0.0, 0.0), (dx, dy, dz), horizontal_mps=horizontal,
                                  climb_mps=climb, descent_mps=descent, settings=settings,
                                  wind=wind)
        expected = trapezoid((0.0, 0.0, 0.0), (dx, dy, dz), peak=speed, accel=accel, leg=i)
        assert made[i][2:11] == pytest.approx(expected[2:11], rel=1e-13, abs=1e-12), i
