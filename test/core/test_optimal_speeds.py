"""Energy per metre and optimal speeds."""

import numpy as np
import pytest

from uav_power_estimator.core import gong
from uav_power_estimator.core.optimal_speeds import (
    energy_per_metre, optimal_speeds, regime_optimal_speeds)


def test_energy_per_metre_is_undefined_at_rest():
    epm = energy_per_metre([100.0, 100.0, 100.0], [0.0, 2.0, -4.0])
    assert np.isnan(epm[0])
    np.testing.assert_allclose(epm[1:], [50.0, 25.0])


def test_optimal_speeds_of_a_known_curve():
    def curve(v):
        return 100.0 + (np.asarray(v) - 5.0) ** 2
    best = optimal_speeds(curve, 20.0)
    assert best.max_endurance_speed_mps == pytest.approx(5.0, abs=1e-4)
    assert best.max_endurance_power_w == pytest.approx(100.0, abs=1e-6)
    # d/dv (100 + (v - 5)^2) / v = 0  ->  v^2 = 125.
    assert best.max_range_speed_mps == pytest.approx(np.sqrt(125.0), abs=1e-4)
    assert best.max_range_energy_per_metre_j == pytest.approx(
        curve(np.sqrt(125.0)) / np.sqrt(125.0), rel=1e-8)


def test_optimal_speed_at_the_bound():
    best = optimal_speeds(lambda v: 50.0 + 0.0 * np.asarray(v), 8.0)
    assert best.max_range_speed_mps == pytest.approx(8.0)


@pytest.mark.parametrize('variant', ['paper', 'continuous'])
def test_regime_optimal_speeds_table1(table1, variant):
    af = table1.airframe
    speeds = regime_optimal_speeds(af, variant=variant)
    forward = speeds['forward']
    grid = np.linspace(0.0, 15.0, 15001)
    power = gong.forward_power(af, grid)
    assert forward.max_endurance_speed_mps == pytest.approx(grid[np.argmin(power)], abs=2e-3)
    assert forward.max_endurance_power_w <= power.min() + 1e-9
    # The paper: the optimal forward speed for range lies beyond 15 m/s for the M210.
    assert forward.max_range_speed_mps == pytest.approx(15.0)
    # Ascent power only grows with speed: best endurance is hover.
    assert speeds['ascent'].max_endurance_speed_mps == pytest.approx(0.0)
    assert speeds['ascent'].max_endurance_power_w == pytest.approx(gong.hover_power(af))
    assert speeds['descent'].upper_bound_mps <= 3.0
