"""The Liu, Sengupta and Kurzhanskiy (2017) baseline."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.liu2017 import (
    angle_of_attack, liu2017_power, liu2017_power_and_angle,
    Liu2017Coefficients)

LIU = Liu2017Coefficients()


def _scalar_power(c, w, v, v_vert):
    """Write the model out with math, solving the angle of attack by bisection."""
    def residual(a):
        return math.tan(a) - c.c4 * v * v / (w - c.c5 * (v * math.cos(a)) ** 2)
    low, high = 0.0, math.pi / 2 - 1e-9
    for _ in range(200):
        mid = 0.5 * (low + high)
        if residual(mid) > 0:
            high = mid
        else:
            low = mid
    a = 0.5 * (low + high)
    t = math.sqrt((w - c.c5 * (v * math.cos(a)) ** 2) ** 2 + (c.c4 * v * v) ** 2)
    induced = c.k1 * t * (v_vert / 2 + math.sqrt((v_vert / 2) ** 2 + t / c.k2 ** 2))
    profile = c.c2 * t ** 1.5 + c.c3 * (v * math.cos(a)) ** 2 * math.sqrt(t)
    return induced + profile + c.c4 * v ** 3


def test_hover_value():
    w = 2.0 * 9.80665
    expected = LIU.k1 * w ** 1.5 / LIU.k2 + LIU.c2 * w ** 1.5
    assert float(liu2017_power(LIU, w, 0.0, 0.0)) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize('v, v_vert', [(3.0, 0.0), (10.0, 1.5), (15.0, -2.0), (7.0, 4.0)])
def test_matches_scalar_reference(v, v_vert):
    c = Liu2017Coefficients(c3=0.01)
    w = 3.71 * 9.80665
    assert float(liu2017_power(c, w, v, v_vert)) == pytest.approx(
        _scalar_power(c, w, v, v_vert), rel=1e-9)


def test_angle_of_attack_solves_its_equation():
    w = 20.0
    v = np.linspace(0.0, 20.0, 21)
    a = angle_of_attack(LIU, w, v)
    np.testing.assert_allclose(np.tan(a) * (w - LIU.c5 * (v * np.cos(a)) ** 2),
                               LIU.c4 * v ** 2, atol=1e-9)


def test_climb_costs_more_than_descent():
    w = 20.0
    p = liu2017_power(LIU, w, 0.0, np.array([-2.0, 0.0, 2.0]))
    assert p[0] < p[1] < p[2]


def test_warm_started_angle_equals_cold_start():
    v = np.linspace(0.0, 20.0, 201)
    w = np.full(v.shape, 30.0)
    cold = angle_of_attack(LIU, w, v)
    other = Liu2017Coefficients(c4=0.05, c5=0.06)
    warm = angle_of_attack(LIU, w, v, initial_angle_rad=angle_of_attack(other, w, v))
    assert np.max(np.abs(warm - cold)) < 1e-11
    power, angle = liu2017_power_and_angle(LIU, w, v, 0.5, initial_angle_rad=cold)
    assert power == pytest.approx(liu2017_power(LIU, w, v, 0.5), rel=1e-12)
    assert angle == pytest.approx(cold, abs=1e-12)
