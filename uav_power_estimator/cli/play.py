"""``uav-power play``: publish a bag's messages over DDS at recorded timing."""

import argparse
import importlib
from pathlib import Path
import time
from typing import Any, Dict, List, Optional, Tuple

from .common import UsageError
from ..bags.reader import BagError, jazzy_typestore, open_bag

#: How long, at most, play waits at the end for reliable subscribers to acknowledge.
ACK_TIMEOUT_S = 5.0


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``play`` subcommand."""
    parser = subparsers.add_parser(
        'play', help="publish a bag over DDS (like 'ros2 bag play')",
        description='Publish every message of a bag on its topic at the recorded timing, '
                    'scaled by --rate; for machines without rosbag2.')
    parser.add_argument('bag', metavar='BAG')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    parser.add_argument('--loop', action='store_true', help='start again at the end')
    parser.add_argument('--duration', type=float, default=None, metavar='S',
                        help='stop after S seconds of wall time')
    parser.add_argument('--topics', nargs='+', metavar='TOPIC', help='only these topics')
    parser.add_argument('--wait', type=float, default=3.0, metavar='S',
                        help='wait up to S seconds for every topic to have a subscriber '
                             'before the first message (default 3)')
    parser.set_defaults(run=run)


def message_class(msgtype: str) -> type:
    """Return the rclpy message class of ``pkg/msg/Name``."""
    package, _, name = msgtype.partition('/msg/')
    try:
        return getattr(importlib.import_module(f'{package}.msg'), name)
    except (ImportError, AttributeError):
        raise UsageError(f'message type {msgtype} is not installed') from None


def play(bag: Path, *, rate: float = 1.0, loop: bool = False,
         duration: Optional[float] = None, topics: Optional[List[str]] = None,
         wait_s: float = 3.0) -> int:
    """Publish the bag; return the number of messages published."""
    import rclpy
    from rclpy.duration import Duration
    from rclpy.serialization import deserialize_message
    rclpy.init()
    node = rclpy.create_node('uav_power_play')
    published = 0
    started = time.monotonic()
    publishers: Dict[int, Tuple[Any, type]] = {}
    try:
        with open_bag(bag) as reader:
            known = jazzy_typestore().types
            connections = [c for c in reader.connections
                           if (not topics or c.topic in topics) and c.msgtype in known]
            if not connections:
                raise BagError(f'{bag}: no topics to play')
            for connection in connections:
                cls = message_class(connection.msgtype)
                publishers[connection.id] = (node.create_publisher(cls, connection.topic, 50),
                                             cls)
            # Let subscribers match before the first message (best-effort subscribers drop
            # what is sent before discovery): wait until every topic has one, wait_s at most.
            deadline = time.monotonic() + wait_s
            while time.monotonic() < deadline and not all(
                    p.get_subscription_count() > 0 for p, _cls in publishers.values()):
                time.sleep(0.05)
            time.sleep(0.2)
            started = time.monotonic()  # --duration counts from the first message
            while True:
                first = None
                lap = time.monotonic()
                for connection, log_ns, raw in reader.messages(connections=connections):
                    first = log_ns if first is None else first
                    due = lap + (log_ns - first) * 1e-9 / rate
                    delay = due - time.monotonic()
                    if delay > 0:
                        time.sleep(delay)
                    if duration is not None and time.monotonic() - started > duration:
                        return published
                    publisher, cls = publishers[connection.id]
                    data = raw if reader.is2 else jazzy_typestore().serialize_cdr(
                        reader.deserialize(raw, connection.msgtype), connection.msgtype)
                    publisher.publish(deserialize_message(bytes(data), cls))
                    published += 1
                if not loop:
                    return published
    finally:
        # Reliable subscribers get what was published before the publishers go away.
        for publisher, _cls in publishers.values():
            publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
        node.destroy_node()
        rclpy.try_shutdown()


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power play``; return the exit code."""
    if not args.rate > 0:
        raise UsageError('--rate must be > 0')
    if args.duration is not None and not args.duration > 0:
        raise UsageError('--duration must be > 0')
    if not 0.0 <= args.wait <= 3600.0:
        raise UsageError('--wait must be between 0 and 3600 s')
    count = play(Path(args.bag), rate=args.rate, loop=args.loop, duration=args.duration,
                 topics=args.topics, wait_s=args.wait)
    print(f'published {count} messages from {args.bag}')
    return 0
