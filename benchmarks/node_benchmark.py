#!/usr/bin/env python3
"""
Benchmark the power_estimator node against a bare rclpy node on the same topics.

Three figures, each for power_estimator and for the bare node (benchmarks/bare_node.py),
measured in the same run, and their ratio:

1. processing time inside the callbacks (median, p99), timed in this process on real
   deserialised messages; the accelerometer's (``imu``, four per velocity message as a
   200 Hz IMU beside a 50 Hz velocity) with ``model.thrust_exponent`` 1;
2. end-to-end latency from a battery publish to the matching power/measured receipt,
   with the node in its own process, over DDS (shared memory);
3. the node process's CPU share, at 50 Hz velocity and 10 Hz battery, and when fed as
   fast as possible.

DDS stays on this machine: the variables of the network rule are set before rclpy loads.

Usage: python benchmarks/node_benchmark.py [--seconds S] [--flood N]
"""

import argparse
import os
from pathlib import Path
import signal
import statistics
import subprocess
import sys
import time
from typing import Dict, List

os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(99 + os.getpid() % 3))  # outside the suite's

from bare_node import BareNode  # noqa: E402, I100
from geometry_msgs.msg import TwistStamped  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from sensor_msgs.msg import BatteryState, Imu  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from uav_power_estimator.core.config import read_parameter_file  # noqa: E402
from uav_power_estimator.ros.node import PowerEstimatorNode  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

PARAMS = ROOT / 'config' / 'paper_table1.yaml'
BIN = Path(sys.executable).parent


def _velocity(t: float, i: int) -> TwistStamped:
    msg = TwistStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int((t % 1) * 1e9)
    msg.twist.linear.x = 5.0 + 0.001 * (i % 100)
    msg.twist.linear.z = 0.5
    return msg


def _battery(t: float, i: int) -> BatteryState:
    msg = BatteryState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int((t % 1) * 1e9)
    msg.voltage = 20.0 + (i % 4096) / 1024.0  # exact in float32: identifies the sample
    msg.current = -10.0
    msg.percentage = 0.8
    nan = float('nan')
    msg.charge = msg.capacity = msg.design_capacity = nan
    return msg


def _imu(t: float, i: int) -> Imu:
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int((t % 1) * 1e9)
    msg.linear_acceleration.x = 0.01 * (i % 7)
    msg.linear_acceleration.z = -9.8 - 0.001 * (i % 100)
    return msg


def _percentiles(samples: List[float]) -> str:
    ordered = sorted(samples)
    p99 = ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))]
    return f'median {statistics.median(ordered) * 1e6:7.2f} us, p99 {p99 * 1e6:7.2f} us'


def callback_times(count: int) -> Dict[str, Dict[str, List[float]]]:
    """Time the callbacks of both nodes on the same messages, in this process."""
    overrides = [Parameter(k, value=v) for k, v in read_parameter_file(PARAMS).items()]
    overrides.append(Parameter('battery.energy_wh', value=100.0))
    overrides.append(Parameter('model.thrust_exponent', value=1.0))
    nodes = {'power_estimator': PowerEstimatorNode(parameter_overrides=overrides),
             'bare': BareNode(imu=True)}
    result = {}
    t0 = time.time()
    for name, node in nodes.items():
        velocity, battery, imu = [], [], []
        for i in range(count):
            t = t0 + 0.02 * i
            for k in range(4):
                msg = _imu(t - 0.005 * (4 - k), 4 * i + k)
                start = time.perf_counter()
                node._on_imu(msg)
                imu.append(time.perf_counter() - start)
            msg = _velocity(t, i)
            start = time.perf_counter()
            node._on_velocity(msg)
            velocity.append(time.perf_counter() - start)
            if i % 5 == 0:
                msg = _battery(t + 0.001, i)
                start = time.perf_counter()
                node._on_battery(msg)
                battery.append(time.perf_counter() - start)
        result[name] = {'velocity': velocity, 'battery': battery, 'imu': imu}
        node.destroy_node()
    return result


def _cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


