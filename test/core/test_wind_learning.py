"""The wind learned from the power in flight (core.wind_learning), on flights made up."""

import math
from pathlib import Path
import random

import pytest

from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.core.parameters import default_of
from uav_power_estimator.core.wind_learning import WindLearner

MODEL = build_power_model(load_config(
    Path(__file__).resolve().parents[2] / 'config' / 'paper_table1.yaml'))


def level(h):
    return float(MODEL.power(h, 0.0)[0])


def _fly(learner, headings_deg, *, wind, speed=8.0, seconds_each=30.0, noise_w=3.0, seed=1):
    rng = random.Random(seed)
    t = 0.0
    for heading in headings_deg:
        for _ in range(int(seconds_each * 10)):
            t += 0.1
            gx = speed * math.sin(math.radians(heading))
            gy = speed * math.cos(math.radians(heading))
            measured = level(math.hypot(gx - wind[0], gy - wind[1])) + rng.gauss(0.0, noise_w)
            learner.update(t, measured, gx, gy, level_power=level,
                           hover_w=MODEL.hover_power_w, teach=True)
    return learner


def _learner():
    return WindLearner(prior_sd_mps=5.0, drift_mps_per_min=0.2, noise_fraction=0.05,
                       publish_sd_mps=default_of('learning.wind_publish_sd_mps'))


@pytest.mark.parametrize('wind', [(3.0, -2.0), (-4.0, 1.0), (0.0, 0.0)])
def test_a_box_of_headings_tells_the_wind(wind):
    # The paper's airframe draws 195 to 227 W from 8 to 14 m/s through the air: a wind of
    # a few m/s moves the power by a few watts against 3 W of noise.
    learner = _fly(_learner(), [0, 90, 180, 270] * 3, wind=wind, speed=10.0)
    x, y = learner.estimate()
    assert learner.observable
    assert math.hypot(x - wind[0], y - wind[1]) < 1.0, (x, y)


def test_one_heading_alone_does_not_tell_the_wind_across_it():
    learner = _fly(_learner(), [90] * 8, wind=(0.0, 3.0))  # flying east, wind northward
    # Across the track the power hardly changes, and along it a wind is a bias of the
    # model's: neither is told.
    assert min(learner.sd_mps) > 1.5
    assert not learner.observable and all(map(math.isnan, learner.estimate()))


def test_the_publishing_threshold_says_when_the_estimate_is_told_not_what_it_is():
    learner = _fly(_learner(), [90] * 8, wind=(0.0, 3.0))
    state = (learner.x, learner.y, learner.sd_mps)
    learner.publish_sd_mps = max(learner.sd_mps) * 1.01
    assert learner.observable and learner.estimate() == (learner.x, learner.y)
    assert (learner.x, learner.y, learner.sd_mps) == state


def test_a_new_publishing_threshold_keeps_the_wind_learned_so_far():
    from uav_power_estimator.core.estimator import Estimator
    from uav_power_estimator.core.samples import BatterySample, VelocitySample
    table1 = Path(__file__).resolve().parents[2] / 'config' / 'paper_table1.yaml'
    settings = ['learning.wind_sd_mps=5.0', 'learning.power_noise_fraction=0.05']
    estimator = Estimator(load_config(table1, settings))
    t = 100.0
    for _ in range(600):
        t += 0.1
        estimator.add_velocity(VelocitySample(t, 8.0, 0.0, 0.0))
        estimator.add_battery(BatterySample(t + 0.01, 22.0, -level(8.0) / 22.0 - 1.0))
    assert all(map(math.isnan, estimator.learned_wind_enu()))  # one heading: not told
    estimator.reconfigure(load_config(table1, settings + ['learning.wind_publish_sd_mps=30']))
    x, y = estimator.learned_wind_enu()
    assert math.isfinite(x) and math.isfinite(y) and (x, y) != (0.0, 0.0)
    estimator.reconfigure(load_config(table1, settings))
    assert all(map(math.isnan, estimator.learned_wind_enu()))


