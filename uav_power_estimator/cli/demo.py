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
import os
from pathlib import Path
import shutil
import sys

from .common import UsageError
from ..ros.demo_listener import run_demo
from ..sources.bags.metadata import bag_payload_kg
from ..sources.topics import MAVROS_BATTERY, MAVROS_VELOCITY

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
    return run_demo(node_cmd, play_cmd, args.seconds)
