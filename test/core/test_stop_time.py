"""
A horizontal leg's stop (``mission.stop_time_s``): simulated, and fitted from a flight.

Real legs take longer than a trapezoid at the fitted acceleration: the autopilot eases
into and out of its ramps and settles at the waypoint (the CMU flights: about a second a
leg). The simulation flies that time at rest where each horizontal leg starts.
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.dataset import AlignedFlight
from uav_power_estimator.core.mission.calibrate import flight_kinematics, REST_MPS
from uav_power_estimator.core.mission.energy import mission_energy
from uav_power_estimator.core.mission.plan import parse_waypoint_csv
from uav_power_estimator.core.mission.settings import MissionSettings
from uav_power_estimator.core.mission.simulate import simulate

ROOT = Path(__file__).resolve().parents[2]
#: Three horizontal legs, one climbing in place, then home and a landing.
PLAN = ('east_m,north_m,up_m,speed_mps,hold_s\n0,0,30,8,0\n200,0,30,8,0\n200,150,30,8,0\n'
        '200,150,60,8,0\n0,0,60,8,0\n')


def test_each_horizontal_leg_starts_with_the_stop_at_rest():
    mission = parse_waypoint_csv(PLAN)
    plain = simulate(mission, MissionSettings())
    stopping = simulate(mission, MissionSettings(stop_time_s=1.5))
    holds = [s for s in stopping.segments if s.length_m <= 0.0]
    # Three horizontal legs (the climb in place and the landing have none).
    assert [h.hold_s for h in holds] == [1.5] * 3
    assert stopping.legs == plain.legs
    assert sum(s.duration_s for s in stopping.segments) == pytest.approx(
        sum(s.duration_s for s in plain.segments) + 4.5)
    # Each stop sits where its leg starts, in that leg, and the leg after it is level.
    for i, segment in enumerate(stopping.segments):
        if segment.length_m <= 0.0:
            after = stopping.segments[i + 1]
            assert segment.leg == after.leg and after.direction[2] == pytest.approx(0.0)
            assert segment.start == pytest.approx(after.start)


def test_the_stop_costs_its_time_at_the_hover_power():
    config = load_config(ROOT / 'config' / 'dji_matrice100.yaml')
    mission = parse_waypoint_csv(PLAN)
    plain = mission_energy(mission, dataclasses.replace(config, mission=dataclasses.replace(
        config.mission, stop_time_s=0.0)))
    stopping = mission_energy(mission, dataclasses.replace(config, mission=dataclasses.replace(
        config.mission, stop_time_s=2.0)))
    hover_w = float(config_power(config))
    assert stopping.simulated_j - plain.simulated_j == pytest.approx(3 * 2.0 * hover_w,
                                                                     rel=1e-9)
    assert stopping.duration_s - plain.duration_s == pytest.approx(6.0)


def config_power(config):
    """Return the hover power of a configuration, W."""
    from uav_power_estimator.core.mission.energy import Physics
    return Physics.of(config).model.power(0.0, 0.0)[0]


def _level_legs_flight(*, ease_s: float, dt: float = 0.1) -> AlignedFlight:
    """
    Return a climb to 50 m, two level legs and a descent, at rest between.

    Each leg flies 200 m at 8 m/s and 2 m/s^2, after ``ease_s`` at 0.6 m/s.
    """
    t, z, v, h = [], [], [], []
    state = {'stamp': 0.0, 'height': 0.0}

    def add(duration, vertical=0.0, horizontal=0.0):
        for _ in range(int(round(duration / dt))):
            t.append(state['stamp'])
            z.append(state['height'])
            v.append(vertical)
            h.append(horizontal(len(t)) if callable(horizontal) else horizontal)
            state['stamp'] += dt
            state['height'] += vertical * dt

    def leg(length=200.0, top=8.0, accel=2.0):
        add(ease_s, horizontal=0.6)
        ramp = top / accel
        cruise = (length - top * ramp) / top
        for k in range(int(round(ramp / dt))):  # from the ease's speed on
            add(dt, horizontal=max(accel * (k + 0.5) * dt, 0.6))
        add(cruise, horizontal=top)
        for k in range(int(round(ramp / dt))):
            add(dt, horizontal=top - accel * (k + 0.5) * dt)
        add(2.0)

    add(5.0)
    add(50.0 / 2.5, vertical=2.5)
    add(3.0)
    leg()
    leg()
    add(50.0 / 2.0, vertical=-2.0)
    add(5.0)
    n = len(t)
    height = np.asarray(z)
    return AlignedFlight(np.asarray(t), np.asarray(h), np.asarray(v),
                         np.where(height > 0.01, 500.0, 5.0), height, np.full(n, 36.0))


def test_the_stop_is_fitted_as_the_time_a_leg_takes_beyond_its_trapezoid():
    trapezoid, eased = (flight_kinematics(_level_legs_flight(ease_s=ease),
                                          commanded_speed_mps=8.0) for ease in (0.0, 2.0))
    assert trapezoid.horizontal_accel_mps2 == pytest.approx(2.0, rel=0.05)
    # Legs that fly their trapezoid take next to no stop: a sample period at each end,
    # and the jump to the ease's speed at the start.
    assert abs(trapezoid.stop_s) < 0.5
    # The ease, 2 s at 0.6 m/s (above REST_MPS), flies 1.2 m, which the trapezoid's
    # cruise flies in 0.15 s: the rest is the stop.
    assert 0.6 > REST_MPS
    assert eased.stop_s - trapezoid.stop_s == pytest.approx(2.0 - 1.2 / 8.0, abs=0.1)


def test_a_flight_without_level_legs_fits_no_stop():
    flight = _level_legs_flight(ease_s=1.0)
    hover = dataclasses.replace(flight, horizontal_speed_mps=np.zeros_like(
        flight.horizontal_speed_mps))
    assert math.isnan(flight_kinematics(hover).stop_s)
