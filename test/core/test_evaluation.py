"""The evaluation protocol of the benchmarks, and the airborne rule of the online tools."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.airborne import in_the_air
from uav_power_estimator.core.dataset import AlignedFlight
from uav_power_estimator.core.evaluation import (
    armed_from_power, flight_errors, future_means, metric_mask, px4_average_current)


@pytest.mark.parametrize('measured, predicted, expected', [
    (460.0, 470.0, True),
    (236.0, 470.0, True),
    (235.0, 470.0, False),    # exactly half: on the ground or a dropout
    (3.0, 470.0, False),      # motors idling on the ground
    (math.nan, 470.0, False),  # current unmeasured
    (460.0, math.nan, False),  # no prediction yet
    (460.0, 0.0, False),
])
def test_in_the_air(measured, predicted, expected):
    assert in_the_air(measured, predicted) is expected


def test_metric_mask_height_and_dropouts():
    height = np.array([0.0, 8.0, 9.0, 10.0, 10.0, math.nan])
    power = np.array([30.0, 480.0, 500.0, 20.0, 490.0, 500.0])
    flight = AlignedFlight(np.arange(6.0), np.zeros(6), np.zeros(6), power, height,
                           np.full(6, 36.0))
    assert metric_mask(flight).tolist() == [False, True, True, False, True, False]


def test_flight_errors():
    stamp = np.array([0.0, 1.0, 2.0])
    measured = np.array([100.0, 100.0, 100.0])
    mape, energy = flight_errors(stamp, measured, np.array([110.0, 90.0, 110.0]))
    assert mape == pytest.approx(10.0)
    # Trapezoid: predicted 200 J against measured 200 J.
    assert energy == pytest.approx(0.0, abs=1e-12)


def test_future_means_of_a_step():
    stamp = np.arange(0.0, 100.0)
    power = np.where(stamp < 50.0, 100.0, 200.0)
    means = future_means(stamp, power, stamp[-1], 10.0)
    assert means[0] == pytest.approx(100.0) and means[50] == pytest.approx(200.0)
    # [45, 55]: 4 s at 100, the ramp 49 to 50 at 150 on average, 5 s at 200.
    assert means[45] == pytest.approx((4 * 100.0 + 150.0 + 5 * 200.0) / 10.0)
    assert math.isfinite(means[89]) and np.isnan(means[90:]).all()


def test_px4_average_current_is_its_50_s_filter_while_armed():
    stamp = np.arange(0.0, 200.0)
    current = np.full(200, 20.0)
    current[150:] = -5.0  # regenerating: PX4 takes max(current, 0)
    current[10] = math.nan
    armed = stamp >= 20.0
    average = px4_average_current(stamp, current, armed, 15.0)
    assert (average[:21] == 15.0).all()  # disarmed, then the first armed sample
    expected = 15.0
    for _ in range(21, 150):
        expected += (20.0 - expected) / 51.0  # alpha = dt / (dt + 50 s), dt 1 s
    assert average[149] == pytest.approx(expected)
    assert average[199] < average[149] and average[199] > 0.0


def test_armed_from_the_first_spin_up_on():
    power = np.array([5.0, 20.0, 150.0, 30.0, math.nan, 400.0])
    assert armed_from_power(power).tolist() == [False, False, True, True, True, True]
