"""The node benchmark's baseline has the node's ROS interface, so that only estimation differs."""

from pathlib import Path
import sys

import pytest
from rclpy.parameter import Parameter

from uav_power_estimator.core.config import read_parameter_file
from uav_power_estimator.ros.node import PowerEstimatorNode

pytestmark = [pytest.mark.ros, pytest.mark.usefixtures('ros_context')]

BENCHMARKS = Path(__file__).resolve().parents[2] / 'benchmarks'


def _interface(node):
    return (sorted((s.topic_name, s.msg_type.__name__) for s in node.subscriptions),
            sorted(t.timer_period_ns for t in node.timers),
            sorted(s.srv_name.rsplit('/', 1)[-1] for s in node.services),
            sorted((p.topic_name, p.msg_type.__name__) for p in node.publishers))


def test_the_bare_node_has_the_node_benchmarks_node_interface(repo_root, monkeypatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    from bare_node import BareNode
    values = read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')  # the benchmark's
    node = PowerEstimatorNode(parameter_overrides=[
        Parameter(name, value=value) for name, value in values.items()])
    bare = BareNode()
    # The benchmark's accelerometer case: the thrust's exponent on, and the imu topic.
    thrust = PowerEstimatorNode(parameter_overrides=[
        Parameter(name, value=value) for name, value in values.items()]
        + [Parameter('model.thrust_exponent', value=1.0)], node_name='thrust')
    bare_imu = BareNode(imu=True)
    try:
        assert _interface(bare) == _interface(node)
        assert _interface(bare_imu) == _interface(thrust) != _interface(node)
    finally:
        for each in (node, bare, thrust, bare_imu):
            each.destroy_node()
        sys.modules.pop('bare_node', None)
