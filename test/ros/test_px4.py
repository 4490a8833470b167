"""The px4 input profile: PX4's conventions, px4_msgs built here, real rclpy over DDS."""

import math
import os
from pathlib import Path
import re
import subprocess
import sys

from conftest import px4_test_release
import pytest
from support.ros_harness import battery, DEADLINE_S, spin_executor_until, twist

from uav_power_estimator.core.config import read_parameter_file
from uav_power_estimator.ros.px4_build import release_sources
from uav_power_estimator.sources import px4_samples as px4

REPO = Path(__file__).resolve().parents[2]
TABLE1 = REPO / 'config' / 'paper_table1.yaml'


# --- the conversions (no DDS) ------------------------------------------------------------


def test_local_position_ned_to_enu_and_invalid_flags():
    sample = px4.local_velocity_sample(12_500_000, 3.0, 4.0, -1.0, True, True)
    assert sample == (12.5, 4.0, 3.0, 1.0, sample.received_s)
    half = px4.local_velocity_sample(1, 3.0, 4.0, -1.0, False, True)
    assert math.isnan(half.x) and math.isnan(half.y) and half.z == 1.0
    pose = px4.local_pose_sample(1, 10.0, -2.0, -30.0, True, True)
    assert (pose.x, pose.y, pose.z) == (-2.0, 10.0, 30.0)


@pytest.mark.parametrize('frame, q, velocity, expected', [
    (px4.VELOCITY_FRAME_NED, (1, 0, 0, 0), (3.0, 4.0, -1.0), (4.0, 3.0, 1.0)),
    (px4.VELOCITY_FRAME_FRD, (1, 0, 0, 0), (3.0, 4.0, -1.0), (4.0, 3.0, 1.0)),
    # Body FRD, yawed 90 degrees (nose east): forward 5 m/s is east.
    (px4.VELOCITY_FRAME_BODY_FRD, (math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)),
     (5.0, 0.0, 0.0), (5.0, 0.0, 0.0)),
    # Body FRD, pitched 90 degrees nose up: forward is up.
    (px4.VELOCITY_FRAME_BODY_FRD, (math.cos(math.pi / 4), 0, math.sin(math.pi / 4), 0),
     (2.0, 0.0, 0.0), (0.0, 0.0, 2.0)),
])
def test_odometry_frames(frame, q, velocity, expected):
    sample = px4.odometry_velocity_sample(1_000_000, frame, velocity, q)
    assert (sample.x, sample.y, sample.z) == pytest.approx(expected, abs=1e-9)


def test_odometry_unknown_frame_is_not_a_velocity():
    sample = px4.odometry_velocity_sample(1, px4.VELOCITY_FRAME_UNKNOWN, (1, 2, 3), (1, 0, 0, 0))
    assert all(math.isnan(v) for v in (sample.x, sample.y, sample.z))


def test_battery_conventions():
    sample = px4.battery_sample(2_000_000, 22.2, 30.0, 0.8, 1000.0, 5000, 600.0)
    assert sample.current_a == -30.0  # PX4 positive discharge -> ROS negative
    assert sample.capacity_ah == 5.0 and sample.charge_ah == pytest.approx(4.0)
    assert sample.percentage == pytest.approx(0.8)
    assert sample.reported_time_remaining_s == 600.0
    unknown = px4.battery_sample(2_000_000, 22.2, -1.0, -1.0, -1.0, 0, math.nan)
    assert all(math.isnan(v) for v in (unknown.current_a, unknown.percentage,
                                       unknown.charge_ah, unknown.capacity_ah,
                                       unknown.reported_time_remaining_s))
    # Charging (a negative current that is not the -1 sentinel) keeps its sign.
    assert px4.battery_sample(1, 16.0, -2.5, 0.5, 0.0, 0).current_a == 2.5
    # More discharged than the capacity: no negative charge.
    assert math.isnan(px4.battery_sample(1, 16.0, 5.0, 0.5, 6000.0, 5000).charge_ah)
    assert math.isnan(px4.battery_sample(1, 16.0, 5.0, 0.5, 0.0, 0, connected=False).voltage_v)
    # PX4's unknown voltage is 0 V: unknown, not an empty pack.
    assert math.isnan(px4.battery_sample(1, 0.0, 5.0, 0.5, 0.0, 0).voltage_v)


