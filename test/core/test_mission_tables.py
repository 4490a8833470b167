"""The mission tracker's tables of the energy left along each segment."""

from pathlib import Path

import numpy as np
import pytest

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.mission.energy import (
    mission_energy, Physics, power_along, segment_energies, speed_and_acceleration)
from uav_power_estimator.core.mission.plan import parse_waypoint_csv
from uav_power_estimator.core.mission.tracker import energy_to_end_tables

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def config():
    """Load the shipped Matrice 100."""
    return load_config(ROOT / 'config' / 'dji_matrice100.yaml')


def test_the_tables_of_the_energy_left_integrate_the_power_along_each_segment(config):
    # The tables are tabulated for every segment at once; each point's energy to the
    # segment's end against a fine trapezoid of the power over the segment's time, and
    # the start's against the segment's whole energy.
    mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps,hold_s\n0,0,30,8,0\n'
                                 '200,0,45,8,5\n203,4,45,3,0\n0,150,20,12,0\n')
    physics = Physics.of(config)
    segments = mission_energy(mission, config).flight.segments
    tables = energy_to_end_tables(segments, physics)
    whole = segment_energies(segments, physics)
    assert len(tables) == len(segments) > 5 and any(s.hold_s > 0.0 for s in segments)
    for segment, (distances, rest), energy in zip(segments, tables, whole):
        assert rest[0] == pytest.approx(energy, rel=1e-9)
        if segment.length_m <= 0.0:
            continue
        assert rest[-1] == pytest.approx(0.0, abs=1e-3) and np.all(np.diff(rest) <= 1e-9)
        for k in (3, 8, 13):
            t = np.linspace(segment.time_at(float(distances[k])), segment.duration_s, 20001)
            speed, accel = speed_and_acceleration(segment, t)
            assert rest[k] == pytest.approx(
                np.trapezoid(power_along(segment, speed, accel, physics), t), rel=1e-5)
