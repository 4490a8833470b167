"""
Hostile input: nothing hangs, fills the disk, overwrites an input, or prints a traceback.

Each test is named after the behaviour it holds. Special files are made in ``tmp_path``
only (FIFOs, and a character device of our own when the machine allows mknod), never the
machine's own device nodes.
"""

import hashlib
import math
import os
from pathlib import Path
import shutil
import stat
import subprocess
import sys
import threading

import numpy as np
import pytest

from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.sources.bags.reader import open_bag
from uav_power_estimator.sources.bags.synthetic import Segment, standard_segments, write_flight
from uav_power_estimator.sources.bags.writer import battery_state, twist_stamped, write_messages

pytestmark = pytest.mark.slow

TWIST = 'geometry_msgs/msg/TwistStamped'
BATTERY = 'sensor_msgs/msg/BatteryState'


def _run(cmd, *args, timeout=120, **kwargs):
    return subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, **kwargs)


def _one_line_error(result, *words):
    """
    Assert exit code 2, one error line on stderr, no traceback, ``words`` in that line.

    Progress lines before it (fit prints one per bag) are not errors.
    """
    lines = [line for line in result.stderr.splitlines() if 'error' in line]
    assert result.returncode == 2, result.stderr + result.stdout
    assert len(lines) == 1 and 'Traceback' not in result.stderr, result.stderr
    assert result.stderr.strip().splitlines()[-1] == lines[0], result.stderr
    for word in words:
        assert str(word) in lines[0], lines[0]
    return lines[0]


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    for item in sorted(path.rglob('*')) if path.is_dir() else [path]:
        if item.is_file():
            h.update(item.name.encode())
            h.update(item.read_bytes())
    return h.hexdigest()


@pytest.fixture(scope='module')
def table1(repo_root):
    return repo_root / 'config' / 'paper_table1.yaml'


@pytest.fixture(scope='module')
def bag(tmp_path_factory, table1):
    path = tmp_path_factory.mktemp('bags') / 'flight'
    write_flight(path, build_power_model(load_config(table1)),
                 [Segment(1.0, ground=True), Segment(4.0, vertical_mps=1.0),
                  Segment(4.0, horizontal_mps=5.0)], storage='mcap', noise_w=1.0)
    return path


def _gap_bag(path: Path, first_log_ns: int, gap_s: float) -> int:
    """Write a short flight whose log time jumps by ``gap_s`` or starts at ``first_log_ns``."""
    messages = []
    t = 1_700_000_000.0
    for i in range(40):
        log_ns = first_log_ns if i == 0 else int((t + i * 0.1 + (gap_s if i >= 20 else 0))
                                                 * 1e9)
        stamp = t + i * 0.1 + (gap_s if i >= 20 else 0)
        messages.append(('/velocity', TWIST, log_ns, twist_stamped(stamp, 3.0, 0.0, 0.0)))
        messages.append(('/battery', BATTERY, log_ns + 1000,
                         battery_state(stamp, 22.0, -10.0, percentage=0.8)))
    write_messages(path, messages, storage='mcap')
    return len(messages)


@pytest.mark.parametrize('first_log_ns, gap_s', [(None, 1e5), (0, 0.0)])
def test_diagnostics_in_a_written_bag_follow_the_messages_not_the_log_time_gaps(
        uav_power_cmd, table1, tmp_path, first_log_ns, gap_s):
    source = tmp_path / 'gappy'
    count = _gap_bag(source, int(1_700_000_000e9) if first_log_ns is None else first_log_ns,
                     gap_s)
    out = tmp_path / 'out'
    result = _run(uav_power_cmd, 'replay', source, '--params', table1, '--csv',
                  tmp_path / 'r.csv', '--bag-out', out, timeout=60)
    assert result.returncode == 0, result.stderr
    with open_bag(out) as reader:
        diagnostics = sum(c.msgcount for c in reader.connections if c.topic == '/diagnostics')
    assert 0 < diagnostics <= 2 * count
    assert sum(f.stat().st_size for f in out.rglob('*')) < 1_000_000


