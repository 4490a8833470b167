"""The return home flown through the measured wind: a headwind home costs more."""

import math
from pathlib import Path

import pytest

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.estimator import Estimator
from uav_power_estimator.core.mission.energy import Physics, Wind
from uav_power_estimator.core.mission.return_home import ReturnEstimator
from uav_power_estimator.core.samples import (
    BatterySample, PoseSample, VelocitySample, WindSample)

ROOT = Path(__file__).resolve().parents[2]


def _return_j(*overrides, wind=None, frame='enu'):
    """Hover 800 m east of home (in ``frame``) with ``wind`` (x, y); return the return J."""
    config = load_config(ROOT / 'config' / 'dji_matrice100.yaml',
                         [f'velocity_frame={frame}', *overrides])
    estimator = Estimator(config)
    east = (0.0, 800.0) if frame == 'ned' else (800.0, 0.0)
    up = -30.0 if frame == 'ned' else 30.0
    for i in range(5):
        t = 100.0 + 0.1 * i
        if wind is not None:
            estimator.add_wind(WindSample(t, *wind, 0.0))
        estimator.add_velocity(VelocitySample(t, 0.0, 0.0, 0.0))
        estimator.add_pose(PoseSample(t, *east, up))
        update = estimator.add_battery(BatterySample(t + 0.01, 22.0, -21.0, percentage=0.8))
    assert math.isfinite(update.return_energy_j)
    return update.return_energy_j


@pytest.mark.parametrize('frame, eastward', [('enu', (6.0, 0.0)), ('ned', (0.0, 6.0))])
def test_a_headwind_home_costs_more_and_a_tailwind_less(frame, eastward):
    still = _return_j('use_wind=true', frame=frame)
    # Home is west: air moving east is a headwind on the way home, air moving west a tailwind.
    head = _return_j('use_wind=true', wind=eastward, frame=frame)
    tail = _return_j('use_wind=true', wind=tuple(-v for v in eastward), frame=frame)
    assert head > still > tail
    # Without use_wind the measured wind is not used, for the return as for the power.
    assert _return_j(wind=eastward, frame=frame) == pytest.approx(still)
    # By as much as the return's own arithmetic says, at the learned scales of a cold start.
    config = load_config(ROOT / 'config' / 'dji_matrice100.yaml')
    home = ReturnEstimator(config, Physics.of(config))
    flight_still, landing = home.energy_parts((800.0, 0.0, 30.0))
    flight_head, _ = home.energy_parts((800.0, 0.0, 30.0), wind=Wind(6.0, 0.0))
    assert (head - still) / (flight_head - flight_still) == pytest.approx(
        still / (flight_still + landing), rel=0.05)


def test_the_return_home_keeps_the_air_speed_limit_against_the_wind():
    config = load_config(ROOT / 'config' / 'dji_matrice100.yaml')
    limited = load_config(ROOT / 'config' / 'dji_matrice100.yaml',
                          ['mission.air_speed_limit_mps=12'])
    free, held = (ReturnEstimator(c, Physics.of(c)) for c in (config, limited))
    v = free.speed_mps
    # Home is west, 800 m: into a wind towards east, within 12 m/s through the air.
    for wind in (Wind(), Wind(-6.0, 0.0), Wind(12.0 - v - 1.0, 0.0)):
        assert held.energy_parts((800.0, 0.0, 30.0), wind=wind) == \
            free.energy_parts((800.0, 0.0, 30.0), wind=wind)  # behind, or fast enough
    into = Wind(12.0 - v + 3.0, 0.0)  # flown at v - 3 over the ground
    (free_leg, landing), (held_leg, held_landing) = (
        e.energy_parts((800.0, 0.0, 30.0), wind=into) for e in (free, held))
    assert held_landing == landing and held_leg > free_leg
    cruise_m = 800.0 - free._ramp_m()
    twelve = float(Physics.of(config).model.power(12.0, 0.0)[0])
    still = float(Physics.of(config).model.power(v, 0.0)[0])
    flight_still, _ = free.energy_parts((800.0, 0.0, 30.0))
    assert held_leg - flight_still == pytest.approx(
        twelve * cruise_m / (v - 3.0) - still * cruise_m / v, rel=1e-9)


