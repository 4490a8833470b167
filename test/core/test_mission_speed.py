"""The energy-optimal speed search's shortcut: the mission's energy at one speed, as arrays."""

from pathlib import Path

import pytest

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.mission.energy import (
    mission_energy, optimal_mission_speed, Physics, UniformSpeedEnergy, Wind)
from uav_power_estimator.core.mission.plan import parse_waypoint_csv, read_mission

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def config():
    """Load the shipped Matrice 100."""
    return load_config(ROOT / 'config' / 'dji_matrice100.yaml')


def _plans():
    yield read_mission(ROOT / 'test' / 'data' / 'survey.plan')  # a survey, a return home
    yield read_mission(ROOT / 'data' / 'sample' / 'flight_020.plan')
    # Climbs and descents steeper than the speeds allow, a repeated point, holds, a leg too
    # short to reach its speed, commanded speeds of its own.
    yield parse_waypoint_csv('east_m,north_m,up_m,speed_mps,hold_s\n0,0,30,8,0\n'
                             '0,0,30,8,4\n3,0,31,8,0\n200,50,90,12,0\n210,50,20,4,2\n'
                             '-100,-300,45,15,0\n')


@pytest.mark.parametrize('stop_s', [0.0, 1.5])  # mission.stop_time_s
@pytest.mark.parametrize('return_speed_mps', [0.0, 7.5])
@pytest.mark.parametrize('wind', [Wind(), Wind.from_meteorological(6.0, 30.0)])
def test_the_energy_at_one_speed_equals_the_simulated_missions(config, wind,
                                                               return_speed_mps, stop_s):
    import dataclasses
    config = dataclasses.replace(config, mission=dataclasses.replace(
        config.mission, return_speed_mps=return_speed_mps, stop_time_s=stop_s))
    physics = Physics.of(config, wind)
    for mission in _plans():
        energy = UniformSpeedEnergy(mission_energy(mission, config, physics=physics),
                                    config.mission, physics)
        for speed in (0.5, 2.0, 6.3, 11.0, 18.0):
            expected = mission_energy(mission, config, speed_mps=speed,
                                      physics=physics).simulated_j
            assert energy(speed) == pytest.approx(expected, rel=1e-13), \
                (mission.source, speed)


@pytest.mark.parametrize('limit', [0.0, 9.0])  # mission.cruise_speed_limit_mps
def test_the_optimal_speed_is_the_least_energy_of_the_simulated_mission(config, limit):
    import dataclasses
    config = dataclasses.replace(config, mission=dataclasses.replace(
        config.mission, cruise_speed_limit_mps=limit))
    mission = read_mission(ROOT / 'test' / 'data' / 'survey.plan')
    best, joules = optimal_mission_speed(mission, config)
    physics = Physics.of(config)
    assert joules == pytest.approx(mission_energy(mission, config, speed_mps=best,
                                                  physics=physics).simulated_j, rel=1e-12)
    if limit:  # the survey's best speed, unlimited, is faster: it flies at the limit,
        # commanded at the limit over mission.speed_fraction (a faster command flies no
        # faster)
        top = limit / config.mission.speed_fraction
        assert top - 0.05 <= best <= top
        faster = mission_energy(mission, config, speed_mps=limit + 3.0, physics=physics)
        assert faster.simulated_j <= joules
        return
    for other in (best - 0.5, best + 0.5):
        assert mission_energy(mission, config, speed_mps=other,
                              physics=physics).simulated_j > joules


def test_segments_priced_in_chunks_equal_each_priced_alone(config):
    # More segments than one chunk (8,192): priced in slices, each as if alone.
    import math

    from uav_power_estimator.core.mission.energy import segment_energies
    rows = ''.join(f'{100.0 * math.cos(0.05 * i) * (1 + 0.01 * i):.2f},'
                   f'{100.0 * math.sin(0.05 * i) * (1 + 0.01 * i):.2f},{30 + i % 9},'
                   f'{4 + i % 11},0\n' for i in range(9000))
    mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps,hold_s\n' + rows)
    physics = Physics.of(config)
    segments = mission_energy(mission, config, physics=physics).flight.segments
    assert len(segments) > 8192
    together = segment_energies(segments, physics)
    alone = [segment_energies([s], physics)[0] for s in segments[::97]]
    assert together[::97] == pytest.approx(alone, rel=1e-14)
