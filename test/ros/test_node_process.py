"""The power_estimator console script as a process, with a params file and remaps."""

from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
from support.ros_harness import battery, DEADLINE_S, Harness, twist

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.gong import total_power

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

SCRIPT = Path(sys.executable).parent / 'power_estimator'


def start_node(processes, *ros_args, script=SCRIPT, env=None):
    """Start the node process; its output goes to files that failure messages show."""
    assert Path(script).exists(), f'console script missing: {script}'
    return processes.start([script, '--ros-args', *ros_args], env=env)


def stop_node(processes, process, timeout=DEADLINE_S):
    """Send SIGINT and return (exit code, stdout, stderr)."""
    process.send_signal(signal.SIGINT)
    try:
        process.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
        pytest.fail(f'node did not exit on SIGINT{processes.report(process)}')
    return (process.returncode, *processes.output(process))


def finish(processes, process, timeout=DEADLINE_S):
    """Wait for a node that is expected to exit by itself; return (code, stdout, stderr)."""
    try:
        process.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f'node did not exit by itself{processes.report(process)}')
    return (process.returncode, *processes.output(process))


def test_console_script_with_params_file_and_mavros_remaps(repo_root, processes):
    params = repo_root / 'config' / 'paper_table1.yaml'
    process = start_node(processes, '--params-file', params,
                         '-r', 'velocity:=/mavros/local_position/velocity_local',
                         '-r', 'battery:=/mavros/battery', '-p', 'battery.energy_wh:=100.0')
    harness = Harness(velocity_topic='/mavros/local_position/velocity_local',
                      battery_topic='/mavros/battery')
    try:
        assert harness.wait_for_matching(), \
            f'node topics not matched{processes.report(process)}'
        config = load_config(params)
        t0 = time.time()
        step = [0]

        def publish():
            t = t0 + 0.01 * step[0]
            step[0] += 1
            harness.velocity.publish(twist(t, 6.0, 8.0, 0.0))
            harness.battery.publish(battery(t + 0.001, 22.0, -9.0, percentage=0.8))
            harness.spin_for(0.05)
            return all(harness.received[k] for k in ('power/predicted', 'power/measured',
                                                     'endurance/time_remaining'))
        assert harness.spin_until(publish), f'{harness.received}{processes.report(process)}'
        expected = float(total_power(config.airframe, 10.0, 0.0, variant='paper'))
        assert harness.received['power/predicted'][-1] == pytest.approx(expected, rel=1e-12)
        assert harness.received['power/measured'][-1] == pytest.approx(198.0)
        assert harness.received['endurance/time_remaining'][-1] > 0.0
        assert harness.spin_until(lambda: harness.latest_status() is not None), \
            f'no diagnostics{processes.report(process)}'
    finally:
        harness.destroy()
    code, out, err = stop_node(processes, process)
    assert code == 0, processes.report(process)
    assert 'Traceback' not in err + out


def test_a_crash_in_the_node_writes_its_python_stacks(repo_root, processes):
    """A segfault (once seen in the middleware after a Ctrl-C) leaves where each thread was."""
    process = start_node(processes, '--params-file', repo_root / 'config' / 'paper_table1.yaml')
    harness = Harness()
    try:
        assert harness.wait_for_matching(), f'node not up{processes.report(process)}'
    finally:
        harness.destroy()
    process.send_signal(signal.SIGSEGV)
    code, _out, err = finish(processes, process)
    assert code == -signal.SIGSEGV, processes.report(process)
    assert 'Fatal Python error: Segmentation fault' in err, err
    assert 'uav_power_estimator/ros/node.py' in err, err


def test_missing_required_parameter_is_one_line_exit_2(tmp_path, processes):
    params = tmp_path / 'broken.yaml'
    params.write_text('/**:\n  ros__parameters:\n    airframe:\n      rotors: 4\n',
                      encoding='utf-8')
    process = start_node(processes, '--params-file', params)
    code, out, err = finish(processes, process)
    assert code == 2, processes.report(process)
    errors = [line for line in err.splitlines() if 'error' in line]
    assert errors == [line for line in err.splitlines() if line.strip()]
    assert 'missing required parameter airframe.mass_kg' in err
    assert 'Traceback' not in err


def test_out_of_range_parameter_is_named(repo_root, processes):
    process = start_node(processes, '--params-file', repo_root / 'config' / 'paper_table1.yaml',
                         '-p', 'airframe.rotors:=0')
    code, out, err = finish(processes, process)
    assert code == 2, processes.report(process)
    assert 'airframe.rotors' in err and 'Traceback' not in err


def test_a_stray_node_in_the_domain_is_named_not_silently_heard(repo_root, processes):
    """The harness refuses to test beside a second estimator, and says where it is."""
    import os
    stray = start_node(processes, '--params-file', repo_root / 'config' / 'paper_table1.yaml',
                       '-r', '__node:=stray_estimator')
    from rclpy.parameter import Parameter
    from uav_power_estimator.core.config import read_parameter_file
    from uav_power_estimator.ros.node import PowerEstimatorNode
    values = read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')
    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    harness = Harness(extra_nodes=[node])
    try:
        # Both estimators matched first (the stray's start-up line is the condition).
        assert harness.spin_until(lambda: 'estimating with' in processes.output(stray)[1]), \
            processes.report(stray)
        assert harness.spin_until(
            lambda: len(harness.node.get_publishers_info_by_topic('/power/predicted')) >= 2)
        with pytest.raises(AssertionError, match='2 nodes publish /power/predicted') as caught:
            harness.wait_for_matching()
        assert f'ROS domain {os.environ["ROS_DOMAIN_ID"]}' in str(caught.value)
    finally:
        harness.destroy()
        node.destroy_node()


def test_the_learned_file_is_written_at_shutdown_and_read_back(repo_root, processes, tmp_path):
    from uav_power_estimator.core.learned_file import read_learned_state
    learned = tmp_path / 'learned.yaml'
    process = start_node(processes, '--params-file',
                         repo_root / 'config' / 'dji_matrice100_base.yaml',
                         '-p', f'learning.output_file:={learned}')
    harness = Harness()
    try:
        assert harness.wait_for_matching(), processes.report(process)
        t0 = time.time()
        step = [0]

        def publish():
            t = t0 + 0.1 * step[0]
            step[0] += 1
            harness.velocity.publish(twist(t, 0.0, 0.0, 0.0))
            harness.battery.publish(battery(t + 0.01, 22.0, -450.0 / 22.0))
            harness.spin_for(0.02)
            return len(harness.received['power/adapted']) >= 30
        assert harness.spin_until(publish), processes.report(process)
    finally:
        harness.destroy()
    code, out, err = stop_node(processes, process)
    assert code == 0, processes.report(process)
    assert f'wrote {learned}' in err, processes.report(process)
    state = read_learned_state(learned)
    assert state.samples > 0 and state.values[0] > 1.2  # 450 W against 290 W of the base
    # A learned file gone bad stops the next start in one line, exit 2.
    learned.write_text(learned.read_text().replace('samples: ', 'samples: -'))
    process = start_node(processes, '--params-file',
                         repo_root / 'config' / 'dji_matrice100_base.yaml',
                         '-p', f'learning.initial_file:={learned}')
    code, out, err = finish(processes, process)
    assert code == 2, processes.report(process)
    assert 'learning.samples' in err and 'Traceback' not in err
    assert len([line for line in err.splitlines() if line.strip()]) == 1, err
