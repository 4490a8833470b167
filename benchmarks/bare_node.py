#!/usr/bin/env python3
"""
Baseline for the node benchmark: the same topics as power_estimator, no estimation.

It subscribes what power_estimator subscribes and publishes as many messages on the same
topics, with constant values.
"""

import sys

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TwistStamped
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import BatteryState
from std_msgs.msg import Float64


class BareNode(Node):
    """The same topics as power_estimator, constant outputs."""

    def __init__(self) -> None:
        """Create the subscriptions, publishers and the diagnostics timer."""
        super().__init__('bare_node')
        self.create_subscription(TwistStamped, 'velocity', self._on_velocity,
                                 qos_profile_sensor_data)
        self.create_subscription(BatteryState, 'battery', self._on_battery,
                                 qos_profile_sensor_data)
        self._predicted = self.create_publisher(Float64, 'power/predicted', 10)
        self._measured = self.create_publisher(Float64, 'power/measured', 10)
        self._time = self.create_publisher(Float64, 'endurance/time_remaining', 10)
        self._range = self.create_publisher(Float64, 'endurance/range_remaining', 10)
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_timer(1.0, self._on_timer)

    def _on_velocity(self, msg: TwistStamped) -> None:
        self._predicted.publish(Float64(data=1.0))

    def _on_battery(self, msg: BatteryState) -> None:
        self._measured.publish(Float64(data=msg.voltage * -msg.current))
        self._time.publish(Float64(data=1.0))
        self._range.publish(Float64(data=1.0))

    def _on_timer(self) -> None:
        self._diagnostics.publish(DiagnosticArray(status=[DiagnosticStatus(name='bare')]))


def main() -> int:
    """Spin the bare node until Ctrl-C."""
    rclpy.init()
    executor = SingleThreadedExecutor()
    node = None
    try:
        node = BareNode()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
