"""The wind told by an airspeed's magnitude (core.airspeed_wind), on flights made up."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.airspeed_wind import airspeed_wind, MIN_SAMPLES


def _box(headings_deg, *, speed=8.0, wind=(3.0, -2.0), wash=3.5, noise=0.3, each=100, seed=2):
    rng = np.random.default_rng(seed)
    angle = np.radians(np.repeat(np.asarray(headings_deg, dtype=float), each))
    vx, vy = speed * np.sin(angle), speed * np.cos(angle)
    air = np.sqrt((vx - wind[0]) ** 2 + (vy - wind[1]) ** 2 + wash * wash)
    return vx, vy, air + rng.normal(0.0, noise, air.size)


@pytest.mark.parametrize('wind', [(3.0, -2.0), (-6.0, 1.0), (0.0, 0.0)])
def test_a_box_of_headings_gives_the_wind_and_the_wash(wind):
    found = airspeed_wind(*_box([0, 90, 180, 270] * 2, wind=wind))
    assert math.hypot(found.x_mps - wind[0], found.y_mps - wind[1]) < 0.2, found
    assert max(found.sd_mps) < 0.1 and found.samples == 800
    if wind != (0.0, 0.0):  # calm, a^2 - |v|^2 is c and the noise: nothing to explain
        assert found.r2 > 0.8
    assert found.steady_mps2 == pytest.approx(wind[0] ** 2 + wind[1] ** 2 + 3.5 ** 2, abs=1.0)
    assert found.speed_mps == pytest.approx(math.hypot(*wind), abs=0.2)


def test_one_heading_does_not_tell_the_wind_across_it():
    # Flying north, a wind east changes a^2 - |v|^2 only through c: the east component is
    # not told, and its standard deviation says so (or it is left unsolved).
    vx, vy, air = _box([0] * 4)
    found = airspeed_wind(vx, vy, air)
    assert not max(found.sd_mps) < 1.0


def test_too_few_samples_or_only_nan_give_no_wind():
    vx, vy, air = _box([0, 90, 180, 270], each=(MIN_SAMPLES - 1) // 4)
    assert math.isnan(airspeed_wind(vx, vy, air).x_mps)
    vx, vy, air = _box([0, 90, 180, 270])
    air[:] = np.nan
    assert airspeed_wind(vx, vy, air).samples == 0


def test_non_finite_samples_are_left_out():
    vx, vy, air = _box([0, 90, 180, 270])
    clean = airspeed_wind(vx, vy, air)
    air[::7] = np.nan
    vx[3] = np.inf
    found = airspeed_wind(vx, vy, air)
    assert found.samples < clean.samples
    assert math.hypot(found.x_mps - clean.x_mps, found.y_mps - clean.y_mps) < 0.1
