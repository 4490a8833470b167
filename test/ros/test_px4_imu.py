"""The px4 profile's accelerometer, fmu/out/sensor_combined, over DDS (real px4_msgs)."""

from pathlib import Path

import pytest
from support.ros_harness import DEADLINE_S, spin_executor_until
from test_px4 import _px4_battery, _px4_local

from uav_power_estimator.core.config import read_parameter_file
from uav_power_estimator.sources import px4_samples as px4

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

REPO = Path(__file__).resolve().parents[2]
TABLE1 = REPO / 'config' / 'paper_table1.yaml'
G = 9.80665


def test_sensor_combined_is_an_frd_specific_force():
    sample = px4.imu_sample(2_500_000, 0.1, -0.2, -9.8, received_s=7.0)
    assert sample == (2.5, 0.1, -0.2, -9.8, 7.0)


def test_sensor_combined_scales_the_adapted_power_by_the_thrust(px4_msgs):
    """Hovering, PX4's accelerometer reads 1.05 g after 12 s at 1 g: power/adapted x 1.05."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
    from uav_power_estimator.ros.node import PowerEstimatorNode

    values = dict(read_parameter_file(TABLE1), **{
        'model.thrust_exponent': 1.0, 'model.specific_force_time_constant_s': 0.0,
        'learning.enabled': False, 'input_profile': 'px4', 'px4.topic_discovery': False})
    node = PowerEstimatorNode(namespace='px4', parameter_overrides=[
        Parameter(k, value=v) for k, v in values.items()])
    tester = Node('px4_imu_tester')
    qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    imu = tester.create_publisher(px4_msgs.SensorCombined, '/px4/fmu/out/sensor_combined', qos)
    local = tester.create_publisher(px4_msgs.VehicleLocalPosition,
                                    '/px4/fmu/out/vehicle_local_position', qos)
    battery = tester.create_publisher(px4_msgs.BatteryStatus, '/px4/fmu/out/battery_status',
                                      qos)
    received = {'predicted': [], 'adapted': []}
    for key in received:
        tester.create_subscription(Float64, f'/px4/power/{key}',
                                   lambda m, key=key: received[key].append(m.data), 50)
    executor = SingleThreadedExecutor()
    for each in (tester, node):
        executor.add_node(each)

    def accelerometer(t, g):
        m = px4_msgs.SensorCombined()
        m.timestamp = int(round(t * 1e6))
        m.accelerometer_m_s2 = [0.0, 0.0, -g * G]  # FRD
        return m

    try:
        assert spin_executor_until(executor, lambda: all(
            p.get_subscription_count() > 0 for p in (imu, local, battery))), 'discovery'
        for i in range(13):  # the factor first learns its accelerometer reads a flight
            imu.publish(accelerometer(1.0 + i, 1.0))
            spin_executor_until(executor, lambda: False, 0.01)
        assert spin_executor_until(
            executor, lambda: node.estimator.accepted_counts()['imu'] >= 12, DEADLINE_S)
        t = 14.0
        for _ in range(40):
            t += 0.1
            imu.publish(accelerometer(t, 1.05))
            spin_executor_until(executor, lambda: False, 0.01)
            local.publish(_px4_local(px4_msgs, t + 0.01, 0.0, 0.0, 0.0))
            battery.publish(_px4_battery(px4_msgs, t + 0.02, 22.0, 20.0, 0.8))
            if spin_executor_until(executor, lambda: len(received['adapted']) >= 3, 0.05):
                break
        assert received['adapted'] and received['predicted']
        # float32 in the message: 1.05 g to 7 digits.
        assert received['adapted'][-1] == pytest.approx(1.05 * received['predicted'][-1],
                                                        rel=1e-6)
        assert received['adapted'][-1] != pytest.approx(received['predicted'][-1], rel=0.01)
    finally:
        executor.shutdown()
        node.destroy_node()
        tester.destroy_node()