def test_local_position_to_geodetic_round_trip():
    from uav_power_estimator.core.geodesy import enu_from_geodetic, Geodetic
    fix = px4.local_global_sample(1, 100.0, 50.0, -20.0, True, True, True, True,
                                  40.44, -79.94, 300.0)
    east, north, up = enu_from_geodetic(fix.latitude_deg, fix.longitude_deg, fix.altitude_m,
                                        Geodetic(40.44, -79.94, 300.0))
    assert (east, north, up) == pytest.approx((50.0, 100.0, 20.0), abs=1e-3)
    assert px4.local_global_sample(1, 0, 0, 0, True, True, False, False, 0, 0, 0) is None


# --- the build ---------------------------------------------------------------------------


def _msg_fields(path: Path):
    """Return the (type, name) fields of a .msg file, constants and comments left out."""
    fields = []
    for line in path.read_text().splitlines():
        line = line.split('#', 1)[0].strip()
        if line and '=' not in line:
            kind, name = line.split()[:2]
            fields.append((kind, name))
    return fields


_ROS_TYPES = {'bool': 'boolean', 'float32': 'float', 'float64': 'double'}


def _idl(kind: str) -> str:
    """Return the rosidl type name of a .msg type (float32[3] -> float[3])."""
    match = re.fullmatch(r'(\w+)(\[\d+\])?', kind)
    base, array = match.group(1), match.group(2) or ''
    return _ROS_TYPES.get(base, base) + array


#: PX4's field counts, by release.
FIELD_COUNTS = {'1.14': {'BatteryStatus': 40, 'VehicleLocalPosition': 46},
                '1.15': {'BatteryStatus': 40, 'VehicleLocalPosition': 49},
                '1.16': {'BatteryStatus': 39, 'VehicleLocalPosition': 53},
                '1.17': {'BatteryStatus': 38, 'VehicleLocalPosition': 53}}


@pytest.mark.parametrize('name', ['BatteryStatus', 'VehicleLocalPosition', 'VehicleOdometry',
                                  'Wind'])
def test_built_types_hold_the_px4_fields_in_order(px4_msgs, name):
    release = px4_test_release()
    expected = _msg_fields(release_sources(release)[f'msg/{name}.msg'])
    built = getattr(px4_msgs, name).get_fields_and_field_types()
    assert list(built) == [field for _kind, field in expected]
    assert list(built.values()) == [_idl(kind) for kind, _field in expected]
    assert len(expected) == dict(FIELD_COUNTS.get(release, FIELD_COUNTS['1.17']),
                                 VehicleOdometry=13, Wind=10)[name]


# --- the node over DDS -------------------------------------------------------------------


def _px4_local(msg_module, t_s, east, north, up):
    m = msg_module.VehicleLocalPosition()
    m.timestamp = int(round(t_s * 1e6))
    m.vx, m.vy, m.vz = float(north), float(east), float(-up)
    m.v_xy_valid = m.v_z_valid = True
    return m


def _px4_battery(msg_module, t_s, voltage, discharge_a, remaining):
    m = msg_module.BatteryStatus()
    m.timestamp = int(round(t_s * 1e6))
    m.connected = True
    m.voltage_v, m.current_a, m.remaining = float(voltage), float(discharge_a), float(remaining)
    m.discharged_mah = -1.0
    m.time_remaining_s = 777.0
    return m


def _flight():
    """Return (t, east, north, up, is_battery, voltage, current, remaining) steps."""
    steps = []
    for i in range(120):
        t = 1.0 + 0.1 * i
        speed = 8.0 if i > 40 else 0.0
        up = 1.5 if 10 < i <= 30 else 0.0
        steps.append((t, speed * 0.6, speed * 0.8, up, False, 0, 0, 0))
        if i % 10 == 9:
            steps.append((t + 0.01, 0, 0, 0, True, 22.0, 20.0 + i / 10.0, 0.9 - i / 1000.0))
    return steps


