"""The evaluation protocol shared by the benchmark, the replay summary and the demo."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.dataset import AlignedFlight
from uav_power_estimator.core.evaluation import flight_errors, in_the_air, metric_mask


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
