"""wind/estimated over DDS: published with learning.wind_sd_mps, NaN until the wind is told."""

import math

from geometry_msgs.msg import Vector3Stamped
import pytest
from rclpy.parameter import Parameter
from support.ros_harness import battery, Harness, twist

from uav_power_estimator.core.config import read_parameter_file
from uav_power_estimator.ros.node import PowerEstimatorNode

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]


@pytest.mark.parametrize('wind_sd', [5.0, 0.0])
def test_the_learned_wind_is_published_only_when_learned(repo_root, wind_sd):
    values = read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')
    values['learning.wind_sd_mps'] = wind_sd
    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    tester = Harness(extra_nodes=[node])
    winds = []
    tester.node.create_subscription(Vector3Stamped, 'wind/estimated', winds.append, 10)
    try:
        assert tester.wait_for_matching()
        assert tester.spin_until(lambda: tester.node.count_publishers('wind/estimated') == 1)
        start = node.get_clock().now().nanoseconds * 1e-9

        def feed():
            t = start + 0.05 * len(tester.received['power/measured'])
            tester.velocity.publish(twist(t, 6.0, 0.0, 0.0))
            tester.battery.publish(battery(t + 0.001, 22.0, -15.0))
            tester.spin_for(0.05)
            return len(tester.received['power/measured']) >= 10
        assert tester.spin_until(feed)
        tester.spin_for(0.3)
        if wind_sd:
            assert winds and all(w.header.frame_id == 'enu' for w in winds)
            # One heading for half a second tells no wind: NaN, not a guess.
            assert all(math.isnan(w.vector.x) and math.isnan(w.vector.y) for w in winds)
        else:
            assert winds == []
    finally:
        tester.destroy()
        node.destroy_node()
