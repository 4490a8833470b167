"""
Hostile outputs: no output over an input, half-written, or lost to a special file.

Each test is named after the behaviour it holds. Special files are made in ``tmp_path``
only (FIFOs, and a character device of our own when the machine allows mknod), never the
machine's own device nodes.
"""

import os
from pathlib import Path
import shutil
import stat
import subprocess
import threading

import pytest
from support.hostile import BATTERY, digest, one_line_error, run, SCRIPT, TWIST

from uav_power_estimator.sources.bags.reader import open_bag
from uav_power_estimator.sources.bags.writer import battery_state, twist_stamped, write_messages


pytestmark = pytest.mark.slow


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
    result = run(uav_power_cmd, 'replay', source, '--params', table1, '--csv',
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
        'fleet report inside the input bag': (
            ['fleet', bag, '--params', table1, '--out', bag / 'report'], ['--out', 'FLIGHT']),
        'fleet report inside the folder of inputs': (
            ['fleet', bag.parent, '--params', table1, '--out', bag.parent / 'x' / 'report'],
            ['--out', 'FLIGHT']),
    }


def test_an_output_that_resolves_to_an_input_or_another_output_is_refused(
        uav_power_cmd, bag, table1, tmp_path):
    before = {path: digest(path) for path in (bag, table1)}
    for name, (args, words) in _cases(bag, table1, tmp_path).items():
        result = run(uav_power_cmd, *args)
        line = one_line_error(result, *words)
        assert 'overwrite' in line or 'same output' in line, (name, line)
    assert {path: digest(path) for path in before} == before
    assert not (tmp_path / 'f.yaml').exists() and not (tmp_path / 'x').exists()
    assert not (bag / 'report').exists() and not (bag.parent / 'x').exists()


def test_a_symlink_output_writes_its_target_and_stays_a_link(uav_power_cmd, table1, tmp_path):
    target = tmp_path / 'real.csv'
    target.write_text('old\n')
    link = tmp_path / 'link.csv'
    link.symlink_to(target)
    result = run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'hover', '--csv',
                 link)
    assert result.returncode == 0, result.stderr
    assert link.is_symlink() and target.read_text().startswith('rotors,')


def test_a_fifo_output_is_written_into_not_replaced(uav_power_cmd, table1, tmp_path):
    fifo = tmp_path / 'pipe'
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_text()), daemon=True)
    reader.start()
    result = run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'hover', '--csv',
                 fifo, timeout=60)
    reader.join(30)
    assert result.returncode == 0, result.stderr
    assert stat.S_ISFIFO(fifo.stat().st_mode)
    assert received and received[0].startswith('rotors,')


def test_dash_writes_the_csv_to_standard_output(uav_power_cmd, table1, bag):
    result = run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'hover', '--csv',
                 '-')
    assert result.returncode == 0 and result.stdout.startswith('rotors,'), result.stderr
    assert 'wrote' in result.stderr
    result = run(uav_power_cmd, 'replay', bag, '--params', table1, '--csv', '-')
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
    result = run(uav_power_cmd, 'curve', '--params', table1, '--regime', 'forward',
                 '--speeds', '0:5:1', '--csv', csv_path, '--plot', device)
    one_line_error(result, '--plot')
    assert not csv_path.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ['full']


def test_a_fit_whose_plots_fail_leaves_neither_file_nor_report(uav_power_cmd, bag, table1,
                                                               tmp_path):
    # The parameter file and the report are staged when the plots folder fails.
    blocker = tmp_path / 'file'
    blocker.write_text('not a folder')
    out, report = tmp_path / 'fitted.yaml', tmp_path / 'report.json'
    result = run(uav_power_cmd, 'fit', bag, '--params', table1, '--out', out, '--report',
                 report, '--plots', blocker / 'plots')
    one_line_error(result, '--plots')
    assert not out.exists() and not report.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ['file']


