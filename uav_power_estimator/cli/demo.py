"""
``uav-power demo``: play a sample flight into the live node and print what it publishes.

Three processes, as on a vehicle: ``power_estimator`` (the node, with the airframe file and
the mavros remaps), ``uav-power play`` (the recorded flight, at ``--rate``), and this one,
which listens to the node's outputs and prints predicted against measured power and the
time remaining once per second.

The demo runs on this machine only: before rclpy loads, it sets the DDS transport to shared
memory (``FASTDDS_BUILTIN_TRANSPORTS=SHM``), discovery to localhost
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) and, unless set, a domain of its own.
"""

import argparse
import math
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, IO, List, Optional

from .common import UsageError
from ..bags.reader import bag_payload_kg
from ..core.airborne import in_the_air
from ..topics import MAVROS_BATTERY, MAVROS_VELOCITY

#: The mavros topics of the sample bags (``uav-power import-cmu``).
VELOCITY_TOPIC, BATTERY_TOPIC = MAVROS_VELOCITY, MAVROS_BATTERY
LOCAL_DDS = {'FASTDDS_BUILTIN_TRANSPORTS': 'SHM', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``demo`` subcommand."""
    parser = subparsers.add_parser(
        'demo', help='play a sample flight into the live node and print its outputs',
        description='Start power_estimator, play a bag into it with uav-power play, and '
                    'print predicted vs measured power and the time remaining. DDS stays '
                    'on this machine (shared memory, localhost discovery).')
    parser.add_argument('--bag', required=True, help='a bag with mavros velocity and battery')
    parser.add_argument('--params', required=True, metavar='FILE',
                        help='the airframe parameter file for the node')
    parser.add_argument('--rate', type=float, default=10.0,
                        help='playback speed factor (default 10)')
    parser.add_argument('--seconds', type=float, default=10.0,
                        help='wall-clock seconds to play (default 10)')
    parser.set_defaults(run=run)


def _script(name: str) -> str:
    """Return the console script ``name`` beside this interpreter, else on PATH."""
    beside = Path(sys.executable).parent / name
    if beside.exists():
        return str(beside)
    found = shutil.which(name)
    if found is None:
        raise UsageError(f'console script {name} not found beside {sys.executable} '
                         'or on PATH')
    return found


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


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power demo``; return the exit code."""
    if not args.rate > 0 or not args.seconds > 0:
        raise UsageError('--rate and --seconds must be > 0')
    bag, params = Path(args.bag), Path(args.params)
    if not (bag / 'metadata.yaml').is_file() and not bag.is_file():
        raise UsageError(f'--bag {bag}: no such bag')
    if not params.is_file():
        raise UsageError(f'--params {params}: no such file')
    os.environ.update(LOCAL_DDS)
    # Domains up to 101 keep the DDS ports below Linux's ephemeral range; 90 to 95 are
    # outside the blocks the test suite uses.
    os.environ.setdefault('ROS_DOMAIN_ID', str(90 + os.getpid() % 6))
    payload = bag_payload_kg(bag) or 0.0
    node_cmd = [_script('power_estimator'), '--ros-args', '--params-file', str(params),
                '-r', f'velocity:={VELOCITY_TOPIC}', '-r', f'battery:={BATTERY_TOPIC}',
                '-p', f'airframe.payload_kg:={float(payload)!r}']
    # play waits for the node's subscriptions (20 s at most: discovery on a busy machine).
    play_cmd = [_script('uav-power'), 'play', str(bag), '--rate', repr(args.rate),
                '--duration', repr(args.seconds), '--wait', '20',
                '--topics', VELOCITY_TOPIC, BATTERY_TOPIC]
    print(f'demo: {bag} at {args.rate:g}x for {args.seconds:g} s into power_estimator '
          f'({params}, payload {float(payload):g} kg); DDS: shared memory, localhost, '
          f'domain {os.environ["ROS_DOMAIN_ID"]}')
    return _run_demo(node_cmd, play_cmd, args.seconds)


def _run_demo(node_cmd: List[str], play_cmd: List[str], seconds: float) -> int:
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
