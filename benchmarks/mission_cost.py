#!/usr/bin/env python3
"""
What missions cost: ``uav-power plan``'s compute, and the node's callbacks with a mission.

1. A plan of 100 waypoints (a survey-like zigzag): the time of ``plan_report`` (the
   simulation, the energy-optimal speed search and the verdict), median of repeats, and
   for reference the time of one simulation and energy in the same run.
2. ``uav-power plan`` on large waypoint files (10,000 and 100,000 waypoints, by
   default), as a user runs it: the whole command in its own process with ``--json``,
   its wall time and peak resident memory (goal for 100,000: under 5 s and 200 MB).
3. The node's battery callback, in this process on real messages, without a mission
   (today's node: velocity and battery only), with a mission loaded and the pose
   flowing (the tracker, the return and the diagnostics' inputs), and with the same
   mission flown through the wind learned in flight (``wind``: published from the start,
   so the rest of the mission is priced again as it moves): medians and their ratios,
   measured in the same run. The velocity and pose callbacks are shown too.

DDS stays on this machine: the variables of the network rule are set before rclpy loads.

Usage: python benchmarks/mission_cost.py [--repeats N] [--messages N] [--large N,N]
"""

import argparse
import os
from pathlib import Path
import statistics
import sys
import tempfile
import time
from typing import Dict, List

os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(99 + os.getpid() % 3))  # outside the suite's

from geometry_msgs.msg import PoseStamped, TwistStamped  # noqa: E402, I100
import rclpy  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from sensor_msgs.msg import BatteryState  # noqa: E402

from uav_power_estimator.core.config import load_config, read_parameter_file  # noqa: E402
from uav_power_estimator.core.mission.energy import mission_energy  # noqa: E402
from uav_power_estimator.core.mission.plan import parse_waypoint_csv  # noqa: E402
from uav_power_estimator.core.mission.report import plan_report  # noqa: E402
from uav_power_estimator.core.parameters import PARAMETERS_BY_NAME  # noqa: E402
from uav_power_estimator.ros.node import PowerEstimatorNode  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

PARAMS = ROOT / 'config' / 'dji_matrice100.yaml'


def zigzag(points: int) -> str:
    """Return a waypoint CSV of a lawnmower survey with ``points`` waypoints."""
    rows = ['east_m,north_m,up_m,speed_mps,hold_s']
    for i in range(points):
        lane, end = divmod(i, 2)
        east = 400.0 * (end if lane % 2 == 0 else 1 - end)
        rows.append(f'{east},{30.0 * lane},40,8,0')
    return '\n'.join(rows) + '\n'


def plan_times(repeats: int) -> None:
    """Print the compute of a 100-waypoint plan."""
    config = load_config(PARAMS)
    mission = parse_waypoint_csv(zigzag(100), source='zigzag')
    full, once = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        report = plan_report(mission, config)
        full.append(time.perf_counter() - start)
        start = time.perf_counter()
        mission_energy(mission, config)
        once.append(time.perf_counter() - start)
    print(f'plan of 100 waypoints ({report.energy.distance_m / 1000:.1f} km, '
          f'{len(report.energy.flight.segments)} segments):')
    print(f'  plan_report (simulation, optimal speed, verdict): median '
          f'{statistics.median(full) * 1e3:.1f} ms, best {min(full) * 1e3:.1f} ms '
          f'(target: under 50 ms)')
    print(f'  one simulation and energy, same run:          median '
          f'{statistics.median(once) * 1e3:.2f} ms; ratio '
          f'{statistics.median(full) / statistics.median(once):.1f}')


def _stamp(msg, t: float) -> None:
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int((t % 1) * 1e9)


def _mission_tables(node: PowerEstimatorNode) -> str:
    """Return what the node's diagnostics say of its mission's tables."""
    values = {kv.key: kv.value for kv in node.diagnostic_status().values}
    return values.get('mission_tables', '')