def test_the_learned_file_never_replaces_an_input_or_another_output(
        uav_power_cmd, repo_root, tmp_path):
    ulog = tmp_path / 'flight.ulg'
    shutil.copy(repo_root / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg', ulog)
    bag = tmp_path / 'bag'
    shutil.copytree(repo_root / 'data' / 'sample' / 'flight_110', bag)
    params = tmp_path / 'p.yaml'
    shutil.copy(repo_root / 'config' / 'dji_matrice100.yaml', params)
    link = tmp_path / 'link.yaml'
    link.symlink_to(params)
    csv = tmp_path / 'r.csv'
    cases = {'the flight log': (ulog, ulog, 'overwrite the input FLIGHT'),
             'the parameter file': (bag, params, 'overwrite the input --params'),
             'a symlink to it': (bag, link, 'overwrite the input --params'),
             'a file inside the bag': (bag, next(bag.glob('*.mcap')), 'input FLIGHT'),
             'the csv': (bag, csv, 'same output'),
             'a folder': (bag, tmp_path, 'is a folder'),
             'a missing folder': (bag, tmp_path / 'no' / 'l.yaml', 'folder does not exist')}
    before = {path: digest(path) for path in (ulog, bag, params)}
    for name, (flight, learned, words) in cases.items():
        result = run(uav_power_cmd, 'replay', flight, '--params', params, '--csv', csv,
                     '--param', f'learning.output_file={learned}')
        one_line_error(result, 'learning.output_file', words)
        assert not csv.exists(), name
    assert {path: digest(path) for path in before} == before
    assert link.is_symlink()
    learned = tmp_path / 'learned.yaml'
    result = run(uav_power_cmd, 'replay', bag, '--params', link, '--csv', csv,
                 '--param', f'learning.output_file={learned}')
    assert result.returncode == 0, result.stderr
    assert learned.is_file() and csv.is_file() and digest(params) == before[params]


def test_the_node_refuses_a_learned_file_over_its_parameter_file(table1, tmp_path):
    params = tmp_path / 'p.yaml'
    shutil.copy(table1, params)
    before = digest(params)
    for learned in (params, tmp_path):
        node = subprocess.run([str(SCRIPT), '--ros-args', '--params-file', str(params), '-p',
                               f'learning.output_file:={learned}'],
                              capture_output=True, text=True, timeout=60)
        one_line_error(node, 'learning.output_file')
    assert digest(params) == before


def test_replay_bag_out_of_a_flight_whose_last_message_leaps_3e9_s_is_one_line(
        uav_power_cmd, table1, tmp_path):
    messages = []
    for i in range(40):
        stamp = 1_700_000_000.0 + i * 0.1
        log_ns = int((stamp + (3.0e9 if i == 39 else 0.0)) * 1e9)
        messages.append(('/velocity', TWIST, log_ns, twist_stamped(stamp, 3.0, 0.0, 0.0)))
        messages.append(('/battery', BATTERY, log_ns + 1000,
                         battery_state(stamp, 22.0, -10.0, percentage=0.8)))
    bag = tmp_path / 'leap'
    write_messages(bag, messages, storage='mcap')
    # The outputs are stamped with the log time: 4.7e9 s does not fit a ROS time.
    out, csv = tmp_path / 'out', tmp_path / 'r.csv'
    result = run(uav_power_cmd, 'replay', bag, '--params', table1, '--csv', csv,
                 '--bag-out', out)
    one_line_error(result, 'does not fit a ROS time')
    assert not out.exists() and not csv.exists()


@pytest.mark.parametrize('case, words', [
    ('nan_voltage', 'no battery message gave a row'),
    ('zero_stamps', 'no velocity message was accepted'),
])
def test_a_flight_that_gives_no_usable_row_leaves_no_output(uav_power_cmd, table1,
                                                            tmp_path, case, words):
    # Every voltage NaN, or every velocity stamped 0: exit 2 in one line, and neither the
    # CSV, nor the output bag, nor the learned file is left behind.
    messages = []
    for i in range(50):
        t = 1.0 + 0.1 * i
        stamp = 0.0 if case == 'zero_stamps' else t
        messages.append(('/mavros/local_position/velocity_local', TWIST, int(t * 1e9),
                         twist_stamped(stamp, 1.0, 0.0, 0.0)))
        messages.append(('/mavros/battery', BATTERY, int(t * 1e9) + 1, battery_state(
            t, float('nan') if case == 'nan_voltage' else 22.0, -10.0)))
    bag = tmp_path / case
    write_messages(bag, messages)
    csv, out, learned = tmp_path / 'r.csv', tmp_path / 'out', tmp_path / 'learned.yaml'
    result = run(uav_power_cmd, 'replay', bag, '--params', table1, '--csv', csv,
                 '--bag-out', out, '--param', f'learning.output_file={learned}')
    one_line_error(result, str(bag), words)
    assert not csv.exists() and not out.exists() and not learned.exists()


@pytest.mark.parametrize('extra, words', [
    (('--flown', 'missing_flight'), 'no such bag'),
    (('--plot', 'out.xyz'), 'name it .png'),
])
def test_a_plan_that_fails_leaves_no_output(uav_power_cmd, repo_root, tmp_path, extra,
                                            words):
    json_out, csv_out = tmp_path / 'p.json', tmp_path / 'p.csv'
    option, name = extra
    result = run(uav_power_cmd, 'plan', repo_root / 'data' / 'sample' / 'flight_020.plan',
                 '--params', repo_root / 'config' / 'dji_matrice100.yaml', '--json', json_out,
                 '--csv', csv_out, option, tmp_path / name)
    one_line_error(result, words)
    assert sorted(p.name for p in tmp_path.iterdir()) == []


@pytest.mark.parametrize('output', ['--csv', '--bag-out'])
def test_a_full_disk_is_one_line_naming_the_output(uav_power_cmd, repo_root, tmp_path,
                                                   output):
    # A file-size limit stands in for a full disk: the write fails with EFBIG.
    import resource

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (64 * 1024, 64 * 1024))
    csv, bag_out = tmp_path / 'r.csv', tmp_path / 'out'
    args = ['replay', repo_root / 'data' / 'sample' / 'flight_020', '--params',
            repo_root / 'config' / 'dji_matrice100.yaml', '--csv',
            csv if output == '--csv' else '-']  # the CSV to standard output: no limit
    if output == '--bag-out':
        args += ['--bag-out', bag_out]
    result = run(uav_power_cmd, *args, preexec_fn=limit)
    one_line_error(result, str(csv if output == '--csv' else bag_out), 'cannot write',
                   'File too large')
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_reader_of_standard_output_that_goes_ends_the_command_quietly(
        uav_power_cmd, table1):
    # `uav-power curve --csv - | head -1`: no error line, and the shell's SIGPIPE status.
    process = subprocess.Popen(
        [*map(str, uav_power_cmd), 'curve', '--params', str(table1), '--regime', 'forward',
         '--speeds', '0:20:0.001', '--csv', '-'], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True)
    assert process.stdout.readline().startswith('rotors,')
    process.stdout.close()
    stderr = process.stderr.read()
    assert process.wait(timeout=60) == 128 + 13 and stderr == '', stderr