def test_samples_out_of_level_flight_or_below_walking_pace_teach_nothing():
    learner = _learner()
    assert not learner.update(1.0, 400.0, 5.0, 0.0, level_power=level,
                              hover_w=MODEL.hover_power_w, teach=False)
    assert not learner.update(1.1, 400.0, 0.1, 0.1, level_power=level,
                              hover_w=MODEL.hover_power_w, teach=True)
    assert not learner.update(1.2, math.nan, 5.0, 0.0, level_power=level,
                              hover_w=MODEL.hover_power_w, teach=True)
    assert learner.samples == 0 and (learner.x, learner.y) == (0.0, 0.0)
    # Time passing widens it again, up to the prior and no further.
    before = learner.sd_mps
    learner.update(1000.0, math.nan, 0.0, 0.0, level_power=level,
                   hover_w=MODEL.hover_power_w, teach=True)
    assert learner.sd_mps == before == (5.0, 5.0)


def test_the_estimator_learns_the_wind_of_an_airframe_whose_power_tells_it():
    """A draggy airframe flies a box through a 4 m/s wind: the estimator publishes it."""
    from uav_power_estimator.core.estimator import Estimator
    from uav_power_estimator.core.samples import BatterySample, VelocitySample
    table1 = Path(__file__).resolve().parents[2] / 'config' / 'paper_table1.yaml'
    draggy = ['airframe.fuselage_flat_plate_area_horizontal_m2=0.08',
              'battery.energy_wh=500.0']
    truth = build_power_model(load_config(table1, draggy))
    estimator = Estimator(load_config(table1, draggy + ['learning.wind_sd_mps=5.0',
                                                        'learning.power_noise_fraction=0.05']))
    wind = (-3.0, 2.5)
    rng = random.Random(3)
    t, published = 100.0, []
    for heading in [0, 90, 180, 270] * 6:
        gx, gy = 8.0 * math.sin(math.radians(heading)), 8.0 * math.cos(math.radians(heading))
        for _ in range(300):  # 30 s a side at 10 Hz
            t += 0.1
            estimator.add_velocity(VelocitySample(t, gx, gy, 0.0))
            power = float(truth.power(math.hypot(gx - wind[0], gy - wind[1]), 0.0)[0])
            estimator.add_battery(BatterySample(t + 0.01, 22.0,
                                                -(power + rng.gauss(0.0, 5.0)) / 22.0))
            published.append(estimator.learned_wind_enu())
    assert all(map(math.isnan, published[0]))  # not known at first
    x, y = published[-1]
    # Within 1.5 m/s of a 3.9 m/s wind: the airframe's learner, which learns its forward
    # power at the ground speed, takes part of the wind along the first legs as the
    # airframe's own (docs/learning.md).
    assert math.hypot(x - wind[0], y - wind[1]) < 1.5, (x, y)
    assert x * wind[0] + y * wind[1] > 0.8 * math.hypot(x, y) * math.hypot(*wind)
    # In NED the same flight gives the same wind east and north.
    ned = Estimator(load_config(table1, draggy + ['learning.wind_sd_mps=5.0',
                                                  'learning.power_noise_fraction=0.05',
                                                  'velocity_frame=ned']))
    rng = random.Random(3)
    t = 100.0
    for heading in [0, 90, 180, 270] * 6:
        gx, gy = 8.0 * math.sin(math.radians(heading)), 8.0 * math.cos(math.radians(heading))
        for _ in range(300):
            t += 0.1
            ned.add_velocity(VelocitySample(t, gy, gx, 0.0))  # north, east, down
            power = float(truth.power(math.hypot(gx - wind[0], gy - wind[1]), 0.0)[0])
            ned.add_battery(BatterySample(t + 0.01, 22.0, -(power + rng.gauss(0.0, 5.0)) / 22.0))
    assert ned.learned_wind_enu() == pytest.approx((x, y), abs=1e-9)


def test_a_reconfiguration_keeps_the_wind_unless_its_settings_change():
    from uav_power_estimator.core.estimator import Estimator
    table1 = Path(__file__).resolve().parents[2] / 'config' / 'paper_table1.yaml'
    on = ['learning.wind_sd_mps=5.0']
    estimator = Estimator(load_config(table1, on))
    learner = estimator._learned.wind
    estimator.reconfigure(load_config(table1, on + ['airframe.payload_kg=0.5']))
    assert estimator._learned.wind is learner  # the wind's settings held
    estimator.reconfigure(load_config(table1, on + ['learning.wind_drift_mps_per_min=1.0']))
    assert estimator._learned.wind is not learner and estimator._learned.wind is not None
    estimator.reconfigure(load_config(table1))
    assert estimator._learned.wind is None
