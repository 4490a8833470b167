"""The ratio learner: measured over predicted power, learnt in steady level flight only."""

import math

import pytest

from uav_power_estimator.core.estimator_settings import EstimatorSettings
from uav_power_estimator.core.power_ratio import RatioLearner

SETTINGS = EstimatorSettings(ratio_time_constant_s=10.0, ratio_min=0.5, ratio_max=2.0,
                             ratio_max_vertical_speed_mps=0.5,
                             ratio_max_dynamic_fraction=0.1)


def _learn(learner, stamp, measured, predicted=400.0, steady=400.0, vertical=0.0):
    learner.update(stamp, measured, predicted, steady, vertical, SETTINGS)


def test_it_starts_at_one_and_takes_the_first_ratio_whole():
    learner = RatioLearner()
    assert learner.ratio == 1.0 and learner.samples == 0
    _learn(learner, 0.0, 480.0)
    assert learner.ratio == pytest.approx(1.2) and learner.instant == pytest.approx(1.2)


def test_before_a_time_constant_it_is_the_plain_mean_then_exponential():
    learner = RatioLearner()
    for i, measured in enumerate((440.0, 480.0, 520.0)):
        _learn(learner, 0.1 * i, measured)
    assert learner.ratio == pytest.approx(1.2)  # mean of 1.1, 1.2, 1.3
    stamp = 0.2
    for _ in range(400):
        stamp += 0.1
        _learn(learner, stamp, 600.0)
    assert learner.ratio == pytest.approx(1.5, abs=1e-3)
    before = learner.ratio
    _learn(learner, stamp + 1.0, 400.0)  # one second later, at a ratio of 1
    assert learner.ratio == pytest.approx(before + (1.0 - math.exp(-0.1)) * (1.0 - before))


def test_it_learns_nothing_on_the_ground_in_climbs_or_in_manoeuvres():
    learner = RatioLearner()
    _learn(learner, 0.0, 100.0)  # below half the prediction: on the ground
    _learn(learner, 1.0, 480.0, vertical=2.0)  # climbing
    _learn(learner, 2.0, 480.0, predicted=500.0, steady=400.0)  # dynamic terms 25 %
    assert learner.samples == 0 and learner.ratio == 1.0
    assert learner.instant == pytest.approx(480.0 / 500.0)


def test_each_ratio_is_clamped_and_an_unknown_one_is_nan():
    learner = RatioLearner()
    _learn(learner, 0.0, 1200.0)  # 3 clamped to 2
    assert learner.ratio == 2.0 and learner.instant == 3.0
    _learn(learner, 1.0, math.nan)
    assert math.isnan(learner.instant) and learner.ratio == 2.0
    learner.undefined()
    assert math.isnan(learner.instant) and learner.samples == 1