@pytest.mark.parametrize('command', ['replay', 'import'])
def test_a_log_time_beyond_a_ros_time_is_one_line_naming_the_log(
        uav_power_cmd, table1, tmp_path, command):
    # A text DataFlash log whose battery line says TimeUS 2^64: one line naming the log
    # and the sample, and no output bag (nor CSV) is left behind.
    from uav_power_estimator.core.config import build_power_model, load_config
    from uav_power_estimator.sources.bags.synthetic import Segment
    from uav_power_estimator.sources.logs.synthetic import (
        dataflash_flight, DF_TYPES, write_dataflash_text)
    rows = dataflash_flight(build_power_model(load_config(table1)),
                            [Segment(2.0, ground=True), Segment(3.0, horizontal_mps=4.0)])
    at = next(i for i, (name, _values) in enumerate(rows) if name == 'BAT')
    rows[at] = ('BAT', [2 ** 64, *rows[at][1][1:]])
    log = write_dataflash_text(tmp_path / 'far.log', DF_TYPES, rows)
    csv, out = tmp_path / 'r.csv', tmp_path / 'out'
    args = (['replay', log, '--params', table1, '--csv', csv, '--bag-out', out]
            if command == 'replay' else ['import', log, '--out', out])
    one_line_error(run(uav_power_cmd, *args), str(log), 'the battery sample at log time',
                   'does not fit a ROS time')
    assert not csv.exists() and not out.exists()
