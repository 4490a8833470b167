"""
The bag player of ``uav-power play``: a bag's messages published over DDS at log timing.

rclpy is loaded only when :func:`play` runs, so that the command line starts without it.
"""

from dataclasses import dataclass
import importlib
from pathlib import Path
import time
from typing import Any, Dict, List, Optional, Tuple

from ..core.errors import UsageError
from ..sources.bags.reader import BagError, guarded_messages, jazzy_typestore, open_bag

#: How long, at most, play waits at the end for reliable subscribers to acknowledge.
ACK_TIMEOUT_S = 5.0


def message_class(msgtype: str) -> type:
    """Return the rclpy message class of ``pkg/msg/Name``."""
    package, _, name = msgtype.partition('/msg/')
    try:
        return getattr(importlib.import_module(f'{package}.msg'), name)
    except (ImportError, AttributeError):
        raise UsageError(f'message type {msgtype} is not installed') from None


@dataclass
class PlayCounts:
    """
    What ``play`` did.

    :ivar published: messages published.
    :ivar undecodable: messages that could not be decoded, skipped.
    :ivar gaps_cut: log-time gaps longer than the limit, shortened to it.
    """

    published: int = 0
    undecodable: int = 0
    gaps_cut: int = 0


def play(bag: Path, *, rate: float = 1.0, loop: bool = False,
         duration: Optional[float] = None, topics: Optional[List[str]] = None,
         wait_s: float = 3.0, max_gap_s: float = 10.0) -> PlayCounts:
    """
    Publish the bag at its log timing scaled by ``rate``; return what was published.

    A gap of log time longer than ``max_gap_s`` (a clock jump, a pause in recording) is
    played as ``max_gap_s``, and log time that goes back as no wait at all, so that no bag
    can hold play for longer than its messages take.
    """
    import rclpy
    from rclpy.duration import Duration
    from rclpy.serialization import deserialize_message
    rclpy.init()
    node = rclpy.create_node('uav_power_play')
    counts = PlayCounts()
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
                previous: Optional[int] = None
                log_s = 0.0  # log time since the lap's first message, gaps cut
                lap = time.monotonic()
                for connection, log_ns, raw in guarded_messages(reader, bag, connections):
                    gap = 0.0 if previous is None else max((log_ns - previous) * 1e-9, 0.0)
                    previous = log_ns
                    if gap > max_gap_s:
                        gap = max_gap_s
                        counts.gaps_cut += 1
                    log_s += gap
                    delay = lap + log_s / rate - time.monotonic()
                    if delay > 0:
                        time.sleep(delay)
                    if duration is not None and time.monotonic() - started > duration:
                        return counts
                    publisher, cls = publishers[connection.id]
                    try:
                        data = raw if reader.is2 else jazzy_typestore().serialize_cdr(
                            reader.deserialize(raw, connection.msgtype), connection.msgtype)
                        message = deserialize_message(bytes(data), cls)
                    except Exception:  # noqa: B902  (rclpy raises RMWError; skip, count)
                        counts.undecodable += 1
                        continue
                    publisher.publish(message)
                    counts.published += 1
                if not loop:
                    return counts
    finally:
        # Reliable subscribers get what was published before the publishers go away.
        for publisher, _cls in publishers.values():
            publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
        node.destroy_node()
        rclpy.try_shutdown()
