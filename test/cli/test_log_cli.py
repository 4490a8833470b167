"""uav-power replay, fit and import on flight logs, as a user runs them."""

import math
from pathlib import Path
import subprocess

import numpy as np
import pytest

from uav_power_estimator.core.config import build_power_model, load_config, read_parameter_file
from uav_power_estimator.sources.bags.synthetic import standard_segments, synthetic_messages
from uav_power_estimator.sources.logs.synthetic import write_dataflash_bin, write_ulog

REPO = Path(__file__).resolve().parents[2]
SHIPPED_ULOG = REPO / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg'
TABLE1 = REPO / 'config' / 'paper_table1.yaml'
OVERRIDE = 'model.vertical_variant=continuous'

DF_TYPES = [
    ('BAT', 65, 'QBfff', ['TimeUS', 'Inst', 'Volt', 'Curr', 'CurrTot']),
    ('XKF1', 66, 'QBffffff', ['TimeUS', 'C', 'VN', 'VE', 'VD', 'PN', 'PE', 'PD']),
    ('MSG', 68, 'QZ', ['TimeUS', 'Message']),
]


def _run(cmd, *args):
    return subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope='module')
def dataflash_flight(tmp_path_factory):
    """Return the synthetic flight of the bag tests, logged as ArduCopter would log it."""
    truth = load_config(TABLE1, [OVERRIDE])
    rows = [('MSG', [0, 'ArduCopter V4.5.7'])]
    start = 1_700_000_000.0
    for _topic, msgtype, _ns, msg in synthetic_messages(build_power_model(truth),
                                                        standard_segments(seconds=20.0),
                                                        start_s=start, seed=3):
        stamp = int(round((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9 - start)
                          * 1e6)) + 1_000_000
        if msgtype.endswith('TwistStamped'):
            v = msg.twist.linear
            ekf = [stamp, 0, v.y, v.x, -v.z, 0.0, 0.0, 0.0]  # NED
            rows.append(('XKF1', ekf))
        elif msgtype.endswith('PoseStamped'):  # the same instant's position
            p = msg.pose.position
            ekf[5:8] = [p.y, p.x, -p.z]
        elif msgtype.endswith('BatteryState'):
            rows.append(('BAT', [stamp, 0, msg.voltage, -msg.current, 0.0]))
    path = tmp_path_factory.mktemp('df') / 'copter.bin'
    return write_dataflash_bin(path, DF_TYPES, rows), truth


def test_fit_a_dataflash_log_recovers_the_model(dataflash_flight, uav_power_cmd, tmp_path):
    log, truth = dataflash_flight
    out = tmp_path / 'fitted.yaml'
    done = _run(uav_power_cmd, 'fit', log, '--params', TABLE1, '--param', OVERRIDE,
                '--write', 'generic', '--out', out, '--min-height', 5)
    assert done.returncode == 0, done.stderr
    fitted = load_config(out)
    # The fitted model predicts the truth's power within 3 % over the flown envelope.
    model, reference = build_power_model(fitted), build_power_model(truth)
    for h, v in ((0, 0), (6, 0), (12, 0), (0, 2), (0, -1.5)):
        assert model.power(h, v)[0] == pytest.approx(reference.power(h, v)[0], rel=0.03)


def test_replay_a_log_equals_replay_of_its_imported_bag(uav_power_cmd, tmp_path):
    params = REPO / 'config' / 'dji_matrice100.yaml'
    bag = tmp_path / 'imported'
    done = _run(uav_power_cmd, 'import', SHIPPED_ULOG, '--out', bag)
    assert done.returncode == 0, done.stderr
    assert 'velocity from vehicle_local_position' in done.stdout
    direct, via_bag = tmp_path / 'direct.csv', tmp_path / 'bag.csv'
    for source, csv in ((SHIPPED_ULOG, direct), (bag, via_bag)):
        done = _run(uav_power_cmd, 'replay', source, '--params', params, '--csv', csv)
        assert done.returncode == 0, done.stderr
    a = np.genfromtxt(direct, delimiter=',', names=True)
    b = np.genfromtxt(via_bag, delimiter=',', names=True)
    assert a.dtype.names == b.dtype.names and len(a) == len(b) == 73
    for name in a.dtype.names:
        assert np.allclose(a[name], b[name], rtol=1e-6, atol=1e-6, equal_nan=True), name
    # The input is never modified.
    again = _run(uav_power_cmd, 'import', SHIPPED_ULOG, '--out', bag)
    assert again.returncode == 2 and 'already exists' in again.stderr


def test_bad_logs_exit_2_in_one_line_and_write_nothing(uav_power_cmd, tmp_path):
    params = REPO / 'config' / 'dji_matrice100.yaml'
    truncated = tmp_path / 'cut.ulg'
    truncated.write_bytes(SHIPPED_ULOG.read_bytes()[:3000])
    empty_df = write_dataflash_bin(tmp_path / 'empty.bin', DF_TYPES, [('MSG', [0, 'x'])])
    for log in (truncated, empty_df):
        for command in (['replay', log, '--params', params, '--csv', tmp_path / 'o.csv'],
                        ['fit', log, '--params', params, '--out', tmp_path / 'o.yaml'],
                        ['import', log, '--out', tmp_path / 'o_bag']):
            done = _run(uav_power_cmd, *command)
            assert done.returncode == 2, (command, done.stdout, done.stderr)
            lines = done.stderr.strip().splitlines()
            assert len(lines) == 1 and str(log) in lines[0] and 'Traceback' not in done.stderr
            assert not any(tmp_path.glob('o*')), command
    assert 'no battery and no velocity data' in done.stderr or 'no ' in done.stderr


def test_replay_of_a_log_without_current_says_so(uav_power_cmd, tmp_path):
    battery = [('uint64_t', 'timestamp'), ('float', 'voltage_v'), ('float', 'current_a'),
               ('float', 'remaining'), ('float', 'discharged_mah')]
    local = [('uint64_t', 'timestamp'), ('float', 'vx'), ('float', 'vy'), ('float', 'vz'),
             ('bool', 'v_xy_valid'), ('bool', 'v_z_valid')]
    log = write_ulog(tmp_path / 'nocurrent.ulg', [
        ('battery_status', battery, [
            {'timestamp': 1_000_000 * (i + 1), 'voltage_v': 16.0, 'current_a': -1.0,
             'remaining': 0.8, 'discharged_mah': -1.0} for i in range(20)]),
        ('vehicle_local_position', local, [
            {'timestamp': 1_000_000 + 100_000 * i, 'vx': 2.0, 'vy': 0.0, 'vz': 0.0,
             'v_xy_valid': True, 'v_z_valid': True} for i in range(200)])])
    params = REPO / 'config' / 'dji_matrice100.yaml'
    done = _run(uav_power_cmd, 'replay', log, '--params', params, '--param',
                'battery.energy_wh=100', '--csv', tmp_path / 'o.csv')
    assert done.returncode == 0, done.stderr
    assert 'current_a is -1 (unknown) throughout' in done.stderr
    rows = np.genfromtxt(tmp_path / 'o.csv', delimiter=',', names=True)
    assert np.all(np.isnan(rows['measured_power_w']))
    # The endurance still stands on the state of charge and the model.
    assert np.all(np.isfinite(rows['time_remaining_s'][5:]))
    fit = _run(uav_power_cmd, 'fit', log, '--params', params, '--out', tmp_path / 'f.yaml')
    assert fit.returncode == 2 and 'unknown' in fit.stderr
    assert math.isfinite(float(read_parameter_file(params)['airframe.mass_kg']))
