"""The accelerometer in logs: PX4 sensor_combined, ArduPilot IMU; the thrust's factor."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from pyulog import ULog
from support.shared_logs import shared_log

from uav_power_estimator.core.config import load_config, with_conventions
from uav_power_estimator.core.estimator import Estimator
from uav_power_estimator.jobs.bag_export import log_messages
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.bags.reader import find_topics, iter_samples, open_bag
from uav_power_estimator.sources.bags.writer import open_bag_writer
from uav_power_estimator.sources.logs import read_log
from uav_power_estimator.sources.logs.synthetic import DF_TYPES, write_dataflash_bin
from uav_power_estimator.sources.px4_samples import SAMPLE_CONVENTIONS

REPO = Path(__file__).resolve().parents[2]
PARAMS = REPO / 'config' / 'dji_matrice100.yaml'
G = 9.80665
#: The shipped file reads the thrust; this turns it off.
OFF = ['model.thrust_exponent=0']


def _rows(path, config, tmp_path, name):
    out = tmp_path / f'{name}.csv'
    replay_bag(path, config, out)
    with open(out, newline='', encoding='utf-8') as stream:
        return list(csv.DictReader(stream))


#: Real PX4 (FMU v3) log, shipped (MIT, Auterion/px4-ulog-rs).
SHIPPED_ULOG = REPO / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg'


@pytest.mark.parametrize('name', ['shipped', 'px4_f450_short.ulg',
                                  'px4_f330_optimus_log001.ulg'])
def test_a_real_ulog_gives_sensor_combined_as_it_is_logged(name):
    path = SHIPPED_ULOG if name == 'shipped' else shared_log(name)
    log = read_log(path)
    raw = next(d for d in ULog(str(path)).data_list
               if d.name == 'sensor_combined' and d.multi_id == 0)
    assert log.sources['imu'] == 'sensor_combined'
    assert len(log.imu) == raw.data['timestamp'].size
    for axis, field in enumerate('xyz'):
        np.testing.assert_allclose([getattr(s, field) for s in log.imu],
                                   raw.data[f'accelerometer_m_s2[{axis}]'], rtol=1e-6)
    if name == 'shipped':
        return  # 73 s of a 6S quad's shaking bench run: no flight to read g from
    # FRD with gravity: about 1 g in the median, z down-pointing negative.
    magnitude = np.median([math.sqrt(s.x ** 2 + s.y ** 2 + s.z ** 2) for s in log.imu])
    assert magnitude == pytest.approx(G, rel=0.05)
    assert np.median([s.z for s in log.imu]) < -0.8 * G


def test_a_real_ulog_replays_with_the_thrust_only_when_asked(tmp_path):
    path = shared_log('px4_f330_optimus_log001.ulg')
    plain = _rows(path, load_config(PARAMS, OFF), tmp_path, 'plain')
    thrust = _rows(path, load_config(PARAMS, ['model.thrust_exponent=1.0']), tmp_path,
                   'thrust')
    assert len(plain) == len(thrust)
    assert [r['predicted_power_w'] for r in plain] == [r['predicted_power_w'] for r in thrust]
    moved = [abs(float(a['adapted_power_w']) / float(b['adapted_power_w']) - 1.0)
             for a, b in zip(thrust, plain)
             if a['adapted_power_w'] not in ('', 'nan') and float(b['adapted_power_w']) > 0]
    assert moved and max(moved) > 1e-3
    # The import writes the accelerometer as a sensor_msgs/Imu the bag replay reads.
    bag = tmp_path / 'imported'
    with open_bag_writer(bag) as out:
        for message in log_messages(read_log(path)):
            out.write(*message)
    with open_bag(bag) as reader:
        topics = find_topics(reader, bag, with_imu=True)
        assert topics.imu.topic == '/mavros/imu/data'
        count = sum(kind == 'imu' for kind, _ in iter_samples(reader, topics, bag))
    assert count == len(read_log(path).imu)


def test_a_shaking_accelerometer_is_not_read_as_thrust(tmp_path):
    """The shipped PX4 log keeps one raw sample of a shaking frame at 9 Hz: 1.17 g, 0.6 g."""
    config = load_config(PARAMS, ['model.thrust_exponent=1.0'])
    plain = _rows(SHIPPED_ULOG, load_config(PARAMS, OFF), tmp_path, 'plain')
    thrust = _rows(SHIPPED_ULOG, config, tmp_path, 'thrust')
    assert [r['adapted_power_w'] for r in plain] == [r['adapted_power_w'] for r in thrust]
    estimator = Estimator(with_conventions(config, SAMPLE_CONVENTIONS))
    for kind, sample in read_log(SHIPPED_ULOG).stream(('velocity', 'battery', 'imu')):
        getattr(estimator, f'add_{kind}')(sample)
    values = estimator.status(0.0).values
    assert values['thrust'] == 'noisy', values
    assert float(values['thrust_spread_g']) > 0.3


def _copter(tmp_path: Path, *, g: float) -> Path:
    """Write a synthetic ArduCopter log hovering; IMU instance 0 reads g, instance 1 not."""
    types = list(DF_TYPES) + [('IMU', 71, 'QBfff', ['TimeUS', 'I', 'AccX', 'AccY', 'AccZ'])]
    rows = [('MSG', [0, 'ArduCopter V4.5.7 (2a3dc4b7)']), ('PARM', [0, 'BATT_CAPACITY', 5200.0]),
            ('EV', [500, 10]), ('EV', [1000, 28])]
    for i in range(300):
        t = 1_000 + i * 100_000
        rows.append(('XKF1', [t, 0, 0.0, 0.0, 90.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -30.0]))
        rows.append(('IMU', [t + 1, 0, 0.0, 0.0, -g * G]))
        rows.append(('IMU', [t + 2, 1, 0.0, 0.0, 0.0]))  # instance 1: not read
        rows.append(('BAT', [t + 3, 0, 22.2, 20.0, i * 0.5, 90]))
    return write_dataflash_bin(tmp_path / f'copter_{g:g}.bin', types, rows)


def test_ardupilot_imu_instance_zero_scales_the_adapted_power(tmp_path):
    log = read_log(_copter(tmp_path, g=1.05))
    assert log.sources['imu'] == 'IMU' and len(log.imu) == 300
    assert [(s.x, s.y) for s in log.imu] == [(0.0, 0.0)] * 300
    assert [s.z for s in log.imu] == pytest.approx([-1.05 * G] * 300)
    config = load_config(PARAMS, ['model.thrust_exponent=1.0', 'learning.enabled=false'])
    pulled = _rows(log.path, config, tmp_path, 'pulled')
    level = _rows(_copter(tmp_path, g=1.0), config, tmp_path, 'level')
    ratio = [float(a['adapted_power_w']) / float(b['adapted_power_w'])
             for a, b in zip(pulled[-50:], level[-50:])]
    assert ratio == pytest.approx([1.05] * 50, rel=1e-5)