def _cases(bag, table1, tmp):
    mcap = next(bag.glob('*.mcap'))
    link = tmp / 'link.csv'
    link.symlink_to(mcap)
    return {
        'csv is a file of the input bag': (
            ['replay', bag, '--params', table1, '--csv', mcap], ['--csv', 'FLIGHT']),
        'csv is the bag metadata': (
            ['replay', bag, '--params', table1, '--csv', bag / 'metadata.yaml'],
            ['--csv', 'FLIGHT']),
        'csv is the bag file through a symlink': (
            ['replay', bag, '--params', table1, '--csv', link], ['--csv', 'FLIGHT']),
        'curve csv is the parameter file': (
            ['curve', '--params', table1, '--regime', 'hover', '--csv', table1],
            ['--csv', '--params']),
        'curve csv is the plot': (
            ['curve', '--params', table1, '--regime', 'hover', '--csv', tmp / 'a.png',
             '--plot', tmp / 'a.png'], ['--csv', '--plot']),
        'fit report is the fitted file': (
            ['fit', bag, '--params', table1, '--out', tmp / 'f.yaml', '--report',
             tmp / 'f.yaml'], ['--out', '--report']),
        'replay csv inside the output bag': (
            ['replay', bag, '--params', table1, '--csv', tmp / 'x', '--bag-out', tmp / 'x'],
            ['--csv', '--bag-out']),
    }


def test_an_output_that_resolves_to_an_input_or_another_output_is_refused(
        uav_power_cmd, bag, table1, tmp_path):
    before = {path: _digest(path) for path in (bag, table1)}
    for name, (args, words) in _cases(bag, table1, tmp_path).items():
        result = _run(uav_power_cmd, *args)
        line = _one_line_error(result, *words)
        assert 'overwrite' in line or 'same output' in line, (name, line)
    assert {path: _digest(path) for path in before} == before
    assert not (tmp_path / 'f.yaml').exists() and not (tmp_path / 'x').exists()


def test_a_symlink_output_writes_its_target_and_stays_a_link(uav_power_cmd, table1, tmp_path):
    target = tmp_path / 'real.csv'
    target.write_text('old\n')
    link = tmp_path / 'link.csv'
    link.symlink_to(target)
    result = _run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'hover', '--csv',
                  link)
    assert result.returncode == 0, result.stderr
    assert link.is_symlink() and target.read_text().startswith('rotors,')


def test_a_fifo_output_is_written_into_not_replaced(uav_power_cmd, table1, tmp_path):
    fifo = tmp_path / 'pipe'
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_text()), daemon=True)
    reader.start()
    result = _run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'hover', '--csv',
                  fifo, timeout=60)
    reader.join(30)
    assert result.returncode == 0, result.stderr
    assert stat.S_ISFIFO(fifo.stat().st_mode)
    assert received and received[0].startswith('rotors,')


def test_dash_writes_the_csv_to_standard_output(uav_power_cmd, table1, bag):
    result = _run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'hover', '--csv',
                  '-')
    assert result.returncode == 0 and result.stdout.startswith('rotors,'), result.stderr
    assert 'wrote' in result.stderr
    result = _run(uav_power_cmd, 'replay', bag, '--params', table1, '--csv', '-')
    assert result.returncode == 0 and result.stdout.startswith('stamp_s,'), result.stderr


def _full_device(tmp_path: Path) -> Path:
    """Make a character device of our own that fails writes with ENOSPC, like /dev/full."""
    device = tmp_path / 'full'
    try:
        os.mknod(device, stat.S_IFCHR | 0o600, os.makedev(1, 7))
        with open(device, 'wb') as stream:
            stream.write(b'x')
            stream.flush()
    except PermissionError:
        pytest.skip('this machine does not allow mknod in a temporary folder')
    except OSError:
        return device  # the write failed: the device behaves like /dev/full
    pytest.skip('the device made with mknod accepts writes: not a full device here')


def test_a_curve_whose_plot_fails_leaves_no_csv(uav_power_cmd, table1, tmp_path):
    # The CSV is complete when the plot fails to reach a full device.
    device = _full_device(tmp_path)
    csv_path = tmp_path / 'curve.csv'
    result = _run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'forward',
                  '--speeds', '0:5:1', '--csv', csv_path, '--plot', device)
    _one_line_error(result, '--plot')
    assert not csv_path.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ['full']


