"""The wind learned from the power in flight (core.wind_learning), on flights made up."""

import math
from pathlib import Path
import random

import pytest

from uav_power_estimator.core.config import build_power_model, load_config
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
    return WindLearner(prior_sd_mps=5.0, drift_mps_per_min=0.2, noise_fraction=0.05)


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
    sd_x, sd_y = learner.sd_mps
    assert sd_y > 2.0 * sd_x  # across the track the power hardly changes
    assert not learner.observable and all(map(math.isnan, learner.estimate()))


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
