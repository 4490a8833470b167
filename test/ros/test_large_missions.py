"""A node fed a flight goes on publishing while it takes large missions (issue 34)."""

import json
import math
from pathlib import Path
import re
import time

import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64
from support.ros_harness import battery, DEADLINE_S, Harness, path, pose, status_values, twist
from test_node_process import start_node, stop_node

from uav_power_estimator.core.mission.plan import MAX_FOLLOWED_STEPS

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

HOME = (47.3977419, 8.5455938, 488.0)
#: The longest a published output may pause, s, and a parameter call may take.
MAX_GAP_S = 0.5
MAX_ANSWER_S = 1.0


def _plan(path_out: Path, waypoints: int) -> Path:
    """Write a QGroundControl plan of ``waypoints`` waypoints on a spiral around home."""
    def item(command, params, number, frame=3):
        return {'type': 'SimpleItem', 'command': command, 'frame': frame, 'params': params,
                'autoContinue': True, 'doJumpId': number}
    items = [item(22, [0, 0, 0, None, HOME[0], HOME[1], 30], 1)]
    for i in range(waypoints):
        angle, radius = i * 0.01, 1e-4 * (1.0 + i * 0.01)
        items.append(item(16, [0, 0, 0, None, HOME[0] + radius * math.cos(angle),
                               HOME[1] + radius * math.sin(angle), 30], i + 2))
    items.append(item(20, [0] * 7, waypoints + 2, frame=2))
    path_out.write_text(json.dumps({
        'fileType': 'Plan', 'groundStation': 'QGroundControl', 'version': 1,
        'geoFence': {}, 'rallyPoints': {},
        'mission': {'version': 2, 'hoverSpeed': 5, 'cruiseSpeed': 8, 'firmwareType': 12,
                    'vehicleType': 2, 'items': items, 'plannedHomePosition': list(HOME)}}))
    return path_out


def _rss_mb(pid: int) -> float:
    """Return a process's resident memory, MB (Linux /proc)."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024.0
    raise AssertionError(f'no VmRSS for {pid}')


def test_large_missions_never_silence_the_node(repo_root, processes, tmp_path):
    big, small = _plan(tmp_path / 'big.plan', 10_000), _plan(tmp_path / 'small.plan', 8)
    process = start_node(processes, '--params-file', repo_root / 'config' /
                         'dji_matrice100.yaml', '-p', 'diagnostics.rate_hz:=10.0')
    harness = Harness()
    arrivals = []
    harness.node.create_subscription(Float64, 'power/predicted',
                                     lambda _msg: arrivals.append(time.monotonic()), 50)
    client = harness.node.create_client(SetParameters, '/power_estimator/set_parameters')
    # A path of 100,000 poses, serialized before the flight (the tester must not pause).
    long_path = serialize_message(path(0.0, [(float(i), 0.0, 30.0) for i in range(100_000)]))
    statuses = []
    try:
        assert harness.wait_for_matching(), f'not matched{processes.report(process)}'
        assert client.wait_for_service(timeout_sec=DEADLINE_S)
        t0 = time.time()
        tick = [0]

        def fly(seconds):
            """Publish a cruise at 50 Hz (battery and pose at 10 Hz) for ``seconds``."""
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                t = t0 + 0.02 * tick[0]
                harness.velocity.publish(twist(t, 5.0, 0.0, 0.0))
                if tick[0] % 5 == 0:
                    harness.battery.publish(battery(t + 0.001, 22.0, -22.0, percentage=0.8))
                    harness.pose.publish(pose(t, 0.1 * tick[0], 0.0, 30.0))
                tick[0] += 1
                # Take every callback that is ready (outputs arrive at about 150 a second).
                stop = time.monotonic() + 0.02
                while time.monotonic() < stop:
                    harness.executor.spin_once(timeout_sec=0.002)
                status = harness.latest_status()
                if status is not None and (not statuses or statuses[-1] is not status):
                    statuses.append(status)

        def set_plan(plan):
            request = SetParameters.Request(parameters=[ParameterMsg(
                name='mission.plan_file', value=ParameterValue(
                    type=ParameterType.PARAMETER_STRING, string_value=str(plan)))])
            asked = time.monotonic()
            future = client.call_async(request)
            while not future.done() and time.monotonic() < asked + DEADLINE_S:
                fly(0.02)
            assert future.done(), 'the parameter call was never answered'
            assert future.result().results[0].successful, future.result().results[0].reason
            return time.monotonic() - asked

        def fly_until(key, value, timeout=DEADLINE_S):
            end = time.monotonic() + timeout
            while time.monotonic() < end:
                fly(0.1)
                if statuses and status_values(statuses[-1]).get(key, '') == value:
                    return True
            return False

        fly(2.0)
        marks = {'path': time.monotonic() - arrivals[0]}
        harness.path.publish(long_path)
        assert fly_until('mission_refused', f'mission/path: 100000 poses, more than '
                                            f'{MAX_FOLLOWED_STEPS - 1}'), \
            f'{status_values(statuses[-1])}{processes.report(process)}'
        marks['big'] = time.monotonic() - arrivals[0]
        before_mb = _rss_mb(process.pid)
        first = len(statuses)
        answered_big = set_plan(big)
        assert fly_until('mission_tables', 'ready'), processes.report(process)
        seen = [status_values(s).get('mission_tables') for s in statuses[first:]]
        values = status_values(statuses[-1])
        assert re.fullmatch(r'\d+/1\d{4}', values['mission_progress']), values
        assert 'mission_refused' not in values
        marks['small'] = time.monotonic() - arrivals[0]
        answered_small = set_plan(small)
        # The small plan's tables replace the large one's (its segments: fewer than 20).
        end = time.monotonic() + DEADLINE_S
        while time.monotonic() < end and not re.fullmatch(
                r'\d+/1?\d', status_values(statuses[-1]).get('mission_progress', '')):
            fly(0.1)
        assert status_values(statuses[-1])['mission_tables'] == 'ready'
        assert re.fullmatch(r'\d+/1?\d', status_values(statuses[-1])['mission_progress'])
        fly(1.0)
        after_mb = _rss_mb(process.pid)
    finally:
        harness.destroy()
    code, out, err = stop_node(processes, process)
    assert code == 0 and 'Traceback' not in err + out and 'terminate called' not in err, \
        processes.report(process)
    gaps = [b - a for a, b in zip(arrivals, arrivals[1:])]
    assert len(arrivals) > 200 and max(gaps) <= MAX_GAP_S, (
        len(arrivals), max(gaps), [(round(a - arrivals[0], 2), round(g, 2))
                                   for a, g in zip(arrivals, gaps) if g > 0.1], marks)
    assert answered_big <= MAX_ANSWER_S and answered_small <= MAX_ANSWER_S, \
        (answered_big, answered_small)
    assert 'loading' in seen, seen  # the old mission's energies went on meanwhile
    # Once the large mission is replaced, its memory is given back (within 50 MB).
    assert after_mb - before_mb <= 50.0, (before_mb, after_mb)
    values = status_values(statuses[-1])
    assert values['rejected.mission_path.too_long'] == '1', values
    assert 'following the mission of' in err, err
