"""
Signals: Ctrl-C and SIGTERM at any stage end cleanly, leaving no scratch files.

Each test is named after the behaviour it holds. Special files are made in ``tmp_path``
only (FIFOs, and a character device of our own when the machine allows mknod), never the
machine's own device nodes.
"""

from pathlib import Path
import sys

import pytest
from support.hostile import SCRIPT

from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.sources.bags.synthetic import standard_segments, write_flight


pytestmark = pytest.mark.slow


def _mapped(pid: int, name: str) -> bool:
    """Whether the process has mapped a library whose path holds ``name``."""
    try:
        return name in Path(f'/proc/{pid}/maps').read_text()
    except OSError:
        return False


@pytest.mark.parametrize('stage', ['numpy', '_rclpy_pybind11', 'librmw_fastrtps_cpp',
                                   'estimating with'])
def test_ctrl_c_at_any_stage_of_the_start_up_exits_cleanly(table1, processes, stage):
    """
    Ctrl-C while numpy loads, while rclpy loads, while the middleware starts, and once up.

    Each stage is awaited as a condition (the library mapped into the process, or the
    node's start-up line), never as a delay.
    """
    import signal
    import time
    node = processes.start([SCRIPT, '--ros-args', '--params-file', table1])
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and node.poll() is None:
        if (stage in processes.output(node)[1] if ' ' in stage
                else _mapped(node.pid, stage)):
            break
        time.sleep(0.001)
    else:
        pytest.fail(f'stage {stage} not reached{processes.report(node)}')
    node.send_signal(signal.SIGINT)
    code = node.wait(timeout=30)
    out, err = processes.output(node)
    assert code in (0, 130), processes.report(node)
    assert 'Traceback' not in err + out, processes.report(node)


def test_sigterm_once_up_stops_the_node_cleanly(table1, processes):
    """SIGTERM, as a process manager sends it, stops the node as Ctrl-C does: exit code 0."""
    import signal
    node = processes.start_node([SCRIPT, '--ros-args', '--params-file', table1])
    node.send_signal(signal.SIGTERM)
    assert node.wait(timeout=30) == 0, processes.report(node)
    assert 'Traceback' not in ''.join(processes.output(node)), processes.report(node)


#: A node whose clean-up hangs: rclpy.try_shutdown never returns (the watchdog at 1 s).
_HANGING_NODE = """
import rclpy
import sys, threading
import uav_power_estimator.ros.node as node
node.SHUTDOWN_WATCHDOG_S = 1.0
rclpy.try_shutdown = lambda *a, **k: threading.Event().wait()
sys.exit(node.main(sys.argv))
"""


def test_a_shutdown_that_hangs_exits_with_every_stack_on_stderr(table1, processes):
    """The watchdog: a clean-up stuck after Ctrl-C ends the process, with what it was doing."""
    import signal
    node = processes.start_node([sys.executable, '-c', _HANGING_NODE, '--ros-args',
                                 '--params-file', table1])
    node.send_signal(signal.SIGINT)
    assert node.wait(timeout=30) == 1, processes.report(node)
    err = processes.output(node)[1]
    assert 'Timeout (0:00:01)!' in err and '<lambda>' in err and 'run' in err, err


def test_sigterm_leaves_no_scratch_files(uav_power_cmd, table1, tmp_path, processes):
    import signal
    import time
    source = tmp_path / 'long'
    write_flight(source, build_power_model(load_config(table1)),
                 standard_segments() * 10, storage='mcap')
    out_folder = tmp_path / 'out'
    out_folder.mkdir()
    process = processes.start([*uav_power_cmd, 'replay', source, '--params', table1, '--csv',
                               out_folder / 'r.csv', '--bag-out', out_folder / 'bag'])
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not any(out_folder.iterdir()):
        assert process.poll() is None, processes.report(process)
        time.sleep(0.02)
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=30) == 143, processes.report(process)
    assert list(out_folder.iterdir()) == [], 'scratch files left behind'
