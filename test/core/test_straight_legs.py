"""Straight legs made at once, as arrays, equal the scalar trapezoids leg by leg."""

import random

import numpy as np
import pytest

from uav_power_estimator.core.mission.plan import parse_waypoint_csv
from uav_power_estimator.core.mission.settings import MissionSettings
from uav_power_estimator.core.mission.simulate import (
    leg_limits, simulate, straight_segments, trapezoid)


def _legs(count, seed=3):
    rng = random.Random(seed)
    starts, rows = [], []
    for i in range(count):
        start = (rng.uniform(-500, 500), rng.uniform(-500, 500), rng.uniform(1, 120))
        kind = i % 5
        if kind == 0:  # level
            d = (rng.uniform(-400, 400), rng.uniform(-400, 400), 0.0)
        elif kind == 1:  # straight up or down
            d = (0.0, 0.0, rng.choice((-1, 1)) * rng.uniform(0.5, 60))
        elif kind == 2:  # steep
            d = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-50, 50))
        elif kind == 3:  # too short to reach its speed
            d = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.3, 0.3))
        else:  # anything
            d = tuple(rng.uniform(-300, 300) for _ in range(3))
        starts.append(start)
        rows.append((*d, rng.uniform(0.5, 20), rng.uniform(0.5, 6), rng.uniform(0.5, 4)))
    return starts, rows


@pytest.mark.parametrize('count', [1, 9000])  # one, and more than a chunk of 8,192
@pytest.mark.parametrize('limit', [0.0, 7.0])  # mission.cruise_speed_limit_mps
def test_straight_segments_equal_the_scalar_trapezoids(count, limit):
    settings = MissionSettings(cruise_speed_limit_mps=limit)
    starts, rows = _legs(count)
    made = straight_segments(np.array(rows, dtype=np.float64).T, starts, list(range(count)),
                             settings)
    assert len(made) == count
    for i, (start, (dx, dy, dz, horizontal, climb, descent)) in enumerate(zip(starts, rows)):
        origin = (0.0, 0.0, 0.0)  # the offset exactly as the row has it
        speed, accel = leg_limits(origin, (dx, dy, dz), horizontal_mps=horizontal,
                                  climb_mps=climb, descent_mps=descent, settings=settings)
        expected = trapezoid(origin, (dx, dy, dz), peak=speed, accel=accel, leg=i)
        got = made[i]
        assert got.start == start and got.leg == expected.leg
        # abs 1e-12 s: a cruise of a rounding residue's length against one of none.
        assert got[2:11] == pytest.approx(expected[2:11], rel=1e-14, abs=1e-12), i
        assert [*got.direction] == pytest.approx([*expected.direction], rel=1e-14, abs=1e-15)


def test_a_simulated_flight_keeps_its_straight_legs_in_the_segments_order():
    mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps,hold_s\n0,0,30,8,0\n'
                                 '0,0,30,8,4\n3,0,31,8,0\n200,50,90,12,0\n210,50,20,4,2\n')
    flight = simulate(mission, MissionSettings())
    straight = flight.straight
    assert straight is not None and straight.rows.shape == (6, len(straight.index))
    moving = [i for i, s in enumerate(flight.segments)
              if s.length_m > 0.0 and s.hold_s == 0.0 and s.v0 == 0.0 and s.v1 == 0.0]
    # The take-off starts moving and the landing ends moving: only the legs are at rest.
    assert list(straight.index) == moving and straight.commanded.all()
    for i, column in zip(straight.index, straight.rows.T):
        segment = flight.segments[i]
        assert [segment.direction[k] * segment.length_m for k in range(3)] == pytest.approx(
            column[:3].tolist(), abs=1e-9)