def test_a_fit_whose_plots_fail_leaves_neither_file_nor_report(uav_power_cmd, bag, table1,
                                                               tmp_path):
    # The parameter file and the report are staged when the plots folder fails.
    blocker = tmp_path / 'file'
    blocker.write_text('not a folder')
    out, report = tmp_path / 'fitted.yaml', tmp_path / 'report.json'
    result = _run(uav_power_cmd, 'fit', bag, '--params', table1, '--out', out, '--report',
                  report, '--plots', blocker / 'plots')
    _one_line_error(result, '--plots')
    assert not out.exists() and not report.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ['file']


def _metadata_bag(bag: Path, tmp_path: Path, name: str, text: bytes) -> Path:
    copy = tmp_path / name
    shutil.copytree(bag, copy)
    (copy / 'metadata.yaml').write_bytes(text)
    return copy


def test_bad_bag_metadata_is_one_line(uav_power_cmd, bag, table1, tmp_path):
    metadata = (bag / 'metadata.yaml').read_bytes()
    cases = {
        'binary': b'\xff\xfe' + metadata,
        'list': b'- 1\n- 2\n',
        'payload': metadata.replace(b'custom_data:', b'custom_data:\n    payload_kg: heavy',
                                    1) if b'custom_data:' in metadata else None,
    }
    for name, text in cases.items():
        if text is None:
            continue
        broken = _metadata_bag(bag, tmp_path, name, text)
        result = _run(uav_power_cmd, 'replay', broken, '--params', table1, '--csv',
                      tmp_path / f'{name}.csv')
        _one_line_error(result, broken)


def test_a_demo_bag_whose_payload_is_not_a_number_is_one_line(uav_power_cmd, bag, table1,
                                                              tmp_path):
    heavy = tmp_path / 'heavy'
    write_messages(heavy, [('/mavros/local_position/velocity_local', TWIST, 1,
                            twist_stamped(1.0, 0.0, 0.0, 0.0))],
                   custom_data={'payload_kg': 'heavy'})
    result = _run(uav_power_cmd, 'demo', '--bag', heavy, '--params', table1, '--seconds', '1')
    _one_line_error(result, 'payload_kg', 'heavy')


@pytest.mark.parametrize('body, words', [
    ('ROTORS', ['airframe.rotors', 'type int']),
    ('MASS', ['airframe.mass_kg', 'type float']),
    ('    a: &a [*a]\n', ['alias']),
    ('    a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n'
     + ''.join(f'    {b}: &{b} [*{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}]\n'
               for a, b in zip('abcdefgh', 'bcdefghi')), ['alias']),
    ('    velocity_frme: ned\n', ['velocity_frme', 'did you mean velocity_frame']),
])
def test_a_hostile_parameter_file_is_one_line(uav_power_cmd, table1, tmp_path, body, words):
    path = tmp_path / 'hostile.yaml'
    text = table1.read_text(encoding='utf-8')
    if body == 'ROTORS':
        text = text.replace('rotors: 4\n', 'rotors: ' + '9' * 400 + '\n')
    elif body == 'MASS':
        text = text.replace('mass_kg: 2.03943243', 'mass_kg: ' + '9' * 400)
    else:
        text += body
    path.write_text(text, encoding='utf-8')
    result = _run(uav_power_cmd, 'curve', '--params', path, '--regime', 'hover', '--csv',
                  tmp_path / 'x.csv', timeout=30)
    _one_line_error(result, path, *words)


@pytest.mark.parametrize('value, words', [
    ('9' * 400, ['airframe.rotors', 'type int']),
    ('1:00', ['airframe.rotors', "'1:00'"]),
])
def test_param_values_are_typed_as_ros_2_types_them(uav_power_cmd, table1, tmp_path, value,
                                                    words):
    result = _run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'hover', '--csv',
                  tmp_path / 'x.csv', '--param', f'airframe.rotors={value}')
    _one_line_error(result, *words)
    # 0x4 is 4 in ROS 2 (strtol with base 0), and so here.
    result = _run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'hover', '--csv',
                  tmp_path / 'y.csv', '--param', 'airframe.rotors=0x4')
    assert result.returncode == 0, result.stderr
    assert (tmp_path / 'y.csv').read_text().splitlines()[1].startswith('4,')


