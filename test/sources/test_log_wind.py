"""The flight controller's wind estimate in logs: PX4 wind/wind_estimate, ArduPilot XKF2/NKF2."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from pyulog import ULog
from support.shared_logs import shared_log

from uav_power_estimator.core.config import load_config
from uav_power_estimator.jobs.bag_export import log_messages
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.logs import read_log
from uav_power_estimator.sources.logs.dataflash import _fill, _indexed_tables
from uav_power_estimator.sources.logs.flight_log import FlightLog
from uav_power_estimator.sources.logs.synthetic import DF_TYPES, write_dataflash_bin

REPO = Path(__file__).resolve().parents[2]
#: Real PX4 (FMU v3) log with a wind_estimate topic (MIT, Auterion/px4-ulog-rs).
SHIPPED_ULOG = REPO / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg'
WIND_EAST, WIND_NORTH = 3.0, -1.0


PARAMS = REPO / 'config' / 'dji_matrice100.yaml'


@pytest.fixture(scope='module')
def m100():
    return load_config(PARAMS)


@pytest.fixture(scope='module')
def m100_wind():
    return load_config(PARAMS, ['use_wind=true'])


def _replay_rows(path, config, tmp_path, name):
    out = tmp_path / f'{name}.csv'
    replay_bag(path, config, out)
    with open(out, newline='', encoding='utf-8') as stream:
        return list(csv.DictReader(stream))


def test_a_real_ulog_gives_its_wind_estimate_in_enu():
    log = read_log(SHIPPED_ULOG)
    raw = next(d for d in ULog(str(SHIPPED_ULOG)).data_list if d.name == 'wind_estimate')
    assert log.sources['wind'] == 'wind_estimate' and len(log.wind) == raw.data['timestamp'].size
    np.testing.assert_allclose([s.x for s in log.wind], raw.data['windspeed_east'], rtol=1e-6)
    np.testing.assert_allclose([s.y for s in log.wind], raw.data['windspeed_north'],
                               rtol=1e-6)
    np.testing.assert_allclose([s.stamp_s for s in log.wind], raw.data['timestamp'] * 1e-6)
    assert all(s.z == 0.0 for s in log.wind)


def test_use_wind_makes_a_real_ulog_replay_air_relative(m100, m100_wind, tmp_path):
    # The log's wind is 0.7 to 1.9 m/s: with use_wind the model sees the speed through the
    # air, and the predicted power moves; without it, nothing of the wind is read.
    ground = _replay_rows(SHIPPED_ULOG, m100, tmp_path, 'ground')
    air = _replay_rows(SHIPPED_ULOG, m100_wind, tmp_path, 'air')
    assert len(ground) == len(air)
    moved = [abs(float(a['predicted_power_w']) - float(g['predicted_power_w']))
             for a, g in zip(air, ground) if a['predicted_power_w'] and g['predicted_power_w']]
    assert max(moved) > 1.0
    # The horizontal speed column stays the ground speed the vehicle flew.
    assert [g['horizontal_speed_mps'] for g in ground] == \
        [a['horizontal_speed_mps'] for a in air]


def test_a_log_import_carries_the_wind_to_the_bag_topic():
    log = read_log(SHIPPED_ULOG)
    topics = {topic for topic, _type, _ns, _message in log_messages(log)}
    assert '/wind' in topics


def test_a_real_dataflash_log_gives_its_ekf2_wind():
    # ArduPlane 3.8.2's log (LGPL-3.0, ArduPilot/pymavlink tests/test.BIN): NKF2's VWN and
    # VWE. read_log refuses a fixed-wing, so its tables are filled directly.
    from pymavlink import DFReader
    path = shared_log('arduplane_short.BIN')
    reader = DFReader.DFReader_binary(str(path))
    tables = _indexed_tables(reader)
    reader.close()
    log = FlightLog(path, 'dataflash-binary')
    _fill(log, tables)
    assert log.sources['wind'] == 'NKF2'
    assert len(log.wind) == len(tables['NKF2']['stamp']) > 0
    assert all(math.isfinite(s.x) and math.isfinite(s.y) for s in log.wind)


def _copter_with_wind(tmp_path: Path, *, wind: bool) -> Path:
    """Write a synthetic ArduCopter log flying east at 8 m/s, XKF2 saying a steady wind."""
    types = list(DF_TYPES) + [('XKF2', 70, 'QBff', ['TimeUS', 'C', 'VWN', 'VWE'])]
    rows = [('MSG', [0, 'ArduCopter V4.5.7 (2a3dc4b7)']), ('PARM', [0, 'BATT_CAPACITY', 5200.0]),
            ('EV', [500, 10]), ('EV', [1000, 28])]
    for i in range(600):
        t = 1_000 + i * 100_000
        rows.append(('XKF1', [t, 0, 0.0, 0.0, 90.0, 0.0, 8.0, 0.0, 0.0, 0.0, 0.8 * i, -30.0]))
        rows.append(('BAT', [t + 1, 0, 22.2, 20.0, i * 0.5, 90]))
        if wind:
            rows.append(('XKF2', [t + 2, 0, WIND_NORTH, WIND_EAST]))
            rows.append(('XKF2', [t + 3, 1, 50.0, 50.0]))  # core 1: not read
    path = tmp_path / ('wind.bin' if wind else 'calm.bin')
    return write_dataflash_bin(path, types, rows)


def test_ekf3_wind_is_read_from_core_zero_and_subtracted(m100_wind, tmp_path):
    log = read_log(_copter_with_wind(tmp_path, wind=True))
    assert log.sources['wind'] == 'XKF2' and len(log.wind) == 600
    assert {(s.x, s.y) for s in log.wind} == {(WIND_EAST, WIND_NORTH)}
    config = m100_wind
    rows = _replay_rows(log.path, config, tmp_path, 'wind')
    calm = _replay_rows(_copter_with_wind(tmp_path, wind=False), config, tmp_path, 'calm')
    # Flying east at 8 m/s (XKF1 VE) in a wind to the east at 3 m/s and to the south at
    # 1 m/s: the model sees hypot(5, 1) m/s through the air.
    from uav_power_estimator.core.config import build_power_model
    model = build_power_model(config)
    air = float(model.power(math.hypot(8.0 - WIND_EAST, 0.0 - WIND_NORTH), 0.0)[0])
    still = float(model.power(8.0, 0.0)[0])
    late = [float(r['predicted_power_w']) for r in rows[-100:]]
    assert np.median(late) == pytest.approx(air, rel=0.02)
    assert np.median([float(r['predicted_power_w']) for r in calm[-100:]]) == \
        pytest.approx(still, rel=0.02)


def test_a_bag_s_wind_is_a_topic_named_like_one(tmp_path):
    # The CMU bags carry /cmu/airspeed, a Vector3Stamped in the body frame: never a wind.
    # The wind a log's import writes (/wind) is found by type and name.
    from uav_power_estimator.sources.bags.reader import find_topics, open_bag
    from uav_power_estimator.sources.bags.writer import open_bag_writer
    sample = REPO / 'data' / 'sample' / 'flight_020'
    with open_bag(sample) as reader:
        assert '/cmu/airspeed' in {c.topic for c in reader.connections}
        assert find_topics(reader, sample).wind is None
    bag = tmp_path / 'imported'
    with open_bag_writer(bag) as out:
        for message in log_messages(read_log(SHIPPED_ULOG)):
            out.write(*message)
    with open_bag(bag) as reader:
        assert find_topics(reader, bag).wind.topic == '/wind'
