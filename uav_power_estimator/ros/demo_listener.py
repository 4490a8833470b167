"""
The listener of ``uav-power demo``: the node and the player started, the outputs printed.

rclpy is loaded only when :func:`run_demo` runs.
"""

import math
import signal
import subprocess
import tempfile
import time
from typing import Dict, IO, List, Optional

from ..core.airborne import in_the_air
from ..core.errors import UsageError


def _fmt(value: float, scale: float = 1.0, digits: int = 0) -> str:
    return f'{value / scale:.{digits}f}' if math.isfinite(value) else '-'


def _last_line(log: IO[str]) -> str:
    """Return the last line a child wrote to its log file, or '?'."""
    log.seek(0)
    lines = log.read().strip().splitlines()
    return lines[-1] if lines else '?'


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def run_demo(node_cmd: List[str], play_cmd: List[str], seconds: float) -> int:
    """
    Start the node and the player, print the node's outputs once a second; return 0.

    :param node_cmd: the ``power_estimator`` command line.
    :param play_cmd: the ``uav-power play`` command line.
    :param seconds: wall-clock seconds to print.
    :returns: the exit code.
    :raises UsageError: when the node does not start, play fails or no power arrives.
    """
    import rclpy
    from rclpy.node import Node
    from std_msgs.msg import Float64

    latest: Dict[str, float] = {}
    counts: Dict[str, int] = {}
    errors: List[float] = []
    rclpy.init()
    listener: Optional[Node] = None
    # The children's stderr goes to files, never to a pipe that nobody reads while they
    # run: a full pipe would block them.
    node_log = tempfile.TemporaryFile(mode='w+')
    play_log = tempfile.TemporaryFile(mode='w+')
    node = subprocess.Popen(node_cmd, stdout=subprocess.DEVNULL, stderr=node_log, text=True)
    player: Optional[subprocess.Popen] = None
    try:
        listener = rclpy.create_node('uav_power_demo')

        def keep(name: str):
            def callback(msg: Float64) -> None:
                latest[name] = msg.data
                counts[name] = counts.get(name, 0) + 1
                if name == 'measured':
                    predicted = latest.get('predicted', math.nan)
                    if in_the_air(msg.data, predicted):
                        errors.append(abs(predicted - msg.data) / msg.data)
            return callback

        for name, topic in (('predicted', 'power/predicted'), ('measured', 'power/measured'),
                            ('time', 'endurance/time_remaining'),
                            ('range', 'endurance/range_remaining')):
            listener.create_subscription(Float64, topic, keep(name), 50)
        deadline = time.monotonic() + 20.0
        while listener.count_publishers('power/measured') == 0:
            if node.poll() is not None or time.monotonic() > deadline:
                raise UsageError(f'power_estimator did not start: {_last_line(node_log)}')
            rclpy.spin_once(listener, timeout_sec=0.1)
        player = subprocess.Popen(play_cmd, stdout=subprocess.DEVNULL, stderr=play_log,
                                  text=True)
        print(f'{"wall s":>6s} {"predicted W":>11s} {"measured W":>10s} '
              f'{"time left min":>13s} {"range left km":>13s}')
        # The timeline starts with the first output of the node (discovery between the
        # player and the node takes a moment).
        launched = time.monotonic()
        started: Optional[float] = None
        next_print = math.inf
        while player.poll() is None:
            now = time.monotonic()
            if started is None:
                if counts:
                    started, next_print = now, now + 1.0
                elif now - launched > 20.0:
                    break
            elif now - started > seconds + 5.0:
                break
            rclpy.spin_once(listener, timeout_sec=0.05)
            if started is not None and time.monotonic() >= next_print:
                next_print += 1.0
                print(f'{time.monotonic() - started:6.0f} '
                      f'{_fmt(latest.get("predicted", math.nan)):>11s} '
                      f'{_fmt(latest.get("measured", math.nan)):>10s} '
                      f'{_fmt(latest.get("time", math.nan), 60.0, 1):>13s} '
                      f'{_fmt(latest.get("range", math.nan), 1000.0, 2):>13s}', flush=True)
        for _ in range(10):
            rclpy.spin_once(listener, timeout_sec=0.05)
        if player.returncode not in (0, None):
            raise UsageError(f'uav-power play failed: {_last_line(play_log)}')
    finally:
        if player is not None:
            _stop(player)
        _stop(node)
        if listener is not None:
            listener.destroy_node()
        rclpy.try_shutdown()
        node_log.close()
        play_log.close()
    received = counts.get('measured', 0)
    if received == 0:
        raise UsageError('the node published no power/measured: no battery messages reached '
                         'it')
    mape = 100.0 * sum(errors) / len(errors) if errors else math.nan
    print(f'node published {counts.get("predicted", 0)} predicted and {received} measured '
          f'powers; in the air (measured > half the prediction: {len(errors)} samples) '
          f'mean |predicted - measured| / measured {mape:.1f} %, climb included')
    return 0