def test_a_curve_never_marks_an_empty_cell_valid_and_refuses_a_huge_grid(
        uav_power_cmd, table1, tmp_path):
    out = tmp_path / 'c.csv'
    result = _run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'descent',
                  '--speeds', '0:1e6:1e4', '--csv', out)
    assert result.returncode == 0 and 'Warning' not in result.stderr, result.stderr
    rows = [line.split(',') for line in out.read_text().splitlines()[1:]]
    assert rows and all(row[4] != '' for row in rows if row[-1] == 'true')
    assert any(row[-1] == 'false' for row in rows)
    result = _run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'forward',
                  '--speeds', '0:999999:1', '--csv', out)
    _one_line_error(result, '--speeds')
    result = _run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'forward',
                  '--speeds', '0:5:1', '--rotors', '1000000', '--csv', out)
    _one_line_error(result, '--rotors', '64')


def test_play_refuses_an_absurd_rate(uav_power_cmd, bag):
    for rate in ('1e-300', '1e300', 'nan'):
        _one_line_error(_run(uav_power_cmd, 'play', bag, '--rate', rate), '--rate')


def test_an_empty_bag_is_an_error_and_rejections_are_explained(uav_power_cmd, table1,
                                                               tmp_path):
    empty = tmp_path / 'empty'
    write_messages(empty, [('/velocity', TWIST, 1, twist_stamped(1.0, 0.0, 0.0, 0.0))])
    result = _run(uav_power_cmd, 'replay', empty, '--params', table1, '--csv',
                  tmp_path / 'e.csv')
    _one_line_error(result, empty)
    assert not (tmp_path / 'e.csv').exists()
    rejected = tmp_path / 'rejected'
    write_messages(rejected, [
        ('/velocity', TWIST, i + 1, twist_stamped(1.0 + i, 0.0, 0.0, 0.0)) for i in range(5)
    ] + [('/battery', BATTERY, i + 10, battery_state(1.0 + i, -5.0, -1.0)) for i in range(5)])
    result = _run(uav_power_cmd, 'replay', rejected, '--params', table1, '--csv',
                  tmp_path / 'r.csv')
    line = _one_line_error(result, rejected)
    assert 'battery.' in line, line


def _spiky_flight(path: Path, truth, fraction: float, seed: int = 3) -> None:
    """Write a synthetic flight whose current reads 900 A on ``fraction`` of the samples."""
    from uav_power_estimator.sources.bags.synthetic import synthetic_messages
    rng = np.random.default_rng(seed)
    messages = []
    for topic, msgtype, log_ns, message in synthetic_messages(
            build_power_model(truth), standard_segments(), noise_w=2.0, seed=seed):
        if msgtype == BATTERY and rng.random() < fraction:
            message.current = -900.0
        messages.append((topic, msgtype, log_ns, message))
    write_messages(path, messages, storage='mcap')


def test_fit_is_robust_to_current_spikes_and_refuses_what_they_ruin(uav_power_cmd, repo_root,
                                                                    tmp_path):
    truth_path = repo_root / 'config' / 'dji_matrice100.yaml'
    truth = load_config(truth_path)
    flight = tmp_path / 'spiky'
    _spiky_flight(flight, truth, 0.02)
    base = repo_root / 'config' / 'dji_matrice100_base.yaml'
    out = tmp_path / 'fitted.yaml'
    result = _run(uav_power_cmd, 'fit', flight, '--params', base, '--write', 'generic',
                  '--out', out)
    assert result.returncode == 0, result.stderr
    assert 'outliers left out' in result.stderr
    fitted = build_power_model(load_config(out))
    assert fitted.hover_power_w == pytest.approx(build_power_model(truth).hover_power_w,
                                                 rel=0.03)
    # Without the outlier rule and with plain least squares, the spikes drag the hover
    # power far from the data's own: the fit is refused, and nothing is written.
    refused = tmp_path / 'refused.yaml'
    result = _run(uav_power_cmd, 'fit', flight, '--params', base, '--write', 'generic',
                  '--out', refused, '--outlier-sd', '0', '--loss', 'linear')
    _one_line_error(result, 'hover')
    assert not refused.exists()


