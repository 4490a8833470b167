"""Replay and live node parity: a bag replayed gives what the node gave over DDS."""

import csv
import math
import time

from geometry_msgs.msg import PoseStamped, TwistStamped
import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import BatteryState
from support.ros_harness import DEADLINE_S, Harness, status_values

from uav_power_estimator.core.config import (
    build_power_model, config_from_mapping, read_parameter_file)
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.ros.node import PowerEstimatorNode
from uav_power_estimator.sources.bags.reader import open_bag
from uav_power_estimator.sources.bags.synthetic import (
    BATTERY_TOPIC, Segment, VELOCITY_TOPIC, write_flight)

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

#: A short flight with changes of speed, so that the kinetic-energy term is exercised.
SEGMENTS = [Segment(1.0, ground=True), Segment(3.0, vertical_mps=1.5), Segment(2.0),
            Segment(3.0, horizontal_mps=6.0), Segment(2.0, horizontal_mps=11.0),
            Segment(2.0, vertical_mps=-1.0)]


def _bag_outputs(bag, topic):
    with open_bag(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [reader.deserialize(raw, c.msgtype).data
                for c, _t, raw in reader.messages(connections=connections)]


def test_replay_equals_live_node_over_dds(tmp_path, repo_root):
    values = read_parameter_file(repo_root / 'config' / 'dji_matrice100.yaml')
    values.update({'sensor_qos_reliability': 'reliable', 'airframe.payload_kg': 0.25})
    config = config_from_mapping(values)
    assert config.values['model.kinetic_energy_gain'] > 0.0
    bag = tmp_path / 'flight'
    # Stamps near the present, so the node's staleness clock agrees with the bag.
    write_flight(bag, build_power_model(config), SEGMENTS, start_s=math.floor(time.time()),
                 noise_w=5.0, seed=3)
    replay_bag(bag, config, tmp_path / 'replay.csv', bag_out=tmp_path / 'out')
    with open(tmp_path / 'replay.csv', newline='', encoding='utf-8') as stream:
        rows = list(csv.DictReader(stream))
    replay_predicted = _bag_outputs(tmp_path / 'out', '/power/predicted')
    replay_measured = _bag_outputs(tmp_path / 'out', '/power/measured')
    assert len(replay_measured) == len(rows) > 100
    assert len(replay_predicted) > 500
    assert len({round(p, 3) for p in replay_predicted}) > 5, 'a flight of varying power'

    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    tester = Harness(extra_nodes=[node])
    try:
        assert tester.wait_for_matching(), 'DDS discovery did not match the topics'
        publishers = {VELOCITY_TOPIC: (tester.velocity, TwistStamped, 'power/predicted'),
                      BATTERY_TOPIC: (tester.battery, BatteryState, 'power/measured')}
        with open_bag(bag) as reader:
            connections = [c for c in reader.connections if c.topic in publishers]
            for connection, _t, raw in reader.messages(connections=connections):
                publisher, cls, output = publishers[connection.topic]
                expected = len(tester.received[output]) + 1
                publisher.publish(deserialize_message(bytes(raw), cls))
                assert tester.spin_until(lambda: len(tester.received[output]) >= expected,
                                         DEADLINE_S), f'the node did not answer on {output}'
        live_predicted = list(tester.received['power/predicted'])
        live_measured = list(tester.received['power/measured'])
        # The endurance and the adapted power go out in the same callback as power/measured.
        published = ('endurance/time_remaining', 'power/adapted')
        assert tester.spin_until(lambda: all(len(tester.received[name]) >= len(live_measured)
                                             for name in published), DEADLINE_S)
        live_time = list(tester.received['endurance/time_remaining'])
        live_adapted = list(tester.received['power/adapted'])
    finally:
        tester.destroy()
        node.destroy_node()

    assert live_measured == pytest.approx(replay_measured, rel=1e-12, abs=1e-9)
    assert live_predicted == pytest.approx(replay_predicted, rel=1e-12, abs=1e-9)
    # The CSV rows carry the same measured power as the node's topic.
    assert [float(r['measured_power_w']) for r in rows] == pytest.approx(live_measured)
    # And the time remaining the node publishes is the CSV's and the output bag's.
    csv_time = [float(r['time_remaining_s'] or 'nan') for r in rows]
    assert sum(math.isfinite(v) for v in live_time) > 100
    assert live_time == pytest.approx(csv_time, rel=1e-12, nan_ok=True)
    assert live_time == pytest.approx(_bag_outputs(tmp_path / 'out', '/endurance/time_remaining'),
                                      rel=1e-12, nan_ok=True)
    assert live_adapted == pytest.approx([float(r['adapted_power_w'] or 'nan') for r in rows],
                                         rel=1e-12, nan_ok=True)


def test_replay_equals_live_node_with_a_mission(tmp_path, repo_root):
    values = read_parameter_file(repo_root / 'config' / 'dji_matrice100.yaml')
    plan = tmp_path / 'mission.csv'
    plan.write_text('east_m,north_m,up_m,speed_mps\n0,0,4,5\n0,0,5,5\n')
    values.update({'sensor_qos_reliability': 'reliable', 'mission.plan_file': str(plan),
                   'battery.energy_wh': 99.9})
    config = config_from_mapping(values)
    bag = tmp_path / 'flight'
    write_flight(bag, build_power_model(config), SEGMENTS, start_s=math.floor(time.time()),
                 noise_w=5.0, seed=4, velocity_hz=20.0)
    from uav_power_estimator.sources.bags.synthetic import POSE_TOPIC
    from uav_power_estimator.core.mission.plan import read_mission
    replay_bag(bag, config, tmp_path / 'replay.csv', bag_out=tmp_path / 'out',
               mission=read_mission(plan))
    replay = {topic: _bag_outputs(tmp_path / 'out', f'/{topic}')
              for topic in ('mission/energy_remaining', 'endurance/return_energy',
                            'endurance/return_margin')}
    assert len(replay['mission/energy_remaining']) > 50
    assert sum(math.isfinite(v) for v in replay['endurance/return_energy']) > 50

    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    tester = Harness(extra_nodes=[node])
    try:
        assert tester.wait_for_matching(), 'DDS discovery did not match the topics'
        # The node builds the mission's tables on its worker thread: fly once they are in.
        assert tester.spin_until(lambda: status_values(node.diagnostic_status()).get(
            'mission_tables') == 'ready', DEADLINE_S)
        with open_bag(bag) as reader:
            connections = [c for c in reader.connections
                           if c.topic in (VELOCITY_TOPIC, BATTERY_TOPIC, POSE_TOPIC)]
            for connection, _t, raw in reader.messages(connections=connections):
                if connection.topic == POSE_TOPIC:
                    msg = deserialize_message(bytes(raw), PoseStamped)
                    tester.pose.publish(msg)
                    stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                    assert tester.spin_until(
                        lambda: node.estimator._mission.pose is not None
                        and node.estimator._mission.pose.stamp_s == stamp, DEADLINE_S)
                    continue
                cls, output = ((TwistStamped, 'power/predicted')
                               if connection.topic == VELOCITY_TOPIC
                               else (BatteryState, 'mission/energy_remaining'))
                publisher = tester.velocity if cls is TwistStamped else tester.battery
                expected = len(tester.received[output]) + 1
                publisher.publish(deserialize_message(bytes(raw), cls))
                assert tester.spin_until(lambda: len(tester.received[output]) >= expected,
                                         DEADLINE_S), f'the node did not answer on {output}'
        live = {topic: list(tester.received[topic]) for topic in replay}
    finally:
        tester.destroy()
        node.destroy_node()
    for topic, values_ in replay.items():
        assert live[topic] == pytest.approx(values_, rel=1e-12, abs=1e-9, nan_ok=True), topic
