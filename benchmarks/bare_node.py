#!/usr/bin/env python3
"""
Baseline for the node benchmark: the same ROS interface as power_estimator, no estimation.

It subscribes what power_estimator subscribes (with the benchmark's file: no wind topic;
with ``imu``, the accelerometer a file with ``model.thrust_exponent`` reads),
runs the same timers and offers its service, and publishes as many messages on the same
topics, with constant values: at each battery message, every topic of the node's
``BATTERY_TOPICS``. So what the benchmark adds up is the estimation, not the size of the
interface (an executor's wake-up costs more the more it waits on).
``test/ros/test_bare_node.py`` holds the two interfaces equal.
"""

import sys

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped
from nav_msgs.msg import Path
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy)
from sensor_msgs.msg import BatteryState, FluidPressure, Imu, NavSatFix, Temperature
from std_msgs.msg import Float64
from std_srvs.srv import Trigger
from uav_power_estimator.ros.mission_loader import POLL_S
from uav_power_estimator.ros.node import BATTERY_TOPICS


class BareNode(Node):
    """The same topics as power_estimator, constant outputs."""

    def __init__(self, *, imu: bool = False) -> None:
        """Create the subscriptions, publishers, timers and the service (``imu``: its too)."""
        super().__init__('bare_node')
        self._acceleration = (0.0, 0.0, 0.0)
        if imu:
            self.create_subscription(Imu, 'imu', self._on_imu, qos_profile_sensor_data)
        self.create_subscription(TwistStamped, 'velocity', self._on_velocity,
                                 qos_profile_sensor_data)
        self.create_subscription(BatteryState, 'battery', self._on_battery,
                                 qos_profile_sensor_data)
        for kind, topic in ((PoseStamped, 'pose'), (NavSatFix, 'global_position'),
                            (FluidPressure, 'static_pressure'), (Temperature, 'temperature')):
            self.create_subscription(kind, topic, self._ignore, qos_profile_sensor_data)
        self.create_subscription(Path, 'mission/path', self._ignore, QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL), raw=True)
        self.create_service(Trigger, '~/save_learned', self._on_trigger)
        self.create_timer(POLL_S, self._ignore)
        self.create_publisher(Vector3Stamped, 'wind/estimated', 10)
        self._predicted = self.create_publisher(Float64, 'power/predicted', 10)
        # power/measured first, as the node publishes: it carries the message's values.
        self._measured, *self._constant = [self.create_publisher(Float64, topic, 10)
                                           for topic in BATTERY_TOPICS]
        self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_timer(1.0, self._on_timer)

    def _ignore(self, msg: object = None) -> None:
        pass

    def _on_trigger(self, request: Trigger.Request, response: Trigger.Response
                    ) -> Trigger.Response:
        response.success = True
        return response

    def _on_velocity(self, msg: TwistStamped) -> None:
        self._predicted.publish(Float64(data=1.0))

    def _on_imu(self, msg: Imu) -> None:
        a = msg.linear_acceleration
        self._acceleration = (a.x, a.y, a.z)

    def _on_battery(self, msg: BatteryState) -> None:
        self._measured.publish(Float64(data=msg.voltage * -msg.current))
        for publisher in self._constant:
            publisher.publish(Float64(data=1.0))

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
