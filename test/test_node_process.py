"""The power_estimator console script as a process, with a params file and remaps."""

from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
import rclpy

from ros_harness import battery, Harness, twist

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.gong import total_power

pytestmark = pytest.mark.ros

SCRIPT = Path(sys.executable).parent / 'power_estimator'


def start_node(*ros_args, script=SCRIPT, env=None):
    """Start the node process; its output goes to pipes."""
    assert Path(script).exists(), f'console script missing: {script}'
    return subprocess.Popen([str(script), '--ros-args', *map(str, ros_args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)


def stop_node(process, timeout=15.0):
    """Send SIGINT and return (exit code, stdout, stderr)."""
    process.send_signal(signal.SIGINT)
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        out, err = process.communicate()
        pytest.fail(f'node did not exit on SIGINT; stderr: {err}')
    return process.returncode, out, err


@pytest.fixture(scope='module', autouse=True)
def ros_context():
    rclpy.init()
    yield
    rclpy.try_shutdown()


def test_console_script_with_params_file_and_mavros_remaps(repo_root):
    params = repo_root / 'config' / 'paper_table1.yaml'
    process = start_node('--params-file', params,
                         '-r', 'velocity:=/mavros/local_position/velocity_local',
                         '-r', 'battery:=/mavros/battery', '-p', 'battery.energy_wh:=100.0')
    harness = Harness(velocity_topic='/mavros/local_position/velocity_local',
                      battery_topic='/mavros/battery')
    try:
        assert harness.wait_for_matching(20.0), 'node topics not matched'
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
        assert harness.spin_until(publish, 20.0), harness.received
        expected = float(total_power(config.airframe, 10.0, 0.0, variant='paper'))
        assert harness.received['power/predicted'][-1] == pytest.approx(expected, rel=1e-12)
        assert harness.received['power/measured'][-1] == pytest.approx(198.0)
        assert harness.received['endurance/time_remaining'][-1] > 0.0
        assert harness.spin_until(lambda: harness.latest_status() is not None, 5.0)
    finally:
        harness.destroy()
        code, out, err = stop_node(process)
    assert code == 0, err
    assert 'Traceback' not in err + out


def test_missing_required_parameter_is_one_line_exit_2(tmp_path):
    params = tmp_path / 'broken.yaml'
    params.write_text('/**:\n  ros__parameters:\n    airframe:\n      rotors: 4\n',
                      encoding='utf-8')
    process = start_node('--params-file', params)
    out, err = process.communicate(timeout=30)
    assert process.returncode == 2
    errors = [line for line in err.splitlines() if 'error' in line]
    assert errors == [line for line in err.splitlines() if line.strip()]
    assert 'missing required parameter airframe.mass_kg' in err
    assert 'Traceback' not in err


def test_out_of_range_parameter_is_named(repo_root):
    process = start_node('--params-file', repo_root / 'config' / 'paper_table1.yaml',
                         '-p', 'airframe.rotors:=0')
    out, err = process.communicate(timeout=30)
    assert process.returncode == 2
    assert 'airframe.rotors' in err and 'Traceback' not in err