def test_a_stale_wind_is_not_flown_through():
    config = load_config(ROOT / 'config' / 'dji_matrice100.yaml', ['use_wind=true'])
    estimator = Estimator(config)
    estimator.add_wind(WindSample(10.0, 6.0, 0.0, 0.0))  # long before the rest
    for i in range(5):
        t = 100.0 + 0.1 * i
        estimator.add_velocity(VelocitySample(t, 0.0, 0.0, 0.0))
        estimator.add_pose(PoseSample(t, 800.0, 0.0, 30.0))
        update = estimator.add_battery(BatterySample(t + 0.01, 22.0, -21.0, percentage=0.8))
    assert update.return_energy_j == pytest.approx(_return_j('use_wind=true'))


#: A draggy airframe (paper Table 1), measured wind on, no learning.
DRAGGY = ['airframe.fuselage_flat_plate_area_horizontal_m2=0.08', 'battery.energy_wh=500.0',
          'use_wind=true', 'learning.enabled=false']


def _remaining(wind, *extra):
    """Return the mission energy left at the start of a leg 2 km east at 8 m/s, in ``wind``."""
    from uav_power_estimator.core.mission.plan import parse_waypoint_csv
    mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps\n0,0,30,8\n2000,0,30,8\n')
    estimator = Estimator(load_config(ROOT / 'config' / 'paper_table1.yaml',
                                      DRAGGY + list(extra)))
    estimator.set_mission(mission)
    for i in range(5):
        t = 100.0 + 0.1 * i
        if wind is not None:
            estimator.add_wind(WindSample(t, *wind, 0.0))
        estimator.add_velocity(VelocitySample(t, 0.0, 0.0, 0.0))
        estimator.add_pose(PoseSample(t, 0.0, 0.0, 30.0))
        update = estimator.add_battery(BatterySample(t + 0.01, 22.0, -21.0))
    return update.mission_energy_remaining_j, estimator


def test_the_rest_of_the_mission_is_flown_through_the_wind_too():
    table1 = ROOT / 'config' / 'paper_table1.yaml'
    still, estimator = _remaining(None)
    head, _ = _remaining((-6.0, 0.0))  # the air moves west: the leg east flies into it
    tail, _ = _remaining((6.0, 0.0))
    assert head > still > tail
    # The leg's cruise at its speed through the air, by hand, scaled as the rest.
    config = load_config(table1, DRAGGY)
    physics = Physics.of(config)
    leg = next(s for s in estimator.mission_follower.monitor._tracker.segments
               if s.t_cruise > 100.0)
    into = float(physics.model.power(leg.peak + 6.0, 0.0)[0])
    along = float(physics.model.power(leg.peak, 0.0)[0])
    assert head - still == pytest.approx((into - along) * leg.t_cruise, rel=0.1)


def test_the_air_speed_limit_slows_the_rest_of_the_mission_against_the_wind():
    """A leg east at 8 m/s into 6 m/s, within 10 m/s through the air: flown at 4, twice as long."""
    table1 = ROOT / 'config' / 'paper_table1.yaml'
    limit = 'mission.air_speed_limit_mps=10'
    still, estimator = _remaining(None, limit)
    assert still == _remaining(None)[0]  # no wind: the limit changes nothing
    head, _ = _remaining((-6.0, 0.0))
    slowed, _ = _remaining((-6.0, 0.0), limit)
    assert _remaining((6.0, 0.0), limit)[0] == _remaining((6.0, 0.0))[0]  # behind: as fast
    physics = Physics.of(load_config(table1, DRAGGY))
    leg = next(s for s in estimator.mission_follower.monitor._tracker.segments
               if s.t_cruise > 100.0)
    along = float(physics.model.power(leg.peak, 0.0)[0])
    into = float(physics.model.power(leg.peak + 6.0, 0.0)[0])
    held = float(physics.model.power(10.0, 0.0)[0])  # 4 m/s over the ground, 10 in the air
    ratio = (slowed - still) / (head - still)
    assert ratio == pytest.approx((2.0 * held - along) / (into - along), rel=0.1)
    assert slowed != head


