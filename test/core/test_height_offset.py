"""The pose's height read in the plan's frame: its drift on the level legs taken off."""

import math
from pathlib import Path

import numpy as np
import pytest

from test_mission import synthetic_flight
from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.mission.calibrate import flight_kinematics
from uav_power_estimator.core.mission.height_offset import (
    flight_offset_m, HeightOffset, level_offset_m, MIN_LEVEL_S)
from uav_power_estimator.core.mission.monitor import MissionMonitor
from uav_power_estimator.core.mission.steps import Mission, Step

ROOT = Path(__file__).resolve().parents[2]
CRUISE_M = 60.0


def test_the_offset_is_the_mean_over_level_flight_from_ten_seconds_on():
    offset = HeightOffset()
    for t in range(int(MIN_LEVEL_S)):  # level, but not yet for long enough
        offset.update(float(t), CRUISE_M - 4.0, CRUISE_M, 0.0, 8.0)
    assert offset.offset_m == 0.0
    offset.update(MIN_LEVEL_S, CRUISE_M - 2.0, CRUISE_M, 0.0, 8.0)
    assert offset.offset_m == pytest.approx((-4.0 * MIN_LEVEL_S - 2.0) / (MIN_LEVEL_S + 1))
    before = offset.offset_m
    offset.update(20.0, CRUISE_M + 9.0, CRUISE_M, -1.0, 8.0)  # descending: not level
    offset.update(21.0, CRUISE_M + 9.0, CRUISE_M, 0.0, 0.5)  # hovering: not level
    offset.update(22.0, CRUISE_M + 9.0, math.nan, 0.0, 8.0)  # no level leg
    offset.update(23.0, CRUISE_M + 30.0, CRUISE_M, 0.0, 8.0)  # no leg's height
    assert offset.offset_m == before


def test_a_recorded_flight_takes_the_level_leg_nearest_in_height():
    t = np.arange(0.0, 30.0, 0.1)
    z = np.where(t < 15.0, 28.0, 47.0)  # 25 m then 50 m legs, the pose 3 m low ... high
    offset = level_offset_m(t, z, np.zeros(t.size), np.full(t.size, 8.0), [25.0, 50.0])
    assert offset == pytest.approx(0.0, abs=0.05)  # +3 and -3 in equal parts
    assert level_offset_m(t, z, np.zeros(t.size), np.full(t.size, 8.0), []) == 0.0


def _mission(up_m: float = CRUISE_M) -> Mission:
    return Mission((Step('takeoff', up_m=up_m), Step('fly', 480.0, 0.0, up_m, speed_mps=8.0),
                    Step('land')))


def test_the_fit_times_the_descent_from_its_height_in_the_plans_frame():
    # The pose reads 4 m low from the take-off on, to the ground after the landing.
    true = synthetic_flight(drift=0.0)
    flight = synthetic_flight(drift=0.0)
    flight.height_m[flight.stamp_s >= 10.0] -= 4.0
    offset = flight_offset_m(flight, _mission())
    assert offset == pytest.approx(-4.0, abs=0.01)
    pose = flight_kinematics(flight)
    plan = flight_kinematics(flight, height_offset_m=offset)
    # In the plan's frame the descent is timed from where it truly was: as if no drift.
    expected = flight_kinematics(true)
    assert plan.slow_height_m == pytest.approx(expected.slow_height_m, abs=0.1)
    assert plan.land_mps == pytest.approx(expected.land_mps)
    # In the pose's, the slow phase is 4 m short for as long: slower by 4 m over its time.
    assert pose.land_mps == pytest.approx(expected.land_mps - 4.0 / expected.slow_time_s,
                                          abs=0.01)
    assert pose.slow_height_m < expected.slow_height_m - 2.0
    assert plan.slow_time_s == pytest.approx(pose.slow_time_s)


def test_a_slow_descent_all_the_way_gives_its_landing_speed():
    # From a 25 m cruise at 1.1 m/s to the ground: no fast phase, no slow height.
    stats = flight_kinematics(synthetic_flight(land=1.1, slow=25.0, top=25.0, drift=0.0))
    assert stats.land_mps == pytest.approx(1.1, abs=0.02)
    assert math.isnan(stats.slow_height_m) and math.isnan(stats.descent_mps)


def _returns(low_m: float, plan_frame: bool):
    """Fly the mission's leg 4 m low by the pose; return the return J at its end."""
    config = load_config(ROOT / 'config' / 'dji_matrice100.yaml',
                         [f'mission.plan_frame_height={str(plan_frame).lower()}'])
    monitor = MissionMonitor(config)
    monitor.set_mission(_mission())
    out = None
    for k in range(600):  # 60 s of the 480 m leg at 8 m/s
        t = 0.1 * k
        out = monitor.energies((8.0 * t, 0.0, CRUISE_M + low_m), 1.0, 100.0 + t,
                               velocity=(8.0, 0.0))
    return out


def test_the_monitor_reads_the_height_in_the_plans_frame():
    true = _returns(0.0, True)
    low = _returns(-4.0, True)
    assert low.return_j == pytest.approx(true.return_j, rel=1e-6)
    assert low.remaining_j == pytest.approx(true.remaining_j, rel=1e-3)
    # Without it, the landing from 4 m lower is cheaper by about 4 m of it.
    pose = _returns(-4.0, False)
    assert pose.return_j < true.return_j * 0.995