@pytest.mark.ros
@pytest.mark.usefixtures('ros_context')
def test_px4_and_mavros_inputs_give_the_same_power_and_endurance(px4_msgs):
    """The same flight fed as px4_msgs and as mavros messages: the same outputs."""
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
    from geometry_msgs.msg import TwistStamped
    from sensor_msgs.msg import BatteryState
    from rclpy.executors import SingleThreadedExecutor
    from uav_power_estimator.ros.node import PowerEstimatorNode

    values = dict(read_parameter_file(TABLE1))
    values.update({'battery.energy_wh': 100.0, 'estimator.stale_timeout_s': 5.0})
    params = [Parameter(k, value=v) for k, v in values.items()]
    nodes = {'std': PowerEstimatorNode(namespace='std', parameter_overrides=params),
             'px4': PowerEstimatorNode(namespace='px4', parameter_overrides=params + [
                 Parameter('input_profile', value='px4'),
                 Parameter('px4.topic_discovery', value=False)])}
    tester = Node('px4_tester')
    px4_qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pubs = {'std': (tester.create_publisher(TwistStamped, '/std/velocity', 50),
                    tester.create_publisher(BatteryState, '/std/battery', 50)),
            'px4': (tester.create_publisher(px4_msgs.VehicleLocalPosition,
                                            '/px4/fmu/out/vehicle_local_position', px4_qos),
                    tester.create_publisher(px4_msgs.BatteryStatus,
                                            '/px4/fmu/out/battery_status', px4_qos))}
    received = {(ns, topic): [] for ns in nodes for topic in
                ('power/predicted', 'endurance/time_remaining', 'power/measured')}
    for ns, topic in received:
        tester.create_subscription(Float64, f'/{ns}/{topic}',
                                   lambda m, key=(ns, topic): received[key].append(m.data), 200)
    executor = SingleThreadedExecutor()
    for node in (tester, *nodes.values()):
        executor.add_node(node)

    def spin_until(predicate, timeout=DEADLINE_S):
        return spin_executor_until(executor, predicate, timeout)

    try:
        assert spin_until(lambda: all(p.get_subscription_count() > 0
                                      for pair in pubs.values() for p in pair)), 'discovery'
        for step in _flight():
            t, east, north, up, is_battery, voltage, current, remaining = step
            for ns in nodes:
                if is_battery:
                    message = (battery(t, voltage, -current, percentage=remaining)
                               if ns == 'std' else
                               _px4_battery(px4_msgs, t, voltage, current, remaining))
                    key = (ns, 'endurance/time_remaining')
                else:
                    message = (twist(t, east, north, up) if ns == 'std' else
                               _px4_local(px4_msgs, t, east, north, up))
                    key = (ns, 'power/predicted')
                count = len(received[key])
                pubs[ns][1 if is_battery else 0].publish(message)
                # One message at a time: the next goes once this one has been answered.
                assert spin_until(lambda: len(received[key]) > count), (ns, step)
        batteries = sum(1 for step in _flight() if step[4])
        assert spin_until(lambda: all(len(received[(ns, 'power/measured')]) == batteries
                                      for ns in nodes))
        for topic in ('power/predicted', 'endurance/time_remaining', 'power/measured'):
            a, b = received[('std', topic)], received[('px4', topic)]
            assert len(a) == len(b) > 0, topic
            assert a == pytest.approx(b, rel=1e-6, nan_ok=True), topic
        status = nodes['px4'].diagnostic_status()
        values = {kv.key: kv.value for kv in status.values}
        assert values['input_profile'] == 'px4'
        assert values['flight_controller_time_remaining_s'] == '777.0'
        assert values['time_remaining_s'] != 'nan'
        # The tester publishes this build's types: their type hashes match, no report.
        assert values['px4_msgs_match'] == 'ok'
    finally:
        executor.shutdown()
        for node in (tester, *nodes.values()):
            node.destroy_node()


