"""Reading bags with rosbags: both storages, ROS 1, topic detection, errors, decoding."""

import math
import os
from pathlib import Path
import sqlite3

import numpy as np
import pytest
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import Writer as Writer1

from uav_power_estimator.sources.bags.metadata import bag_custom_data
from uav_power_estimator.sources.bags.reader import (
    BagError, find_topics, iter_records, iter_samples, jazzy_typestore, open_bag, ReadStats)
from uav_power_estimator.sources.bags.writer import (
    battery_state, imu, open_bag_writer, pose_stamped, twist_stamped, vector3_stamped,
    write_messages)
from uav_power_estimator.sources.messages import SAMPLE_OF
from uav_power_estimator.sources.topics import TopicNames

VEL, BAT = '/mavros/local_position/velocity_local', '/mavros/battery'
TWIST, BATTERY = 'geometry_msgs/msg/TwistStamped', 'sensor_msgs/msg/BatteryState'


def _messages(count=20, t0=1000.0):
    rng = np.random.default_rng(3)
    out = []
    for i in range(count):
        t = t0 + 0.1 * i
        twist = twist_stamped(t, *rng.normal(0, 5, 3), frame_id='map_with_long_name')
        out.append((VEL, TWIST, int(t * 1e9), twist))
        out.append((BAT, BATTERY, int(t * 1e9) + 5, battery_state(
            t, 22.0 + rng.normal(), -10.0 + rng.normal(), charge=2.5, capacity=4.5,
            design_capacity=4.5, percentage=0.5 + 0.01 * i)))
    return out


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_round_trip_and_fast_decoding_equals_deserialize(tmp_path, storage):
    bag = tmp_path / 'flight'
    write_messages(bag, _messages(), storage=storage, custom_data={'payload_kg': '0.25'})
    assert bag_custom_data(bag) == {'payload_kg': '0.25'}
    with open_bag(bag) as reader:
        topics = find_topics(reader, bag)
        assert (topics.velocity.topic, topics.battery.topic) == (VEL, BAT)
        stats = ReadStats({})
        records = iter_records(reader, topics, bag, stats=stats)
        for kind, sample, connection, _log, raw in records:
            msg = reader.deserialize(raw, connection.msgtype)
            # The fast decoder gives what the node's conversion gives of the message.
            assert sample == SAMPLE_OF[kind](msg, sample.received_s)
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            assert sample.stamp_s == stamp
            if kind == 'velocity':
                v = msg.twist.linear
                assert (sample.x, sample.y, sample.z) == (v.x, v.y, v.z)
            else:
                assert sample.voltage_v == msg.voltage and sample.current_a == msg.current
                assert sample.percentage == msg.percentage
                assert sample.charge_ah == msg.charge
                assert sample.design_capacity_ah == msg.design_capacity
        assert stats.messages == {'velocity': 20, 'battery': 20} and stats.undecodable == 0


def test_ros1_bag_is_read_through_the_generic_path(tmp_path):
    path = tmp_path / 'flight.bag'
    with Writer1(path) as writer:
        connections = {}
        for topic, msgtype, log_ns, message in _messages(5):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype,
                                                           typestore=jazzy_typestore())
            writer.write(connections[topic], log_ns,
                         jazzy_typestore().serialize_ros1(message, msgtype))
    with open_bag(path) as reader:
        topics = find_topics(reader, path)
        samples = list(iter_samples(reader, topics, path))
    assert [k for k, _ in samples][:2] == ['velocity', 'battery']
    assert samples[1][1].voltage_v == pytest.approx(_messages(5)[1][3].voltage, rel=1e-6)


def test_bag_without_message_definitions_opens_with_the_jazzy_typestore(tmp_path):
    # A rosbag2 sqlite3 bag from before Iron carries no message definitions: rosbags cannot
    # open it alone, open_bag falls back to the Jazzy typestore.
    bag = tmp_path / 'old'
    write_messages(bag, _messages(5), storage='sqlite3')
    with sqlite3.connect(next(bag.glob('*.db3'))) as db:
        db.execute('DELETE FROM message_definitions')
    with pytest.raises(AnyReaderError, match='no type definitions'):
        with AnyReader([bag]):
            pass
    with open_bag(bag) as reader:
        topics = find_topics(reader, bag)
        samples = list(iter_samples(reader, topics, bag))
        generic = reader.deserialize(next(reader.messages())[2], TWIST)
    assert len(samples) == 10 and samples[0][1].x == _messages(5)[0][3].twist.linear.x
    assert generic.twist.linear.x == samples[0][1].x


