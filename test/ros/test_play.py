"""``uav-power play`` over DDS: every message once, ``--loop`` again, ``--rate`` faster."""

import time

from geometry_msgs.msg import TwistStamped
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from support.ros_harness import DEADLINE_S

from uav_power_estimator.sources.bags.writer import twist_stamped, write_messages

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

TOPIC = '/play_test/velocity'
TWIST = 'geometry_msgs/msg/TwistStamped'
#: Ten messages 0.1 s apart: a lap of 0.9 s of log time.
STAMPS = [100.0 + 0.1 * i for i in range(10)]


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('play') / 'flight'
    write_messages(path, [(TOPIC, TWIST, int(t * 1e9), twist_stamped(t, 1.0, 2.0, 0.5))
                          for t in STAMPS], storage='mcap')
    return path


def _play(uav_power_cmd, bag, processes, *options, needed):
    """
    Run ``uav-power play`` while a subscriber records; return (published, stamps).

    Waits until ``needed`` messages have arrived (or the deadline passed), not on the clock.
    """
    node = rclpy.create_node('play_listener')
    received = []
    node.create_subscription(
        TwistStamped, TOPIC,
        lambda msg: received.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9),
        QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        # The listener exists before play starts, so play's wait for subscribers ends as soon
        # as discovery has matched them (30 s at most), never on the clock.
        process = processes.start([*uav_power_cmd, 'play', bag, '--wait', '30', *options])
        deadline = time.monotonic() + 2 * DEADLINE_S
        while process.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        assert process.poll() == 0, processes.report(process)
        out, _err = processes.output(process)
        # play exits once reliable subscribers acknowledged everything: what is left is
        # taking it from the reader's queue.
        deadline = time.monotonic() + DEADLINE_S
        while len(received) < needed and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
    finally:
        executor.shutdown()
        node.destroy_node()
    published = int(out.split('published ')[1].split(' ')[0])
    return published, received


def test_play_publishes_every_message_once_in_order(uav_power_cmd, bag, processes):
    published, received = _play(uav_power_cmd, bag, processes, '--rate', '4',
                                needed=len(STAMPS))
    assert published == len(STAMPS)
    assert received == pytest.approx(STAMPS)


def test_loop_starts_again_and_rate_scales_the_timing(uav_power_cmd, bag, processes):
    slow, slow_received = _play(uav_power_cmd, bag, processes, '--loop', '--duration', '2',
                                needed=len(STAMPS) + 1)
    fast, fast_received = _play(uav_power_cmd, bag, processes, '--loop', '--rate', '4',
                                '--duration', '2', needed=2 * len(STAMPS))
    # 2 s of wall time: about 2 laps of 0.9 s at rate 1, about 8 at rate 4.
    assert slow > len(STAMPS) and fast > 4 * len(STAMPS)
    assert fast > 2 * slow
    # Each lap is the bag again, from its first message.
    assert fast_received[:2 * len(STAMPS)] == pytest.approx(STAMPS * 2)
    assert slow_received[:len(STAMPS) + 1] == pytest.approx(STAMPS + STAMPS[:1])