def test_a_fitted_file_with_an_impossible_hover_power_is_refused(repo_root, tmp_path):
    from uav_power_estimator.core.errors import ParameterError
    with pytest.raises(ParameterError, match='fitted hover power'):
        load_config(repo_root / 'config' / 'dji_matrice100.yaml', ['model.forward.c3=0.0'])
    with pytest.raises(ParameterError, match='fitted hover power'):
        load_config(repo_root / 'config' / 'dji_matrice100.yaml', ['model.forward.c3=1e4'])


SCRIPT = Path(sys.executable).parent / 'power_estimator'


@pytest.mark.parametrize('name, body, words', [
    ('typo', lambda text: text.replace('rotors: 4', 'rotrs: 4'), ['did you mean']),
    ('alias', lambda text: text + '    a: &a 1\n    b: *a\n', ['alias']),
    ('binary', None, ['not UTF-8']),
    ('missing', 'missing', ['cannot read']),
])
def test_the_node_reads_parameter_files_as_the_command_line_does(
        uav_power_cmd, table1, tmp_path, name, body, words):
    path = tmp_path / f'{name}.yaml'
    text = table1.read_text(encoding='utf-8')
    if body is None:
        path.write_bytes(b'\xff' + text.encode())
    elif callable(body):
        path.write_text(body(text), encoding='utf-8')
    node = subprocess.run([str(SCRIPT), '--ros-args', '--params-file', str(path)],
                          capture_output=True, text=True, timeout=60)
    cli = _run(uav_power_cmd, 'curve', '--params', path, '--regime', 'hover', '--csv',
               tmp_path / 'x.csv')
    for result in (node, cli):
        _one_line_error(result, path, *words)


def test_integers_for_floats_and_integral_floats_for_integers_load_in_node_and_cli(
        uav_power_cmd, table1, tmp_path, processes):
    import signal
    path = tmp_path / 'typed.yaml'
    text = table1.read_text(encoding='utf-8')
    text = text.replace('rotors: 4', 'rotors: 4.0').replace('mass_kg: 2.03943243', 'mass_kg: 2')
    assert 'rotors: 4.0' in text and 'mass_kg: 2\n' in text
    path.write_text(text, encoding='utf-8')
    cli = _run(uav_power_cmd, 'curve', '--params', path, '--regime', 'hover', '--csv',
               tmp_path / 'x.csv')
    assert cli.returncode == 0, cli.stderr
    node = processes.start_node([SCRIPT, '--ros-args', '--params-file', path])
    assert 'estimating with 4 rotors, 19.6 N' in processes.output(node)[1], \
        processes.report(node)
    node.send_signal(signal.SIGINT)
    assert node.wait(timeout=30) == 0, processes.report(node)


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
    assert 'Timeout (0:00:01)!' in err and '<lambda>' in err and '_run' in err, err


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


def test_wind_of_absurd_magnitude_is_rejected_not_fatal():
    from uav_power_estimator.core.config import config_from_mapping, read_parameter_file
    from uav_power_estimator.core.estimator import Estimator, WindSample
    values = read_parameter_file(Path(__file__).resolve().parents[2] / 'config'
                                 / 'paper_table1.yaml')
    estimator = Estimator(config_from_mapping(values))
    assert not estimator.add_wind(WindSample(1.0, 1e200, 1e200, 1e200, 1.0))
    assert estimator.rejected_counts() == {'wind.absurd_speed': 1}
    assert math.isfinite(1e200)


def test_play_skips_and_counts_a_message_it_cannot_decode(uav_power_cmd, tmp_path):
    from uav_power_estimator.sources.bags.reader import jazzy_typestore
    from uav_power_estimator.sources.bags.writer import open_bag_writer
    good = jazzy_typestore().serialize_cdr(twist_stamped(1.0, 1.0, 0.0, 0.0), TWIST)
    path = tmp_path / 'undecodable'
    with open_bag_writer(path, storage='mcap') as bag:
        bag.write_raw('/velocity', TWIST, 1_000_000_000, bytes(good))
        bag.write_raw('/velocity', TWIST, 1_100_000_000, b'\x00\x01\x00\x00\xff')
        bag.write_raw('/velocity', TWIST, 1_200_000_000, bytes(good))
    result = _run(uav_power_cmd, 'play', path, '--wait', '0', '--rate', '10')
    assert result.returncode == 0 and 'Traceback' not in result.stderr, result.stderr
    assert 'published 2 messages' in result.stdout and '1 undecodable' in result.stdout