def test_several_candidates_need_a_choice(tmp_path):
    bag = tmp_path / 'two'
    messages = _messages(3)
    messages += [('/ap/twist/filtered', TWIST, m[2] + 1, m[3]) for m in messages
                 if m[0] == VEL]
    write_messages(bag, sorted(messages, key=lambda m: m[2]))
    with open_bag(bag) as reader:
        with pytest.raises(BagError, match='several geometry_msgs/msg/TwistStamped'):
            find_topics(reader, bag)
        topics = find_topics(reader, bag, topics=TopicNames(velocity='/ap/twist/filtered'))
        assert topics.velocity.topic == '/ap/twist/filtered'
        with pytest.raises(BagError, match='no such topic'):
            find_topics(reader, bag, topics=TopicNames(velocity='/nope'))
        with pytest.raises(BagError, match='is sensor_msgs/msg/BatteryState'):
            find_topics(reader, bag, topics=TopicNames(velocity=BAT))


def test_mavros_local_position_is_chosen_among_mavros_own_topics_of_its_type(tmp_path):
    # mavros records its body-frame velocity and its velocity setpoint as TwistStamped too.
    bag = tmp_path / 'mavros'
    messages = _messages(3)
    messages += [(topic, TWIST, m[2] + k, m[3]) for m in messages if m[0] == VEL
                 for k, topic in enumerate(('/mavros/local_position/velocity_body',
                                            '/mavros/setpoint_velocity/cmd_vel'), 1)]
    write_messages(bag, sorted(messages, key=lambda m: m[2]))
    with open_bag(bag) as reader:
        assert find_topics(reader, bag).velocity.topic == VEL
        chosen = find_topics(reader, bag, topics=TopicNames(
            velocity='/mavros/setpoint_velocity/cmd_vel'))
        assert chosen.velocity.topic == '/mavros/setpoint_velocity/cmd_vel'
    # Without mavros's local velocity among them, mavros's others still need a choice.
    other = tmp_path / 'body_only'
    write_messages(other, sorted([m for m in messages if m[0] != VEL], key=lambda m: m[2]))
    with open_bag(other) as reader:
        with pytest.raises(BagError, match='several geometry_msgs/msg/TwistStamped'):
            find_topics(reader, other)


def test_bag_without_the_topics_lists_what_it_holds(tmp_path):
    bag = tmp_path / 'other'
    write_messages(bag, [('/pose', 'geometry_msgs/msg/PoseStamped', 1,
                          pose_stamped(1.0, 0, 0, 1)),
                         ('/wind', 'geometry_msgs/msg/Vector3Stamped', 2,
                          vector3_stamped(1.0, 0, 0, 0))])
    with open_bag(bag) as reader:
        with pytest.raises(BagError) as caught:
            find_topics(reader, bag)
    text = str(caught.value)
    assert 'no velocity (TwistStamped) and battery (BatteryState) topic' in text
    assert '/pose (geometry_msgs/msg/PoseStamped)' in text and '\n' not in text


@pytest.mark.parametrize('make, message', [
    (lambda p: p, 'no such bag'),
    (lambda p: (p.mkdir(), p)[1], 'not a rosbag2 folder'),
])
def test_missing_and_empty(tmp_path, make, message):
    path = make(tmp_path / 'bag')
    with pytest.raises(BagError, match=message):
        with open_bag(path):
            pass


