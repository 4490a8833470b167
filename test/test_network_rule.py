"""
The network rule, measured: DDS traffic of the node never leaves this machine.

With ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, rmw_fastrtps replaces the built-in
transports by shared memory plus a UDP transport whose only discovery peer is localhost,
so UDP sockets exist (``FASTDDS_BUILTIN_TRANSPORTS=SHM`` alone opens none). This test runs
the node under strace and requires that every datagram it sends goes to a loopback
address while it exchanges messages with a test node.
"""

from pathlib import Path
import re
import shutil
import subprocess
import sys
import time

import pytest
import rclpy

from ros_harness import Harness, twist

pytestmark = pytest.mark.ros

SCRIPT = Path(sys.executable).parent / 'power_estimator'
STRACE = shutil.which('strace')


@pytest.mark.skipif(STRACE is None, reason='strace is not installed on this machine')
def test_node_sends_datagrams_to_loopback_only(repo_root, tmp_path):
    trace = tmp_path / 'strace.log'
    process = subprocess.Popen(
        [STRACE, '-f', '-qq', '-e', 'trace=sendto,sendmsg,sendmmsg,connect', '-o', str(trace),
         str(SCRIPT), '--ros-args', '--params-file',
         str(repo_root / 'config' / 'paper_table1.yaml')],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    rclpy.init()
    harness = Harness()
    try:
        assert harness.wait_for_matching(30.0)
        t0 = time.time()
        for i in range(50):
            harness.velocity.publish(twist(t0 + 0.01 * i, 1.0, 0.0, 0.0))
            harness.spin_for(0.02)
        assert harness.spin_until(lambda: len(harness.received['power/predicted']) > 10, 10)
    finally:
        harness.destroy()
        rclpy.try_shutdown()
        # strace does not pass Ctrl-C on: interrupt the node itself, strace then exits.
        children = Path(f'/proc/{process.pid}/task/{process.pid}/children').read_text()
        for child in children.split():
            subprocess.run(['kill', '-INT', child], check=False)
        try:
            process.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            process.kill()
            process.communicate()
    text = trace.read_text()
    destinations = re.findall(r'inet_addr\("([0-9.]+)"\)', text)
    destinations += re.findall(r'inet_pton\(AF_INET6, "([0-9a-f:.]+)"', text)
    assert destinations, 'no datagram traced: the check would prove nothing'
    off_machine = sorted({d for d in destinations
                          if not (d.startswith('127.') or d in ('::1', '0.0.0.0'))})
    assert off_machine == [], f'datagrams sent to {off_machine}'
