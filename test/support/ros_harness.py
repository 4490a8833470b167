"""A tester node for the node tests: publishes inputs, records outputs, spins until."""

import os
import time
from typing import Any, Callable, Dict, List, Optional

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped
from nav_msgs.msg import Path
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import BatteryState, Imu
from std_msgs.msg import Float64

#: How long a wait on a condition (discovery, a message) lasts at most; it ends when the
#: condition holds, so a generous deadline costs nothing on a fast machine.
DEADLINE_S = 30.0

OUTPUTS = ('power/predicted', 'power/measured', 'endurance/time_remaining',
           'endurance/range_remaining', 'mission/energy_remaining',
           'endurance/return_energy', 'endurance/return_margin', 'power/adapted',
           'battery/state_of_charge', 'battery/internal_resistance',
           'battery/voltage_at_landing')


def stamp(msg, seconds: float) -> None:
    """Set a message's header stamp to ``seconds``."""
    msg.header.stamp.sec = int(seconds)
    msg.header.stamp.nanosec = int(round((seconds - int(seconds)) * 1e9))


def twist(seconds: float, x: float, y: float, z: float) -> TwistStamped:
    """Return a TwistStamped with the given stamp and linear velocity."""
    msg = TwistStamped()
    stamp(msg, seconds)
    msg.header.frame_id = 'map'
    msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = x, y, z
    return msg


def battery(seconds: float, voltage: float, current: float, **fields: float) -> BatteryState:
    """Return a BatteryState with unmeasured fields NaN unless given."""
    msg = BatteryState()
    stamp(msg, seconds)
    msg.voltage, msg.current = voltage, current
    nan = float('nan')
    msg.charge = fields.get('charge', nan)
    msg.capacity = fields.get('capacity', nan)
    msg.design_capacity = fields.get('design_capacity', nan)
    msg.percentage = fields.get('percentage', nan)
    return msg


def pose(seconds: float, x: float, y: float, z: float) -> PoseStamped:
    """Return a PoseStamped at (x, y, z) in the local frame."""
    msg = PoseStamped()
    stamp(msg, seconds)
    msg.header.frame_id = 'map'
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
    msg.pose.orientation.w = 1.0
    return msg


def path(seconds: float, points) -> Path:
    """Return a nav_msgs/Path through ``points`` (x, y, z)."""
    msg = Path()
    stamp(msg, seconds)
    msg.header.frame_id = 'map'
    msg.poses = [pose(seconds, *p) for p in points]
    return msg


def wind(seconds: float, x: float, y: float, z: float) -> Vector3Stamped:
    """Return a Vector3Stamped wind estimate."""
    msg = Vector3Stamped()
    stamp(msg, seconds)
    msg.vector.x, msg.vector.y, msg.vector.z = x, y, z
    return msg


def imu(seconds: float, x: float, y: float, z: float) -> Imu:
    """Return a sensor_msgs/Imu with its linear acceleration (gravity included)."""
    msg = Imu()
    stamp(msg, seconds)
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = x, y, z
    return msg


def spin_executor_until(executor: Any, predicate: Callable[[], bool],
                        timeout: float = DEADLINE_S) -> bool:
    """Spin ``executor`` until ``predicate()`` holds or ``timeout`` seconds pass."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        executor.spin_once(timeout_sec=0.02)
    return predicate()


class Harness:
    """A node that talks to the estimator over DDS, in its own executor."""

    def __init__(self, *, prefix: str = '', extra_nodes: Optional[List[Node]] = None,
                 velocity_topic: str = 'velocity', battery_topic: str = 'battery') -> None:
        """Create the tester node; ``prefix`` is the estimator's namespace."""
        self.node = Node('tester')
        self.received: Dict[str, List] = {name: [] for name in OUTPUTS}
        self.received['diagnostics'] = []
        for name in OUTPUTS:
            self.node.create_subscription(
                Float64, f'{prefix}/{name}' if prefix else name,
                lambda msg, name=name: self.received[name].append(msg.data), 50)
        self.node.create_subscription(
            DiagnosticArray, '/diagnostics',
            lambda msg: self.received['diagnostics'].append(msg), 50)
        self.velocity = self.node.create_publisher(TwistStamped, velocity_topic, 50)
        self.battery = self.node.create_publisher(BatteryState, battery_topic, 50)
        self.wind = self.node.create_publisher(Vector3Stamped, 'wind', 50)
        self.imu = self.node.create_publisher(Imu, 'imu', 50)
        self.pose = self.node.create_publisher(PoseStamped, 'pose', 50)
        # Latched, as a mission manager publishes it (the node subscribes so).
        self.path = self.node.create_publisher(Path, 'mission/path', QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        for node in extra_nodes or ():
            self.executor.add_node(node)

    def spin_until(self, predicate: Callable[[], bool], timeout: float = DEADLINE_S) -> bool:
        """Spin until ``predicate()`` holds or ``timeout`` seconds pass."""
        return spin_executor_until(self.executor, predicate, timeout)

    def spin_for(self, seconds: float) -> None:
        """Spin for ``seconds``."""
        self.spin_until(lambda: False, seconds)

    def wait_for_matching(self, timeout: float = DEADLINE_S, *, estimators: int = 1) -> bool:
        """
        Wait until the estimator's subscriptions and publishers are matched.

        Then check that no other node publishes the estimator's outputs in this domain: a
        stray process of another run would answer too, and the test fails here with its
        name rather than later with a wrong value.
        """
        def matched() -> bool:
            return (self.velocity.get_subscription_count() > 0
                    and self.battery.get_subscription_count() > 0
                    and all(self.node.count_publishers(s.topic_name) > 0
                            for s in self.node.subscriptions))
        if not self.spin_until(matched, timeout):
            return False
        topic = next(iter(self.node.subscriptions)).topic_name  # power/predicted
        publishers = self.node.get_publishers_info_by_topic(topic)
        assert len(publishers) <= estimators, (
            f'{len(publishers)} nodes publish {topic} in ROS domain '
            f'{os.environ.get("ROS_DOMAIN_ID")}, expected {estimators}: '
            + ', '.join(f'{p.node_namespace.rstrip("/")}/{p.node_name}' for p in publishers))
        return True

    def latest_status(self):
        """Return the last DiagnosticStatus received, or None."""
        arrays = self.received['diagnostics']
        return arrays[-1].status[0] if arrays else None

    def clear(self) -> None:
        """Forget what was received."""
        for values in self.received.values():
            values.clear()

    def destroy(self) -> None:
        """Shut the executor down and destroy the tester node."""
        self.executor.shutdown()
        self.node.destroy_node()


def status_values(status) -> Dict[str, str]:
    """Return a DiagnosticStatus's key-values as a dict."""
    return {kv.key: kv.value for kv in status.values}