@pytest.mark.ros
@pytest.mark.usefixtures('ros_context')
def test_px4_versioned_topics_are_discovered(px4_msgs):
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.executors import SingleThreadedExecutor
    from uav_power_estimator.ros.node import PowerEstimatorNode

    values = dict(read_parameter_file(TABLE1))
    node = PowerEstimatorNode(namespace='drone1', parameter_overrides=[
        Parameter(k, value=v) for k, v in values.items()] + [
        Parameter('input_profile', value='px4'),
        Parameter('px4.velocity_source', value='odometry')])
    tester = Node('px4_tester')
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    odometry = tester.create_publisher(px4_msgs.VehicleOdometry,
                                       '/drone1/fmu/out/vehicle_odometry_v1', qos)
    battery_pub = tester.create_publisher(px4_msgs.BatteryStatus,
                                          '/drone1/fmu/out/battery_status_v1', qos)
    executor = SingleThreadedExecutor()
    executor.add_node(tester)
    executor.add_node(node)
    try:
        import time
        end = time.monotonic() + DEADLINE_S
        t = 1.0
        while time.monotonic() < end and not (
                node.estimator.accepted_counts()['velocity'] > 3
                and node.estimator.accepted_counts()['battery'] > 0):
            m = px4_msgs.VehicleOdometry()
            m.timestamp = int(t * 1e6)
            m.velocity_frame = m.VELOCITY_FRAME_NED
            m.velocity = [3.0, 4.0, 0.0]
            m.q = [1.0, 0.0, 0.0, 0.0]
            odometry.publish(m)
            battery_pub.publish(_px4_battery(px4_msgs, t + 0.001, 16.0, 10.0, 0.5))
            t += 0.1
            executor.spin_once(timeout_sec=0.05)
        counts = node.estimator.accepted_counts()
        assert counts['velocity'] > 3 and counts['battery'] > 0, counts
        assert node.estimator.latest_velocity.horizontal_speed_mps == pytest.approx(5.0)
        assert {'/drone1/fmu/out/vehicle_odometry_v1', '/drone1/fmu/out/battery_status_v1'} \
            <= set(node._px4.subscribed)
    finally:
        executor.shutdown()
        tester.destroy_node()
        node.destroy_node()


def test_node_without_px4_msgs_asked_for_px4_exits_2_in_one_line(processes):
    # This process's environment has no px4_msgs (the px4_msgs fixture imports it here
    # only); the test holds that, then starts the node without it.
    env = dict(os.environ)
    assert 'px4' not in env.get('PYTHONPATH', '') + env.get('AMENT_PREFIX_PATH', '')
    script = Path(sys.executable).parent / 'power_estimator'
    node = processes.start([script, '--ros-args', '--params-file', TABLE1,
                            '-p', 'input_profile:=px4'], env=env)
    assert node.wait(timeout=60) == 2, processes.report(node)
    _out, err = processes.output(node)
    lines = [line for line in err.strip().splitlines() if line]
    assert len(lines) == 1 and 'px4_msgs is not installed' in lines[0], err


