"""The imu input over DDS: power/adapted follows the thrust with model.thrust_exponent."""

import pytest
from rclpy.parameter import Parameter
from support.ros_harness import battery, Harness, imu, status_values, twist

from uav_power_estimator.core.config import read_parameter_file
from uav_power_estimator.ros.node import PowerEstimatorNode

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]


def _now(node):
    return node.get_clock().now().nanoseconds * 1e-9


def _published(tester, make, count):
    """Publish the next inputs; return whether ``count`` adapted powers came back."""
    for msg in make(0.001 * len(tester.received['power/adapted'])):
        getattr(tester, 'velocity' if hasattr(msg, 'twist') else 'battery').publish(msg)
    tester.spin_for(0.05)
    return len(tester.received['power/adapted']) >= count


def test_the_imu_scales_the_adapted_power_by_the_thrust_and_a_bad_one_is_counted(repo_root):
    """model.thrust_exponent over DDS: the node subscribes ``imu`` and reads its |f|."""
    values = read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')
    values.update({'model.thrust_exponent': 1.5, 'learning.enabled': False,
                   'model.specific_force_time_constant_s': 0.0, 'diagnostics.rate_hz': 20.0,
                   'estimator.stale_timeout_s': 1.0})
    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    tester = Harness(extra_nodes=[node])
    try:
        assert tester.wait_for_matching(), 'DDS discovery did not match the topics'
        _fly(node, tester)
    finally:
        tester.destroy()
        node.destroy_node()


def test_without_the_exponent_the_node_does_not_subscribe_the_imu(repo_root):
    values = read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')
    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    tester = Harness(extra_nodes=[node])
    try:
        assert tester.wait_for_matching(), 'DDS discovery did not match the topics'
        tester.spin_for(0.3)
        assert tester.imu.get_subscription_count() == 0
    finally:
        tester.destroy()
        node.destroy_node()


def _fly(node, tester):
    assert tester.spin_until(lambda: tester.imu.get_subscription_count() > 0)
    t0 = _now(node)
    # 12 s of level flight first: the factor waits to know its accelerometer.
    for i in range(13):
        tester.imu.publish(imu(t0 - 12.0 + i, 0.0, 0.0, -9.80665))
        tester.spin_for(0.01)
    assert tester.spin_until(lambda: node.estimator.accepted_counts()['imu'] >= 12)
    ratios = []

    def make(dt):
        # FRD at 1.2 g, as PX4 reads a pull-up; then a gravity-free reading, refused.
        tester.imu.publish(imu(t0 + dt, 0.0, 0.0, -1.2 * 9.80665))
        tester.imu.publish(imu(t0 + dt + 0.0002, 0.0, 0.0, 0.01))
        tester.spin_for(0.02)
        if tester.received['power/predicted'] and tester.received['power/adapted']:
            ratios.append(tester.received['power/adapted'][-1]
                          / tester.received['power/predicted'][-1])
        return [twist(t0 + dt + 0.0005, 0.0, 0.0, 0.0), battery(t0 + dt + 0.0008, 22.0, -20.0)]
    assert tester.spin_until(lambda: _published(tester, make, 3))
    assert ratios and ratios[-1] == pytest.approx(1.2 ** 1.5, rel=1e-9)
    assert tester.spin_until(lambda: tester.latest_status() is not None and status_values(
        tester.latest_status()).get('rejected.imu.gravity_removed', '0') != '0')
    assert int(status_values(tester.latest_status())['accepted.imu']) >= 1