@pytest.mark.parametrize('storage, suffix', [('sqlite3', '.db3'), ('mcap', '.mcap')])
def test_truncated_and_corrupt(tmp_path, storage, suffix):
    bag = tmp_path / 'flight'
    write_messages(bag, _messages(200), storage=storage)
    data = next(bag.glob(f'*{suffix}'))
    data.write_bytes(data.read_bytes()[: data.stat().st_size // 3])
    with pytest.raises(BagError, match='cannot'):
        with open_bag(bag) as reader:
            list(iter_samples(reader, find_topics(reader, bag), bag))
    data.write_bytes(b'\x00garbage' * 100)
    with pytest.raises(BagError, match='cannot'):
        with open_bag(bag) as reader:
            list(iter_samples(reader, find_topics(reader, bag), bag))


def test_unknown_storage_and_existing_output(tmp_path):
    with pytest.raises(BagError, match='unknown storage'):
        with open_bag_writer(tmp_path / 'x', storage='parquet'):
            pass
    (tmp_path / 'exists').mkdir()
    with pytest.raises(BagError, match='already exists'):
        with open_bag_writer(tmp_path / 'exists'):
            pass


def test_failed_write_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError):
        with open_bag_writer(tmp_path / 'half') as bag:
            bag.write(VEL, TWIST, 1, twist_stamped(1.0, 0, 0, 0))
            raise RuntimeError('stop')
    assert list(tmp_path.iterdir()) == []


def test_an_interrupt_just_after_the_scratch_folder_is_made_removes_it(tmp_path, monkeypatch):
    # As for a file (test_atomic): with tempfile.mkdtemp a Ctrl-C that landed the moment
    # the scratch folder existed left it behind, before the try that removes it.
    made, real_mkdir = [], os.mkdir

    def mkdir_then_interrupted(path, *args, **kwargs):
        real_mkdir(path, *args, **kwargs)
        if Path(path).parent == tmp_path:
            made.append(path)
            raise KeyboardInterrupt
    monkeypatch.setattr(os, 'mkdir', mkdir_then_interrupted)
    with pytest.raises(KeyboardInterrupt):
        with open_bag_writer(tmp_path / 'out', storage='mcap'):
            pass
    assert made and list(tmp_path.iterdir()) == []


def test_nan_fields_survive(tmp_path):
    bag = tmp_path / 'nan'
    write_messages(bag, [(VEL, TWIST, 1, twist_stamped(1.0, 0, 0, 0)),
                         (BAT, BATTERY, 2, battery_state(1.0, 22.0, -5.0))])
    with open_bag(bag) as reader:
        samples = dict(iter_samples(reader, find_topics(reader, bag), bag))
    assert math.isnan(samples['battery'].charge_ah)
    assert math.isnan(samples['battery'].percentage)
    assert Path(bag).is_dir()


def test_big_endian_cdr_goes_through_the_generic_path(tmp_path):
    """The field decoders take little-endian CDR only; other encodings are deserialised."""
    from uav_power_estimator.sources.bags.reader import feed_samples
    path = tmp_path / 'big_endian'
    messages = _messages(count=5)
    with open_bag_writer(path) as bag:
        for topic, msgtype, log_ns, message in messages:
            raw = jazzy_typestore().serialize_cdr(message, msgtype, little_endian=False)
            assert raw[1] == 0  # encapsulation 0x0000: big-endian CDR
            bag.write_raw(topic, msgtype, log_ns, raw)
    expected = [m.twist.linear.x for _t, ty, _l, m in messages if ty == TWIST]
    with open_bag(path) as reader:
        topics = find_topics(reader, path)
        stats = ReadStats({})
        records = [(k, s) for k, s, *_ in iter_records(reader, topics, path, stats=stats)]
        fed = []
        feed_samples(reader, topics, path,
                     {'velocity': fed.append, 'battery': lambda s: None})
    velocities = [s for k, s in records if k == 'velocity']
    assert stats.undecodable == 0 and len(records) == len(messages)
    assert [s.x for s in velocities] == expected
    assert [s.stamp_s for s in velocities] == pytest.approx([1000.0 + 0.1 * i for i in range(5)])
    assert [(s.stamp_s, s.x) for s in fed] == [(s.stamp_s, s.x) for s in velocities]


def test_a_stamp_or_log_time_a_bag_cannot_hold_is_one_line_and_no_bag(tmp_path):
    from uav_power_estimator.sources.bags.writer import open_bag_writer
    with pytest.raises(BagError, match=r'header stamp of 3000000000\.0 s does not fit'):
        twist_stamped(3.0e9, 1.0, 0.0, 0.0)
    out = tmp_path / 'out'
    with pytest.raises(BagError, match=r'^.*out: /velocity at log time \d+ ns: beyond'):
        with open_bag_writer(out, storage='mcap') as bag:
            bag.write('/velocity', 'geometry_msgs/msg/TwistStamped', 2 ** 70,
                      twist_stamped(1.0, 1.0, 0.0, 0.0))
    assert not out.exists() and not list(tmp_path.iterdir())


def test_the_imu_is_read_when_asked_mavros_first_and_decoded_as_rosbags_does(tmp_path):
    bag = tmp_path / 'flight'
    store = jazzy_typestore()
    extra = []
    for i in range(5):
        t = 1000.0 + 0.1 * i + 0.01
        message = imu(t, (0.1 * i, -0.2, -9.7 - 0.01 * i), orientation=(0.0, 0.1, 0.0, 0.99),
                      angular_velocity=(0.3, 0.2, 0.1))
        extra.append(('/mavros/imu/data', 'sensor_msgs/msg/Imu', int(t * 1e9), message))
        extra.append(('/mavros/imu/data_raw', 'sensor_msgs/msg/Imu', int(t * 1e9) + 1,
                      imu(t, (0.0, 0.0, 0.0))))
    write_messages(bag, _messages(5) + extra)
    with open_bag(bag) as reader:
        assert find_topics(reader, bag).imu is None  # only when asked
        topics = find_topics(reader, bag, with_imu=True)
        assert topics.imu.topic == '/mavros/imu/data'
        seen = []
        for kind, sample, connection, _log, raw in iter_records(reader, topics, bag):
            if kind == 'imu':
                msg = store.deserialize_cdr(bytes(raw), connection.msgtype)
                assert sample == SAMPLE_OF['imu'](msg, sample.received_s)
                seen.append((sample.x, sample.y, sample.z))
    assert seen == [(0.1 * i, -0.2, -9.7 - 0.01 * i) for i in range(5)]