def _box_with_learned_wind(*overrides, measured=None, frame='enu'):
    """
    Fly a draggy airframe's box through a wind, 800 m east of home (in ``frame``).

    Its power tells the wind (test_wind_learning): the wind is learned as it flies.

    :returns: the estimator and its last battery update.
    """
    from uav_power_estimator.core.config import build_power_model
    table1 = ROOT / 'config' / 'paper_table1.yaml'
    draggy = ['airframe.fuselage_flat_plate_area_horizontal_m2=0.08', 'battery.energy_wh=500.0',
              'learning.wind_sd_mps=5.0', 'learning.power_noise_fraction=0.05']
    truth = build_power_model(load_config(table1, draggy))
    estimator = Estimator(load_config(table1, draggy + list(overrides)
                                      + [f'velocity_frame={frame}']))
    ned = frame == 'ned'
    wind, t = (-3.0, 2.5), 100.0
    for heading in [0, 90, 180, 270] * 4:
        gx, gy = 8.0 * math.sin(math.radians(heading)), 8.0 * math.cos(math.radians(heading))
        for _ in range(300):
            t += 0.1
            if measured is not None:
                estimator.add_wind(WindSample(t, *measured, 0.0))
            estimator.add_velocity(VelocitySample(t, gy, gx, 0.0) if ned
                                   else VelocitySample(t, gx, gy, 0.0))
            estimator.add_pose(PoseSample(t, 0.0, 800.0, -30.0) if ned
                               else PoseSample(t, 800.0, 0.0, 30.0))
            power = float(truth.power(math.hypot(gx - wind[0], gy - wind[1]), 0.0)[0])
            update = estimator.add_battery(BatterySample(t + 0.01, 22.0, -power / 22.0))
    return estimator, update


def test_the_return_flies_through_the_learned_wind_once_it_is_published():
    # Home is west and the wind blows west (-3, 2.5): published, it is a tailwind home.
    told, told_update = _box_with_learned_wind('learning.wind_publish_sd_mps=30')
    untold, untold_update = _box_with_learned_wind('learning.wind_publish_sd_mps=0.01')
    x, y = told.learned_wind_enu()
    assert x < -1.5 and all(map(math.isnan, untold.learned_wind_enu()))
    # Publishing does not change what is learned: only the wind flown home differs.
    assert told.learner.state().values == untold.learner.state().values
    assert told_update.return_energy_j < 0.97 * untold_update.return_energy_j
    # The diagnostics say which wind the answers flew through.
    assert told.status(1e9).values['mission_wind'] == 'learned'
    assert untold.status(1e9).values['mission_wind'] == 'none'
    # A fresh measured wind comes first (use_wind): the learned one is not flown through.
    calm = ['use_wind=true']
    first, first_update = _box_with_learned_wind(*calm, 'learning.wind_publish_sd_mps=30',
                                                 measured=(0, 0))
    _, alone_update = _box_with_learned_wind(*calm, 'learning.wind_publish_sd_mps=0.01',
                                             measured=(0, 0))
    assert math.isfinite(first.learned_wind_enu()[0])
    assert first_update.return_energy_j == alone_update.return_energy_j
    assert first.status(1e9).values['mission_wind'] == 'measured'
    # In NED the same flight learns the same wind and flies home through it the same way.
    ned, ned_update = _box_with_learned_wind('learning.wind_publish_sd_mps=30', frame='ned')
    assert ned.learned_wind_enu() == pytest.approx((x, y), abs=1e-6)
    assert ned_update.return_energy_j == pytest.approx(told_update.return_energy_j, rel=1e-6)
