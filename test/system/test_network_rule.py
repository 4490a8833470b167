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
from support.ros_harness import DEADLINE_S, Harness, twist

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

SCRIPT = Path(sys.executable).parent / 'power_estimator'
STRACE = shutil.which('strace')


@pytest.mark.skipif(STRACE is None, reason='strace is not installed on this machine')
def test_node_sends_datagrams_to_loopback_only(repo_root, tmp_path, processes):
    trace = tmp_path / 'strace.log'
    process = processes.start(
        [STRACE, '-f', '-qq', '-e', 'trace=sendto,sendmsg,sendmmsg,connect', '-o', trace,
         SCRIPT, '--ros-args', '--params-file', repo_root / 'config' / 'paper_table1.yaml'])
    harness = Harness()
    try:
        assert harness.wait_for_matching(), f'not matched{processes.report(process)}'
        t0 = time.time()
        step = [0]

        def publish() -> bool:
            harness.velocity.publish(twist(t0 + 0.01 * step[0], 1.0, 0.0, 0.0))
            step[0] += 1
            harness.spin_for(0.02)
            return len(harness.received['power/predicted']) > 10
        assert harness.spin_until(publish), f'no predictions{processes.report(process)}'
    finally:
        harness.destroy()
        # strace does not pass Ctrl-C on: interrupt the node itself, strace then exits.
        children = Path(f'/proc/{process.pid}/task/{process.pid}/children').read_text()
        for child in children.split():
            subprocess.run(['kill', '-INT', child], check=False)
        try:
            process.wait(timeout=DEADLINE_S)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    text = trace.read_text()
    destinations = re.findall(r'inet_addr\("([0-9.]+)"\)', text)
    destinations += re.findall(r'inet_pton\(AF_INET6, "([0-9a-f:.]+)"', text)
    assert destinations, 'no datagram traced: the check would prove nothing'
    off_machine = sorted({d for d in destinations
                          if not (d.startswith('127.') or d in ('::1', '0.0.0.0'))})
    assert off_machine == [], f'datagrams sent to {off_machine}'