def test_build_refuses_another_px4_msgs(tmp_path, uav_power_cmd):
    source = tmp_path / 'src' / 'px4_msgs'
    source.mkdir(parents=True)
    (source / 'package.xml').write_text('<package><name>px4_msgs</name></package>')
    done = subprocess.run([*uav_power_cmd, 'build-px4-msgs', str(tmp_path)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and 'another package is there' in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


@pytest.mark.ros
@pytest.mark.usefixtures('ros_context')
def test_the_wind_inputs_make_the_model_see_the_air(px4_msgs):
    """
    Flying east at 8 m/s in a wind to the east at 3 m/s: the model sees 5 m/s.

    The same wind as PX4's fmu/out/wind (NED), as mavros's wind_estimation
    (TwistWithCovarianceStamped, remapped to wind_twist) and as a Vector3Stamped wind;
    without use_wind, none of them is read.
    """
    from geometry_msgs.msg import TwistWithCovarianceStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
    from support.ros_harness import wind
    from uav_power_estimator.core.config import build_power_model, config_from_mapping
    from uav_power_estimator.ros.node import PowerEstimatorNode
    from geometry_msgs.msg import TwistStamped

    values = dict(read_parameter_file(TABLE1))
    model = build_power_model(config_from_mapping(values))
    params = [Parameter(k, value=v) for k, v in values.items()]
    on = [Parameter('use_wind', value=True)]
    px4_profile = [Parameter('input_profile', value='px4'),
                   Parameter('px4.topic_discovery', value=False)]
    nodes = {'px4': PowerEstimatorNode(namespace='px4', parameter_overrides=params + on
                                       + px4_profile),
             'mavros': PowerEstimatorNode(namespace='mavros', parameter_overrides=params + on),
             'vector': PowerEstimatorNode(namespace='vector', parameter_overrides=params + on),
             'off': PowerEstimatorNode(namespace='off', parameter_overrides=params)}
    tester = Node('wind_tester')
    px4_qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    velocity = {'px4': tester.create_publisher(px4_msgs.VehicleLocalPosition,
                                               '/px4/fmu/out/vehicle_local_position', px4_qos)}
    for ns in ('mavros', 'vector', 'off'):
        velocity[ns] = tester.create_publisher(TwistStamped, f'/{ns}/velocity', 50)
    winds = {'px4': tester.create_publisher(px4_msgs.Wind, '/px4/fmu/out/wind', px4_qos),
             'mavros': tester.create_publisher(TwistWithCovarianceStamped,
                                               '/mavros/wind_twist', 50),
             'vector': tester.create_publisher(type(wind(0, 0, 0, 0)), '/vector/wind', 50),
             'off': tester.create_publisher(type(wind(0, 0, 0, 0)), '/off/wind', 50)}
    received = {ns: [] for ns in nodes}
    for ns in nodes:
        tester.create_subscription(Float64, f'/{ns}/power/predicted',
                                   lambda m, key=ns: received[key].append(m.data), 200)
    executor = SingleThreadedExecutor()
    for node in (tester, *nodes.values()):
        executor.add_node(node)

    def spin_until(predicate, timeout=DEADLINE_S):
        return spin_executor_until(executor, predicate, timeout)

    def wind_message(ns, t):
        if ns == 'px4':
            m = px4_msgs.Wind()
            m.timestamp = int(round(t * 1e6))
            m.windspeed_north, m.windspeed_east = 0.0, 3.0
            return m
        if ns == 'mavros':
            m = TwistWithCovarianceStamped()
            m.header.stamp.sec = int(t)
            m.header.stamp.nanosec = int(round((t - int(t)) * 1e9))
            m.twist.twist.linear.x = 3.0
            return m
        return wind(t, 3.0, 0.0, 0.0)

    try:
        everything = list(velocity.values()) + list(winds.values())
        assert spin_until(lambda: all(p.get_subscription_count() > 0 for p in everything
                                      if p is not winds['off'])), 'discovery'
        for i in range(5):
            t = 1.0 + 0.1 * i
            for ns in nodes:
                winds[ns].publish(wind_message(ns, t))
            spin_until(lambda: False, timeout=0.1)
            for ns in nodes:
                count = len(received[ns])
                velocity[ns].publish(_px4_local(px4_msgs, t + 0.05, 8.0, 0.0, 0.0)
                                     if ns == 'px4' else twist(t + 0.05, 8.0, 0.0, 0.0))
                assert spin_until(lambda: len(received[ns]) > count), (ns, i)
        air, still = (float(model.power(speed, 0.0)[0]) for speed in (5.0, 8.0))
        for ns in ('px4', 'mavros', 'vector'):
            assert received[ns][-1] == pytest.approx(air, rel=1e-6), ns
        assert received['off'][-1] == pytest.approx(still, rel=1e-6)
    finally:
        executor.shutdown()
        for node in (tester, *nodes.values()):
            node.destroy_node()
