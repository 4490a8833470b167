"""
The trends of the paper's Fig. 8, reproduced with config/paper_table1.yaml.

And the two places where the faithful model disagrees with the paper's prose, measured
(the README quotes the same numbers).
"""

import numpy as np
import pytest

from uav_power_estimator.core.gong import hover_power
from uav_power_estimator.core.study import regime_curve

ROTORS = [4, 6, 8, 10, 12]


def _power(config, regime, speed):
    table = regime_curve(config, regime, [speed], rotors=ROTORS)
    return table.power_w


def test_forward_power_falls_then_rises_above_hover(table1):
    table = regime_curve(table1, 'forward', np.arange(0.0, 15.01, 0.25))
    power = table.power_w
    hover = hover_power(table1.airframe)
    lowest = int(np.argmin(power))
    assert 0 < lowest < power.size - 1
    assert np.all(np.diff(power[:lowest + 1]) < 0)
    assert np.all(np.diff(power[lowest:]) > 0)
    assert power[-1] > hover


@pytest.mark.parametrize('regime, speed', [('forward', 9.0), ('ascent', 2.5)])
def test_power_falls_with_rotor_count(table1, regime, speed):
    assert np.all(np.diff(_power(table1, regime, speed)) < 0)


@pytest.mark.parametrize('regime, speed', [('forward', 12.0), ('ascent', 4.0)])
def test_power_falls_then_rises_with_rotor_count(table1, regime, speed):
    power = _power(table1, regime, speed)
    lowest = int(np.argmin(power))
    assert 0 < lowest < len(ROTORS) - 1
    assert np.all(np.diff(power[:lowest + 1]) < 0) and np.all(np.diff(power[lowest:]) > 0)


@pytest.mark.parametrize('speed', [0.5, 1.0, 2.0, 2.5])
def test_descent_power_falls_with_rotor_count(table1, speed):
    assert np.all(np.diff(_power(table1, 'descent', speed)) < 0)


def test_disagreements_with_the_prose(table1):
    # At 3 m/s of ascent the power rises slightly from 10 to 12 rotors.
    power = _power(table1, 'ascent', 3.0)
    assert power[4] - power[3] == pytest.approx(2.7, abs=0.1)
    # The faithful descent power lies above hover, by the double-counted induced power.
    hover = hover_power(table1.airframe)
    descent = regime_curve(table1, 'descent', [1.0]).power_w[0]
    assert descent - hover == pytest.approx(69.4, abs=0.1)
