#!/usr/bin/env python3
"""
Time ``uav-power replay`` and ``uav-power fit`` on a 1-hour bag against a plain rosbags loop.

The bag: one hour of a synthetic flight (repeated hover, level, climb and descent segments)
with velocity at 50 Hz and battery at 10 Hz, about 216,000 messages, written with rosbags.
The baseline, run in the same session: a plain loop that reads every message with
``AnyReader.messages`` and deserialises it with ``AnyReader.deserialize``. Each command runs
in its own process, so that its peak resident memory (ru_maxrss) is its own; the rounds
alternate baseline and tools so that the noise of the machine falls on both.

Both sides run from bytecode: pip compiled rosbags when it installed it, but the editable
install of this package is not compiled, and with PYTHONDONTWRITEBYTECODE set (as on these
machines) Python never caches it, so the benchmark compiles the package first (compileall,
as a regular install or colcon build does).

The best (minimum) of the rounds is the figure least disturbed by other load on the
machine; the median is printed beside it, and the worst round: the largest ratio of a
command's time to that of the loop run just before it. CPU time (user + system) is less
disturbed by the scheduling of other load than wall time; its ratios are printed too.

Usage: python benchmarks/bag_throughput.py [--hours H] [--storage sqlite3|mcap] [--rounds N]
"""

import argparse
import compileall
import os
from pathlib import Path
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, NamedTuple, Tuple

from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.sources.bags.synthetic import standard_segments, write_flight

ROOT = Path(__file__).resolve().parents[1]

PARAMS = ROOT / 'config' / 'dji_matrice100.yaml'
BIN = Path(sys.executable).parent

BASELINE = """
from pathlib import Path
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores
import sys
count = 0
with AnyReader([Path(sys.argv[1])], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
    for connection, _t, raw in r.messages():
        r.deserialize(raw, connection.msgtype)
        count += 1
print(count)
"""


def write_bag(path: Path, hours: float, storage: str) -> Tuple[int, float]:
    """Write the benchmark bag; return (messages, seconds of flight)."""
    model = build_power_model(load_config(PARAMS))
    lap = standard_segments()
    lap_s = sum(segment.duration_s for segment in lap)
    laps = max(1, round(hours * 3600.0 / lap_s))
    write_flight(path, model, lap * laps, storage=storage, pose=False)
    seconds = laps * lap_s
    return int(seconds * 50 + seconds * 10), seconds


class Timing(NamedTuple):
    """One command's run: wall and CPU (user + system) seconds, peak RSS in MB."""

    wall_s: float
    cpu_s: float
    peak_mb: float


def run(command: List[str]) -> Timing:
    """Run a command in a fresh child and time it."""
    # RUSAGE_CHILDREN is the maximum (peak RSS) or the sum (CPU) over every child waited
    # for, so each command runs under a wrapper process of its own that reports its child.
    wrapper = [sys.executable, '-c',
               'import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, '
               'stdout=subprocess.DEVNULL); u = resource.getrusage('
               'resource.RUSAGE_CHILDREN); print(u.ru_utime + u.ru_stime, u.ru_maxrss)'
               ] + command
    started = time.perf_counter()
    output = subprocess.run(wrapper, check=True, capture_output=True, text=True).stdout
    cpu, peak = output.split()[-2:]
    return Timing(time.perf_counter() - started, float(cpu), int(peak) / 1024.0)


def main() -> int:
    """Write the bag, time each command over the rounds and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--hours', type=float, default=1.0)
    parser.add_argument('--storage', choices=('sqlite3', 'mcap'), default='sqlite3')
    parser.add_argument('--rounds', type=int, default=5)
    args = parser.parse_args()
    env_note = os.environ.get('ROS_DOMAIN_ID', 'unset')
    compileall.compile_dir(str(ROOT / 'uav_power_estimator'), quiet=1)
    with tempfile.TemporaryDirectory() as work_dir:
        work = Path(work_dir)
        bag = work / 'hour'
        started = time.perf_counter()
        messages, seconds = write_bag(bag, args.hours, args.storage)
        size = sum(f.stat().st_size for f in bag.iterdir()) / 1e6
        print(f'bag: {messages} messages, {seconds / 3600:.2f} h of flight, {size:.0f} MB '
              f'({args.storage}), written in {time.perf_counter() - started:.1f} s')
        commands: Dict[str, List[str]] = {
            'plain AnyReader loop': [sys.executable, '-c', BASELINE, str(bag)],
            'uav-power replay': [str(BIN / 'uav-power'), 'replay', str(bag), '--params',
                                 str(PARAMS), '--csv', str(work / 'replay.csv')],
            'uav-power fit': [str(BIN / 'uav-power'), 'fit', str(bag), '--params',
                              str(PARAMS), '--out', str(work / 'fitted.yaml'),
                              '--report', str(work / 'report.json')],
        }
        runs: Dict[str, List[Timing]] = {name: [] for name in commands}
        for _ in range(args.rounds):
            for name, command in commands.items():
                runs[name].append(run(command))
    loop = runs['plain AnyReader loop']
    print(f'{"command":22s} {"wall median s":>14s} {"best s":>7s} {"msg/s (best)":>13s} '
          f'{"x loop: median":>15s} {"best":>5s} {"worst round":>12s} '
          f'{"CPU x loop: median":>19s} {"worst round":>12s} {"peak RSS MB":>12s}')
    for name in commands:
        wall = [timing.wall_s for timing in runs[name]]
        # Each round ran this command right after the loop: its own ratio, the worst kept.
        wall_ratios = [mine.wall_s / theirs.wall_s for mine, theirs in zip(runs[name], loop)]
        cpu_ratios = [mine.cpu_s / theirs.cpu_s for mine, theirs in zip(runs[name], loop)]
        median, best = statistics.median(wall), min(wall)
        best_ratio = best / min(timing.wall_s for timing in loop)
        median_ratio = median / statistics.median(timing.wall_s for timing in loop)
        peak = max(timing.peak_mb for timing in runs[name])
        print(f'{name:22s} {median:14.2f} {best:7.2f} {messages / best:13.0f} '
              f'{median_ratio:15.2f} {best_ratio:5.2f} {max(wall_ratios):12.2f} '
              f'{statistics.median(cpu_ratios):19.2f} {max(cpu_ratios):12.2f} {peak:12.0f}')
    print(f'rounds: {args.rounds}, alternating; whole processes, start-up included; '
          f'ROS_DOMAIN_ID {env_note}')
    print('goals: replay <= 1.0x, fit <= 1.5x the plain loop; memory well under 300 MB')
    return 0


if __name__ == '__main__':
    sys.exit(main())