def callback_times(messages: int, plan: Path) -> Dict[str, Dict[str, List[float]]]:
    """Time the node's callbacks without and with a mission, on the same messages."""
    values = read_parameter_file(PARAMS)
    result = {}
    top = PARAMETERS_BY_NAME['learning.wind_publish_sd_mps'].maximum  # published at once
    learned_wind = {'mission.plan_file': str(plan), 'learning.wind_sd_mps': 5.0,
                    'learning.wind_publish_sd_mps': top}
    for name, extra in (('no mission', {}), ('mission', {'mission.plan_file': str(plan)}),
                        ('wind', learned_wind)):
        overrides = [Parameter(k, value=v) for k, v in dict(values, **extra).items()]
        node = PowerEstimatorNode(parameter_overrides=overrides)
        if extra:  # the node reads the plan and builds its tables on a worker thread
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline and _mission_tables(node) != 'ready':
                rclpy.spin_once(node, timeout_sec=0.05)
            assert _mission_tables(node) == 'ready', 'the mission never became ready'
        times: Dict[str, List[float]] = {'velocity': [], 'pose': [], 'battery': []}
        t0 = time.time()
        for i in range(messages):
            t = t0 + 0.02 * i
            east = min(8.0 * 0.02 * i, 400.0)
            velocity = TwistStamped()
            _stamp(velocity, t)
            velocity.twist.linear.x = 8.0
            start = time.perf_counter()
            node._on_velocity(velocity)
            times['velocity'].append(time.perf_counter() - start)
            if name != 'no mission':
                pose = PoseStamped()
                _stamp(pose, t)
                pose.pose.position.x, pose.pose.position.z = east, 40.0
                start = time.perf_counter()
                node._on_pose(pose)
                times['pose'].append(time.perf_counter() - start)
            if i % 5 == 0:
                battery = BatteryState()
                _stamp(battery, t + 0.001)
                battery.voltage, battery.current, battery.percentage = 22.0, -20.0, 0.8
                battery.charge = battery.capacity = battery.design_capacity = float('nan')
                start = time.perf_counter()
                node._on_battery(battery)
                times['battery'].append(time.perf_counter() - start)
        result[name] = times
        node.destroy_node()
    return result


def large_plan_times(sizes: List[int]) -> None:
    """Time ``uav-power plan --json`` on zigzag waypoint files of ``sizes`` waypoints."""
    import subprocess
    params = Path(__file__).resolve().parents[1] / 'config' / 'dji_matrice100.yaml'
    wrapper = ('import resource, subprocess, sys, time; t = time.perf_counter(); '
               'code = subprocess.call(sys.argv[1:], stdout=subprocess.DEVNULL); '
               'print(time.perf_counter() - t, resource.getrusage('
               'resource.RUSAGE_CHILDREN).ru_maxrss / 1024, code)')
    with tempfile.TemporaryDirectory() as folder:
        for size in sizes:
            plan, out = Path(folder) / f'zigzag_{size}.csv', Path(folder) / 'plan.json'
            plan.write_text(zigzag(size))
            result = subprocess.run(
                [sys.executable, '-c', wrapper, str(Path(sys.executable).parent / 'uav-power'),
                 'plan', str(plan), '--params', str(params), '--json', str(out)],
                capture_output=True, text=True, check=True)
            seconds, peak_mb, code = result.stdout.split()
            print(f'uav-power plan --json, {size} waypoints: {float(seconds):.2f} s, peak '
                  f'{float(peak_mb):.0f} MB (exit {code})')


def main() -> int:
    """Run both parts and print their figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeats', type=int, default=30, help='plan_report repeats')
    parser.add_argument('--messages', type=int, default=20000,
                        help='velocity messages timed (a battery message every 5th)')
    parser.add_argument('--large', default='10000,100000',
                        help='waypoints of the large plans (comma-separated; empty: none)')
    args = parser.parse_args()
    plan_times(args.repeats)
    large_plan_times([int(n) for n in args.large.split(',') if n])
    with tempfile.TemporaryDirectory() as folder:
        plan = Path(folder) / 'zigzag.csv'
        plan.write_text(zigzag(100))
        rclpy.init()
        try:
            times = callback_times(args.messages, plan)
        finally:
            rclpy.try_shutdown()
    print('node callbacks, this process, same messages (median, p99):')
    for topic in ('velocity', 'pose', 'battery'):
        for name in ('no mission', 'mission', 'wind'):
            samples = sorted(times[name][topic])
            if not samples:
                continue
            p99 = samples[min(len(samples) - 1, int(0.99 * len(samples)))]
            print(f'  {topic:8s} {name:10s} median {statistics.median(samples) * 1e6:7.2f} '
                  f'us, p99 {p99 * 1e6:7.2f} us')
    ratio = (statistics.median(times['mission']['battery'])
             / statistics.median(times['no mission']['battery']))
    print(f'  battery callback with a mission over without: {ratio:.2f} (target: within 2)')
    wind = (statistics.median(times['wind']['battery'])
            / statistics.median(times['no mission']['battery']))
    print(f'  with a mission flown through the learned wind over without a mission: {wind:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
