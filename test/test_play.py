"""``uav-power play`` over DDS: every message once, ``--loop`` again, ``--rate`` faster."""

import subprocess

from geometry_msgs.msg import TwistStamped
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

from uav_power_estimator.bags.writer import twist_stamped, write_messages

pytestmark = pytest.mark.ros

TOPIC = '/play_test/velocity'
TWIST = 'geometry_msgs/msg/TwistStamped'
#: Ten messages 0.1 s apart: a lap of 0.9 s of log time.
STAMPS = [100.0 + 0.1 * i for i in range(10)]


@pytest.fixture(scope='module', autouse=True)
def ros_context():
    rclpy.init()
    yield
    rclpy.try_shutdown()


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('play') / 'flight'
    write_messages(path, [(TOPIC, TWIST, int(t * 1e9), twist_stamped(t, 1.0, 2.0, 0.5))
                          for t in STAMPS], storage='mcap')
    return path


def _play(uav_power_cmd, bag, *options):
    """Run ``uav-power play`` while a subscriber records; return (published, stamps)."""
    node = rclpy.create_node('play_listener')
    received = []
    node.create_subscription(
        TwistStamped, TOPIC,
        lambda msg: received.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9),
        50)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        process = subprocess.Popen([*uav_power_cmd, 'play', str(bag), *options],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        while process.poll() is None:
            executor.spin_once(timeout_sec=0.02)
        for _ in range(25):  # what is still in flight
            executor.spin_once(timeout_sec=0.02)
        out, err = process.communicate()
    finally:
        executor.shutdown()
        node.destroy_node()
    assert process.returncode == 0, err
    published = int(out.split('published ')[1].split(' ')[0])
    return published, received


def test_play_publishes_every_message_once_in_order(uav_power_cmd, bag):
    published, received = _play(uav_power_cmd, bag, '--rate', '4')
    assert published == len(STAMPS)
    assert received == pytest.approx(STAMPS)


def test_loop_starts_again_and_rate_scales_the_timing(uav_power_cmd, bag):
    slow, slow_received = _play(uav_power_cmd, bag, '--loop', '--duration', '2')
    fast, fast_received = _play(uav_power_cmd, bag, '--loop', '--rate', '4',
                                '--duration', '2')
    # 2 s of wall time: about 2 laps of 0.9 s at rate 1, about 8 at rate 4.
    assert slow > len(STAMPS) and fast > 4 * len(STAMPS)
    assert fast > 2 * slow
    # Each lap is the bag again, from its first message.
    assert fast_received[:2 * len(STAMPS)] == pytest.approx(STAMPS * 2)
    assert slow_received[:len(STAMPS) + 1] == pytest.approx(STAMPS + STAMPS[:1])
