"""The thrust's factor from the accelerometer (core.thrust) and power/adapted with it."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.config import config_from_mapping, read_parameter_file
from uav_power_estimator.core.estimator import Estimator
from uav_power_estimator.core.samples import BatterySample, ImuSample, VelocitySample
from uav_power_estimator.core.thrust import ThrustFactor

G = 9.80665
VOLTAGE_V = 22.0


def _factor(exponent, tau=0.0, *, settled=True):
    """Return a factor that has read 12 s of level flight at 10 Hz, to 12 s (settled)."""
    thrust = ThrustFactor()
    thrust.reconfigure(exponent=exponent, time_constant_s=tau, gravity_mps2=G)
    if settled:
        for i in range(120):
            assert thrust.add(ImuSample(0.1 + 0.1 * i, 0.0, 0.0, G)) == ''
    return thrust


def test_the_factor_is_the_specific_force_over_g_to_the_exponent_in_any_frame():
    thrust = _factor(1.2, settled=False)
    assert thrust.factor(21.0, 0.5) == 1.0 and thrust.state == 'none'
    thrust = _factor(1.2)
    assert thrust.state == 'on'
    # FRD at rest reads -g on z, FLU +g: the magnitude is the same, tilted or not.
    assert thrust.add(ImuSample(21.0, 0.0, 0.0, -1.1 * G)) == ''
    assert thrust.factor(21.0, 0.5) == pytest.approx(1.1 ** 1.2, rel=1e-12)
    assert thrust.add(ImuSample(22.0, 0.6 * G, 0.0, 0.8 * 1.1 * G)) == ''
    assert thrust.factor(22.0, 0.5) == pytest.approx(
        math.hypot(0.6, 0.88) ** 1.2, rel=1e-12)
    assert thrust.ratio() == pytest.approx(math.hypot(0.6, 0.88))


def test_off_stale_or_unknown_the_factor_is_one():
    off = _factor(0.0)
    off.add(ImuSample(21.0, 0.0, 0.0, 1.3 * G))
    assert off.factor(21.0, 0.5) == 1.0 and off.state == 'off'
    on = _factor(1.0)
    on.add(ImuSample(21.0, 0.0, 0.0, 1.08 * G))
    assert on.factor(21.4, 0.5) == pytest.approx(1.08)
    assert on.factor(21.6, 0.5) == 1.0  # older than the stale timeout


def test_the_mean_follows_a_step_with_its_time_constant():
    thrust = _factor(1.0, tau=0.1)
    thrust.add(ImuSample(21.0, 0.0, 0.0, G))
    thrust.add(ImuSample(21.05, 0.0, 0.0, 1.2 * G))
    weight = 1.0 - math.exp(-0.5)
    assert thrust.factor(21.05, 0.5) == pytest.approx(1.0 + 0.2 * weight, rel=1e-12)
    for i in range(2, 201):  # a 200 Hz IMU holding 1.2 g for a second: ten time constants
        thrust.add(ImuSample(21.0 + 0.005 * i, 0.0, 0.0, 1.2 * G))
    assert thrust.factor(22.0, 0.5) == pytest.approx(1.2 - 0.2 * math.exp(-10.0), rel=1e-9)


def test_a_factor_waits_to_know_its_accelerometer_and_starts_again_after_a_silence():
    thrust = _factor(1.0, settled=False)
    for i in range(99):
        thrust.add(ImuSample(1.0 + 0.1 * i, 0.0, 0.0, 1.05 * G))
        assert thrust.state == 'settling' and thrust.factor(1.0 + 0.1 * i, 0.5) == 1.0
    thrust.add(ImuSample(11.0, 0.0, 0.0, 1.05 * G))
    assert thrust.state == 'on' and thrust.factor(11.0, 0.5) == pytest.approx(1.05)
    thrust.add(ImuSample(40.0, 0.0, 0.0, 1.05 * G))  # after 29 s of nothing
    assert thrust.state == 'settling'


@pytest.mark.parametrize('readings, state', [
    # A flight's gusts: 0.05 g of spread about 1 g.
    (lambda i: 1.0 + 0.07 * math.sin(0.7 * i), 'on'),
    # One raw sample of a vibrating frame now and then: the shaking, not the thrust.
    (lambda i: 1.0 + (0.6 if i % 2 else -0.5), 'noisy'),
    # Rectified vibration, or a scale error: 1.3 g on average.
    (lambda i: 1.3 + 0.02 * math.sin(i), 'noisy'),
])
def test_an_accelerometer_that_reads_vibration_leaves_the_factor_at_one(readings, state):
    thrust = _factor(1.0, settled=False)
    for i in range(300):
        thrust.add(ImuSample(1.0 + 0.1 * i, 0.0, 0.0, readings(i) * G))
    assert thrust.state == state
    factor = thrust.factor(30.9, 0.5)
    assert factor == (pytest.approx(readings(299)) if state == 'on' else 1.0)
    assert thrust.spread_g < 0.06 if state == 'on' else True


@pytest.mark.parametrize('sample, reason', [
    (ImuSample(21.0, math.nan, 0.0, G), 'non_finite'),
    (ImuSample(21.0, 0.0, math.inf, G), 'non_finite'),
    (ImuSample(0.0, 0.0, 0.0, G), 'zero_stamp'),
    (ImuSample(21.0, 0.1, 0.2, 0.3), 'gravity_removed'),
    (ImuSample(21.0, 0.0, 0.0, 12.0 * G), 'absurd_acceleration'),
])
def test_a_bad_sample_is_refused_and_leaves_the_mean(sample, reason):
    thrust = _factor(1.0)
    assert thrust.add(ImuSample(20.5, 0.0, 0.0, 1.1 * G)) == ''
    assert thrust.add(sample) == reason
    assert thrust.factor(20.6, 0.5) == pytest.approx(1.1)


def test_a_sample_out_of_order_is_refused():
    thrust = _factor(1.0)
    thrust.add(ImuSample(22.0, 0.0, 0.0, G))
    assert thrust.add(ImuSample(22.0, 0.0, 0.0, 1.5 * G)) == 'out_of_order'
    assert thrust.add(ImuSample(21.0, 0.0, 0.0, 1.5 * G)) == 'out_of_order'


@pytest.fixture()
def base(repo_root):
    return read_parameter_file(repo_root / 'config' / 'dji_matrice100_base.yaml')


def _fly(estimator, *, g_of, power_of, imu=True, seconds=120.0):
    """Level flight at 6 m/s, 10 Hz; the IMU reads g_of(t) g; return the adapted powers."""
    adapted = []
    rng = np.random.default_rng(3)
    for i in range(int(seconds * 10)):
        t = 1.0 + 0.1 * i
        g = g_of(t)
        if imu:
            estimator.add_imu(ImuSample(t, 0.0, 0.0, -g * G))
        estimator.add_velocity(VelocitySample(t + 0.001, 6.0, 0.0, 0.0))
        power = power_of(t, g) * (1.0 + 0.01 * rng.standard_normal())
        update = estimator.add_battery(BatterySample(t + 0.002, VOLTAGE_V, -power / VOLTAGE_V))
        adapted.append(update.adapted_power_w)
    return np.array(adapted)


def test_the_learner_learns_the_power_at_the_weight_and_the_adapted_power_follows_the_thrust(
        base):
    """
    Gusts that the accelerometer sees move the power as (|f| / g)^k.

    With the exponent, the learner is taught the measured power over the factor: what it
    learns is the same as from a flight without the gusts, and ``power/adapted`` is that
    learned power times the factor. Without it, the adapted power cannot follow them.
    """
    exponent = 1.0
    config = config_from_mapping(dict(base, **{'model.thrust_exponent': exponent,
                                               'learning.enabled': True}))
    steady_w = 1.15 * Estimator(config).model.power(6.0, 0.0)[0]

    def gusty(t):
        return 1.0 + 0.08 * math.sin(1.3 * t)

    def power_of(t, g):
        return steady_w * g ** exponent

    with_thrust = Estimator(config)
    adapted = _fly(with_thrust, g_of=gusty, power_of=power_of)
    calm = Estimator(config)
    _fly(calm, g_of=lambda t: 1.0, power_of=power_of)
    assert with_thrust.learner.values == pytest.approx(calm.learner.values, abs=0.01)
    late = slice(600, None)
    factors = np.array([gusty(1.0 + 0.1 * i) for i in range(1200)])[late]
    truth = steady_w * factors
    assert np.mean(np.abs(adapted[late] / truth - 1.0)) < 0.01
    blind = Estimator(config_from_mapping(dict(base, **{'learning.enabled': True})))
    blind_adapted = _fly(blind, g_of=gusty, power_of=power_of)
    assert np.mean(np.abs(blind_adapted[late] / truth - 1.0)) > 0.03
    assert with_thrust.accepted_counts()['imu'] == 1200


def test_with_the_exponent_off_the_imu_changes_nothing(base):
    config = config_from_mapping(dict(base, **{'learning.enabled': True}))
    args = {'g_of': lambda t: 1.0 + 0.1 * math.sin(t), 'power_of': lambda t, g: 500.0 * g}
    with_imu = _fly(Estimator(config), **args)
    without = _fly(Estimator(config), imu=False, **args)
    assert with_imu.tobytes() == without.tobytes()


def test_a_bad_imu_message_is_counted_and_never_raises(base):
    estimator = Estimator(config_from_mapping(dict(base, **{'model.thrust_exponent': 1.0})))
    assert not estimator.add_imu(ImuSample(1.0, 0.0, 0.0, 0.0))
    assert not estimator.add_imu(ImuSample(1.0, math.nan, 0.0, G))
    assert estimator.add_imu(ImuSample(1.0, 0.0, 0.0, G))
    assert estimator.rejected_counts() == {'imu.gravity_removed': 1, 'imu.non_finite': 1}
    assert estimator.status(1.0).values['accepted.imu'] == '1'