class Feeder:
    """Publishes inputs and records power/measured receipts, in this process."""

    def __init__(self) -> None:
        """Create the publishers and the receipt subscription."""
        self.node = Node('benchmark_feeder')
        self.velocity = self.node.create_publisher(TwistStamped, 'velocity', 50)
        self.battery = self.node.create_publisher(BatteryState, 'battery', 50)
        self.sent: Dict[float, float] = {}
        self.latency: List[float] = []
        self.received = 0
        self.node.create_subscription(Float64, 'power/measured', self._on_measured, 50)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)

    def _on_measured(self, msg: Float64) -> None:
        now = time.perf_counter()
        self.received += 1
        voltage = msg.data / 10.0
        sent = self.sent.pop(round(voltage, 6), None)
        if sent is not None:
            self.latency.append(now - sent)

    def wait_for_match(self, timeout: float = 30.0) -> None:
        """Spin until the node under test subscribes and publishes."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if (self.battery.get_subscription_count() and self.velocity.get_subscription_count()
                    and self.node.count_publishers('/power/measured')):
                return
            self.executor.spin_once(timeout_sec=0.05)
        raise RuntimeError('the node under test did not appear on DDS')

    def run_rate(self, seconds: float) -> None:
        """Publish velocity at 50 Hz and battery at 10 Hz for ``seconds``."""
        start = time.perf_counter()
        i = 0
        while time.perf_counter() - start < seconds:
            t = time.time()
            self.velocity.publish(_velocity(t, i))
            if i % 5 == 0:
                msg = _battery(t + 0.001, i)
                self.sent[round(msg.voltage, 6)] = time.perf_counter()
                self.battery.publish(msg)
            i += 1
            deadline = start + 0.02 * i
            while time.perf_counter() < deadline:
                self.executor.spin_once(timeout_sec=max(0.0, deadline - time.perf_counter()))

    def run_flood(self, count: int) -> float:
        """Publish ``count`` velocity and count/5 battery messages back to back."""
        start = time.perf_counter()
        t0 = time.time()
        for i in range(count):
            self.velocity.publish(_velocity(t0 + 1e-4 * i, i))
            if i % 5 == 0:
                self.battery.publish(_battery(t0 + 1e-4 * i + 1e-5, i))
            self.executor.spin_once(timeout_sec=0.0)
        return time.perf_counter() - start


def measure_process(command: List[str], seconds: float, flood: int) -> Dict[str, float]:
    """Start a node process, feed it at rate then flooded; return latency and CPU figures."""
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               text=True)
    feeder = Feeder()
    try:
        feeder.wait_for_match()
        feeder.run_rate(1.0)  # warm-up
        feeder.latency.clear()
        cpu, wall = _cpu_seconds(process.pid), time.perf_counter()
        feeder.run_rate(seconds)
        rate_cpu = (_cpu_seconds(process.pid) - cpu) / (time.perf_counter() - wall)
        latency = list(feeder.latency)
        cpu, wall = _cpu_seconds(process.pid), time.perf_counter()
        received = feeder.received
        flood_wall = feeder.run_flood(flood)
        end = time.monotonic() + 2.0
        while time.monotonic() < end:
            feeder.executor.spin_once(timeout_sec=0.05)
        flood_cpu = (_cpu_seconds(process.pid) - cpu) / (time.perf_counter() - wall)
        flood_received = feeder.received - received
    finally:
        feeder.executor.shutdown()
        feeder.node.destroy_node()
        process.send_signal(signal.SIGINT)
        process.communicate(timeout=30)
    return {'latency': latency, 'rate_cpu': rate_cpu, 'flood_cpu': flood_cpu,
            'flood_rate': flood / flood_wall, 'flood_received': flood_received}


def main() -> int:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=20.0,
                        help='duration of the 50 Hz / 10 Hz phase per node')
    parser.add_argument('--flood', type=int, default=20000,
                        help='velocity messages of the as-fast-as-possible phase')
    parser.add_argument('--callbacks', type=int, default=20000,
                        help='velocity messages timed inside the callbacks')
    args = parser.parse_args()
    rclpy.init()
    try:
        times = callback_times(args.callbacks)
        print('processing inside the callbacks (this process, same messages):')
        for topic in ('velocity', 'battery', 'imu'):
            est = times['power_estimator'][topic]
            bare = times['bare'][topic]
            extra = statistics.median(est) - statistics.median(bare)
            print(f'  {topic:8s} power_estimator {_percentiles(est)}')
            print(f'  {topic:8s} bare node       {_percentiles(bare)}')
            print(f'  {topic:8s} added by the estimator: {extra * 1e6:.2f} us per message '
                  f'(median), ratio {statistics.median(est) / statistics.median(bare):.2f}')
        commands = {
            'power_estimator': [str(BIN / 'power_estimator'), '--ros-args', '--params-file',
                                str(PARAMS), '-p', 'battery.energy_wh:=100.0'],
            'bare': [sys.executable, str(ROOT / 'benchmarks' / 'bare_node.py')],
        }
        figures = {name: measure_process(command, args.seconds, args.flood)
                   for name, command in commands.items()}
    finally:
        rclpy.try_shutdown()
    print(f'end to end, battery publish -> power/measured receipt '
          f'({args.seconds:g} s at 50 Hz + 10 Hz):')
    for name, figure in figures.items():
        print(f'  {name:15s} {_percentiles(figure["latency"])} '
              f'({len(figure["latency"])} samples)')
    print('CPU share of the node process:')
    est, bare = figures['power_estimator'], figures['bare']
    for phase, label in (('rate_cpu', '50 Hz + 10 Hz'), ('flood_cpu', 'as fast as possible')):
        ratio = est[phase] / bare[phase] if bare[phase] > 0 else float('nan')
        print(f'  {label:20s} power_estimator {100 * est[phase]:6.2f} %, bare '
              f'{100 * bare[phase]:6.2f} %, ratio {ratio:.2f}')
    for name, figure in figures.items():
        print(f'  flood, {name}: published {figure["flood_rate"]:,.0f} velocity msg/s, '
              f'{figure["flood_received"]} power/measured received')
    return 0


if __name__ == '__main__':
    sys.exit(main())
