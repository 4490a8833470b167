"""``uav-power fit``'s mission part on flights made up to say what it must find."""

import dataclasses
import math
from pathlib import Path

import pytest

from uav_power_estimator.core.config import config_from_mapping, read_parameter_file
from uav_power_estimator.core.mission.calibrate import FlightKinematics, MIN_CLASS_FLIGHTS
from uav_power_estimator.core.mission.energy import mission_energy, Physics, simulated_flight
from uav_power_estimator.core.mission.plan import parse_waypoint_csv
from uav_power_estimator.jobs.fit import fit_mission, MissionFacts

ROOT = Path(__file__).resolve().parents[2]
NO_KINEMATICS = FlightKinematics(*([math.nan] * 7))


def _plan(speed):
    return parse_waypoint_csv('east_m,north_m,up_m,speed_mps,hold_s\n0,0,40,{0},0\n'
                              '900,0,40,{0},0\n900,600,40,{0},0\n0,0,40,{0},0\n'.format(speed))


def _facts(values, *, fast, slow=12, reached_mps=10.5):
    """
    Return flights at 6 m/s and at 12 m/s, on four days.

    The slow ones last and draw 3 % more than planned; the fast ones fly ``reached_mps``
    and draw 8 % more than planned at that speed.
    """
    config = config_from_mapping(dict(values, **{'mission.speed_fraction': 1.0}))
    physics = Physics.of(config)
    reached = dataclasses.replace(config, mission=dataclasses.replace(
        config.mission, cruise_speed_limit_mps=reached_mps))
    facts = []
    for i in range(slow + fast):
        plan = _plan(6.0 if i < slow else 12.0)
        if i < slow:
            duration = 1.03 * simulated_flight(plan, config, physics).duration_s
            energy = 1.03 * mission_energy(plan, config).simulated_j
        else:
            duration = simulated_flight(plan, reached, physics).duration_s
            energy = 1.08 * mission_energy(plan, reached).simulated_j
        wobble = 1.0 + 0.002 * ((i * 7) % 5 - 2)  # a little spread, the same on every run
        facts.append(MissionFacts(Path(f'flight_{i}'), NO_KINEMATICS, math.nan, math.nan,
                                  plan, f'flight_{i}.plan', energy * wobble, None,
                                  f'2019-06-{10 + i % 4:02d}', duration * wobble))
    return facts


@pytest.fixture(scope='module')
def values():
    """Return the shipped Matrice 100 with no mission flying fitted yet."""
    shipped = read_parameter_file(ROOT / 'config' / 'dji_matrice100.yaml')
    return dict(shipped, **{'mission.speed_fraction': 1.0,
                            'mission.cruise_speed_limit_mps': 0.0})


def test_the_fit_finds_the_speed_the_fast_flights_held_and_their_own_error_model(values):
    fitted = fit_mission(_facts(values, fast=MIN_CLASS_FLIGHTS), values)
    limit = fitted['parameters']['mission.cruise_speed_limit_mps']
    # From 12 m/s down in steps of 1 %, the first where the fast flights' durations lag
    # their plans no more than the slow ones' 3 %: above the 10.5 m/s they held, since
    # their climbs and landings lag nothing.
    steps = (12.0 - limit['value']) / 0.12
    assert steps == pytest.approx(round(steps)) and 10.5 < limit['value'] < 11.5
    assert limit['flights'] == MIN_CLASS_FLIGHTS
    slow, fast = fitted['error_model'], fitted['limited_error_model']
    assert slow['flights'] == 12 and fast['flights'] == MIN_CLASS_FLIGHTS
    assert slow['mean'] == pytest.approx(0.03, abs=0.005)
    assert fast['mean'] > slow['mean'] + 0.02  # at 10.44 m/s they last longer, and draw 8 %


def test_too_few_fast_flights_share_the_plans_error_model(values):
    fitted = fit_mission(_facts(values, fast=MIN_CLASS_FLIGHTS - 1), values)
    assert fitted['parameters']['mission.cruise_speed_limit_mps']['value'] > 0.0
    assert fitted['limited_error_model'] == fitted['error_model']
    assert fitted['error_model']['flights'] == 12 + MIN_CLASS_FLIGHTS - 1


def test_a_plan_above_the_limit_takes_the_limited_error_model(values):
    config = config_from_mapping(dict(values, **{
        'mission.cruise_speed_limit_mps': 10.0, 'mission.energy_error_mean': 0.03,
        'mission.energy_error_p95': 0.08, 'mission.limited_error_mean': 0.06,
        'mission.limited_error_p95': 0.15}))
    fast, slow = mission_energy(_plan(12.0), config), mission_energy(_plan(6.0), config)
    assert fast.energy_error_mean == pytest.approx(0.06)
    assert fast.energy_error_p95 == pytest.approx(0.15)
    assert slow.energy_error_mean == pytest.approx(0.03)
    assert slow.energy_error_p95 == pytest.approx(0.08)
