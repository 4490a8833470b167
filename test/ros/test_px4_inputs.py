"""
The px4 profile's subscriptions (ros/px4_inputs.py) on a real rclpy node, callbacks direct.

The end-to-end path over DDS is in test_px4.py; here each callback is handed real
px4_msgs messages, and what it feeds the estimator's callbacks is checked.
"""

import math

import pytest

from uav_power_estimator.ros.guard import guarded
from uav_power_estimator.ros.px4_inputs import GLOBAL_PERIOD_S, Px4Inputs

pytestmark = [pytest.mark.ros, pytest.mark.usefixtures('ros_context')]


@pytest.fixture()
def rig(px4_msgs):
    from rclpy.node import Node
    from rclpy.qos import QoSProfile
    node = Node('px4_inputs_test', namespace='uav7')
    fed = {'velocity': [], 'battery': [], 'pose': [], 'global': [], 'errors': []}
    clock = [100.0]

    def build(source='local_position'):
        return Px4Inputs(
            node, QoSProfile(depth=5), velocity_source=source, discovery=False,
            on_velocity=fed['velocity'].append, on_battery=fed['battery'].append,
            on_pose=fed['pose'].append, on_global=fed['global'].append,
            now_s=lambda: clock[0],
            guard=lambda what, callback: guarded(what, callback, lambda w, e: fed[
                'errors'].append((w, str(e)))))
    yield build, fed, clock
    node.destroy_node()


def _local(msg, *, valid=True, global_ok=True):
    m = msg.VehicleLocalPosition()
    m.timestamp = 2_000_000
    m.vx, m.vy, m.vz = 4.0, 3.0, -1.0  # north, east, down
    m.x, m.y, m.z = 10.0, 20.0, -30.0
    m.v_xy_valid = m.v_z_valid = True
    m.xy_valid = m.z_valid = valid
    m.xy_global = m.z_global = global_ok
    m.ref_lat, m.ref_lon, m.ref_alt = 47.0, 8.0, 400.0
    return m


def test_the_topics_are_relative_to_the_namespace(rig):
    build, _fed, _clock = rig
    assert set(build().subscribed) == {'/uav7/fmu/out/vehicle_local_position',
                                       '/uav7/fmu/out/battery_status'}
    assert '/uav7/fmu/out/vehicle_odometry' in build('odometry').subscribed


def test_local_position_feeds_velocity_pose_and_a_throttled_geodetic_fix(rig, px4_msgs):
    build, fed, clock = rig
    inputs = build()
    inputs._local_position(_local(px4_msgs))
    (velocity,) = fed['velocity']
    assert (velocity.stamp_s, velocity.x, velocity.y, velocity.z) == (2.0, 3.0, 4.0, 1.0)
    assert velocity.received_s == 100.0
    (pose,) = fed['pose']
    assert (pose.x, pose.y, pose.z) == (20.0, 10.0, 30.0)
    (fix,) = fed['global']
    assert fix.latitude_deg == pytest.approx(47.0 + 10.0 / 6_367_000 * 180 / math.pi, rel=1e-4)
    assert fix.altitude_m == pytest.approx(430.0, abs=0.01)
    clock[0] += 0.5 * GLOBAL_PERIOD_S
    inputs._local_position(_local(px4_msgs))
    assert len(fed['global']) == 1 and len(fed['velocity']) == 2
    clock[0] += GLOBAL_PERIOD_S
    inputs._local_position(_local(px4_msgs))
    assert len(fed['global']) == 2


def test_an_invalid_position_feeds_the_velocity_alone(rig, px4_msgs):
    build, fed, _clock = rig
    build()._local_position(_local(px4_msgs, valid=False))
    assert len(fed['velocity']) == 1 and not fed['pose'] and not fed['global']


def test_battery_status_feeds_a_battery_sample_in_ros_conventions(rig, px4_msgs):
    build, fed, _clock = rig
    m = px4_msgs.BatteryStatus()
    m.timestamp, m.connected = 3_000_000, True
    m.voltage_v, m.current_a, m.remaining, m.discharged_mah = 22.0, 15.0, 0.6, 500.0
    m.capacity, m.time_remaining_s = 5000, 600.0
    build()._battery(m)
    (sample,) = fed['battery']
    assert (sample.stamp_s, sample.voltage_v) == (3.0, 22.0)
    assert sample.current_a == -15.0  # ROS: discharge is negative
    assert sample.percentage == pytest.approx(0.6)
    assert sample.reported_time_remaining_s == 600.0


def test_a_callback_that_raises_goes_to_the_guard(rig, px4_msgs):
    build, fed, _clock = rig
    inputs = build()
    callback = next(c for name, c in inputs.callbacks.items() if name.endswith('battery_status'))
    callback(object())  # no fields: an AttributeError inside the callback
    assert [what for what, _ in fed['errors']] == ['px4 battery callback']


def test_a_publishers_type_hash_that_is_not_ours_is_reported_and_an_unknown_one_is_not():
    from uav_power_estimator.ros.px4_inputs import hash_problem, known_hash
    ours = 'RIHS01_' + 'ab' * 32
    other = 'RIHS01_' + 'cd' * 32
    unknown = 'RIHS01_' + '0' * 64
    assert known_hash(ours) and not known_hash(unknown) and not known_hash('TypeHash()')
    assert hash_problem({ours}, {ours}) == ''
    assert hash_problem({ours}, {unknown}) == ''  # a bridge that gives no hash
    assert hash_problem({unknown}, {other}) == ''  # nothing of ours to compare
    problem = hash_problem({ours}, {ours, other})
    assert 'RIHS01_cdcdcdcdcdcd' in problem and 'another px4_msgs release' in problem
