"""Flight logs: real PX4 ULogs and ArduPilot DataFlash logs, and synthetic ones for edge cases."""

import math
from pathlib import Path

import numpy as np
import pytest
from support.shared_logs import shared_log

from uav_power_estimator.core.config import load_config
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.flights import read_flight
from uav_power_estimator.sources.logs import log_format, LogError, read_log
from uav_power_estimator.sources.logs.dataflash import (
    _indexed_tables, _indexed_text_tables, _looped_tables, FORMAT_KEY, OFFSET_KEY)
from uav_power_estimator.sources.logs.synthetic import (
    DF_TYPES, write_dataflash_bin, write_dataflash_text, write_ulog)

REPO = Path(__file__).resolve().parents[2]
SHIPPED_ULOG = REPO / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg'


def reads_or_fails_in_one_line(path: Path) -> None:
    """Read a log: it gives samples, or a LogError of one line naming the file."""
    try:
        log = read_log(path)
    except LogError as error:
        assert '\n' not in str(error) and str(path) in str(error), str(error)
    else:
        assert log.battery and log.velocity


@pytest.fixture(scope='module')
def m100():
    return load_config(REPO / 'config' / 'dji_matrice100.yaml')


# --- synthetic logs ----------------------------------------------------------------------

LOCAL = [('uint64_t', 'timestamp'), ('bool', 'xy_valid'), ('bool', 'z_valid'),
         ('bool', 'v_xy_valid'), ('bool', 'v_z_valid'), ('float', 'x'), ('float', 'y'),
         ('float', 'z'), ('float', 'vx'), ('float', 'vy'), ('float', 'vz')]
BATTERY = [('uint64_t', 'timestamp'), ('bool', 'connected'), ('float', 'voltage_v'),
           ('float', 'current_a'), ('float', 'discharged_mah'), ('float', 'remaining'),
           ('float', 'time_remaining_s'), ('uint16_t', 'capacity')]
LAND = [('uint64_t', 'timestamp'), ('bool', 'landed')]


def fields(**values):
    """Return one logged row: field values by name."""
    return values


def px4_flight(path: Path, *, seconds: int = 120, current_a: float = 20.0,
               with_battery: bool = True, valid: bool = True) -> Path:
    """
    Write a PX4 flight: on the ground 5 s, then north at 5 m/s and 10 m up, then landed.

    Velocity at 50 Hz, battery at 1 Hz (16 V), land detector at each change.
    """
    start = 1_000_000
    local = [fields(timestamp=start + i * 20_000, xy_valid=True, z_valid=True,
                    v_xy_valid=valid, v_z_valid=valid, x=5.0 * max(0, i - 250) * 0.02,
                    y=0.0, z=-10.0 if 250 <= i < seconds * 50 - 250 else 0.0,
                    vx=5.0 if 250 <= i < seconds * 50 - 250 else 0.0, vy=0.0, vz=0.0)
             for i in range(seconds * 50)]
    battery = [fields(timestamp=start + i * 1_000_000, connected=True, voltage_v=16.0,
                      current_a=current_a if 5 <= i < seconds - 5 else 1.0,
                      discharged_mah=10.0 * i, remaining=1.0 - 0.005 * i,
                      time_remaining_s=900.0 - i, capacity=5000)
               for i in range(seconds)]
    land = [fields(timestamp=start, landed=True),
            fields(timestamp=start + 5_000_000, landed=False),
            fields(timestamp=start + (seconds - 5) * 1_000_000, landed=True)]
    topics = [('vehicle_local_position', LOCAL, local), ('vehicle_land_detected', LAND, land)]
    if with_battery:
        topics.append(('battery_status', BATTERY, battery))
    return write_ulog(path, topics)


def test_format_is_told_by_content_not_extension(tmp_path):
    ulog = px4_flight(tmp_path / 'flight.bin')  # a ULog with a misleading name
    assert log_format(ulog) == 'ulog'
    assert read_log(ulog).format == 'ulog'
    other = tmp_path / 'notes.ulg'
    other.write_text('hello\n')
    with pytest.raises(LogError, match='neither a ULog nor a DataFlash'):
        read_log(other)
    with pytest.raises(LogError, match='no such log'):
        read_log(tmp_path / 'missing.ulg')


def test_ulog_conventions_ned_to_enu_and_ros_current_sign(tmp_path):
    log = read_log(px4_flight(tmp_path / 'f.ulg'))
    cruise = [s for s in log.velocity if s.y > 1.0]
    assert cruise and all(abs(s.y - 5.0) < 1e-6 and s.x == 0.0 for s in cruise)  # north
    assert max(s.z for s in log.pose) == pytest.approx(10.0)  # NED z = -10 is 10 m up
    flying = log.battery[10]
    assert flying.current_a == pytest.approx(-20.0)  # PX4 +20 A discharging, ROS sign
    assert flying.capacity_ah == pytest.approx(5.0)
    assert flying.charge_ah == pytest.approx(5.0 - 0.1)  # 5000 - 100 mAh discharged
    assert flying.reported_time_remaining_s == pytest.approx(890.0)
    assert flying.received_s == flying.stamp_s
    # The land detector: in the air from 6 s to 116 s.
    air = log.in_the_air(np.array([2.0, 10.0, 118.0]))
    assert air.tolist() == [False, True, False]


def test_ulog_unknown_current_is_never_minus_one_amp(tmp_path, m100):
    path = px4_flight(tmp_path / 'f.ulg', current_a=-1.0)
    # The ground samples are 1 A: make every sample unknown.
    path = write_ulog(tmp_path / 'unknown.ulg', [
        ('battery_status', BATTERY, [fields(timestamp=1_000_000 + i * 1_000_000, connected=True,
                                            voltage_v=16.0, current_a=-1.0,
                                            discharged_mah=-1.0, remaining=-1.0,
                                            time_remaining_s=math.nan, capacity=0)
                                     for i in range(60)]),
        ('vehicle_local_position', LOCAL, [fields(
            timestamp=1_000_000 + i * 20_000, xy_valid=True, z_valid=True, v_xy_valid=True,
            v_z_valid=True, x=0.0, y=0.0, z=-5.0, vx=1.0, vy=0.0, vz=0.0)
            for i in range(3000)])])
    log = read_log(path)
    assert all(math.isnan(s.current_a) for s in log.battery)
    assert all(math.isnan(s.percentage) and math.isnan(s.charge_ah) for s in log.battery)
    assert any('unknown' in note for note in log.notes)
    with pytest.raises(LogError, match='unknown'):
        read_flight(path, m100)
    summary = replay_bag(path, m100, tmp_path / 'out.csv')
    assert any('unknown' in note for note in summary.notes)
    rows = (tmp_path / 'out.csv').read_text().splitlines()[1:]
    assert len(rows) == 60 and all(row.split(',')[3] == '' for row in rows)


def test_ulog_invalid_velocity_is_rejected_not_read_as_zero(tmp_path, m100):
    path = px4_flight(tmp_path / 'f.ulg', valid=False, seconds=30)
    summary = replay_bag(path, m100, tmp_path / 'out.csv')
    assert summary.rejected == {'velocity.non_finite': 1500}


def test_ulog_without_battery_is_refused_in_one_line(tmp_path):
    path = px4_flight(tmp_path / 'f.ulg', with_battery=False, seconds=10)
    with pytest.raises(LogError) as caught:
        read_log(path)
    message = str(caught.value)
    assert 'no battery data' in message and 'vehicle_local_position' in message
    assert '\n' not in message


def test_ulog_fit_leaves_out_the_ground_by_the_land_detector(tmp_path, m100):
    flight = read_flight(px4_flight(tmp_path / 'f.ulg'), m100)
    stamps = flight.samples.stamp_s
    # Battery every second from 1 s; in the air from 6 s until 116 s.
    assert stamps.min() >= 6.0 and stamps.max() < 116.0
    assert np.allclose(flight.samples.measured_power_w, 16.0 * 20.0)
    assert np.allclose(flight.samples.horizontal_speed_mps[2:-2], 5.0)


@pytest.mark.parametrize('cut', [100, 1000, 5000, 20000, 60000, 150000])
def test_truncated_ulog_reads_what_is_there_or_fails_in_one_line(tmp_path, cut):
    data = SHIPPED_ULOG.read_bytes()[:cut]
    path = tmp_path / 'cut.ulg'
    path.write_bytes(data)
    reads_or_fails_in_one_line(path)


def test_corrupt_ulog_fails_in_one_line(tmp_path):
    data = bytearray(SHIPPED_ULOG.read_bytes())
    rng = np.random.default_rng(7)
    for offset in rng.integers(16, 4000, size=200):
        data[int(offset)] = int(rng.integers(0, 256))
    path = tmp_path / 'corrupt.ulg'
    path.write_bytes(bytes(data))
    reads_or_fails_in_one_line(path)


# --- the shipped real ULog ---------------------------------------------------------------


def test_shipped_ulog_matches_pyulog_field_by_field():
    from pyulog import ULog
    raw = ULog(str(SHIPPED_ULOG))
    local = next(d for d in raw.data_list if d.name == 'vehicle_local_position').data
    battery = next(d for d in raw.data_list if d.name == 'battery_status').data
    log = read_log(SHIPPED_ULOG)
    assert len(log.velocity) == len(local['timestamp'])
    assert len(log.battery) == len(battery['timestamp'])
    valid = local['v_xy_valid'].astype(bool) & local['v_z_valid'].astype(bool)
    east = np.array([s.x for s in log.velocity])
    up = np.array([s.z for s in log.velocity])
    assert np.allclose(east[valid], local['vy'][valid])
    assert np.allclose(up[valid], -local['vz'][valid])
    assert np.allclose([-s.current_a for s in log.battery], battery['current_a'])
    assert np.allclose([s.stamp_s for s in log.battery], battery['timestamp'] * 1e-6)
    # Its capacity is 0 (unknown): no charge, never a negative one.
    assert all(math.isnan(s.charge_ah) for s in log.battery)
    # It starts in the air: the land detector's first state holds before it.
    assert log.in_the_air(np.array([log.battery[0].stamp_s]))[0]
    assert log.vehicle.startswith('PX4 v1.')


def test_shipped_ulog_replays_measured_power_as_voltage_times_current(tmp_path, m100):
    summary = replay_bag(SHIPPED_ULOG, m100, tmp_path / 'out.csv')
    log = read_log(SHIPPED_ULOG)
    rows = np.genfromtxt(tmp_path / 'out.csv', delimiter=',', names=True)
    expected = [s.voltage_v * -s.current_a for s in log.battery]
    assert summary.rows == len(log.battery)
    assert np.allclose(rows['measured_power_w'], expected)
    # The 6S quad draws 600 to 1610 W (the shared README's figures).
    assert 550 < np.nanmin(rows['measured_power_w']) and np.nanmax(rows['measured_power_w']) < 1700


# --- DataFlash ---------------------------------------------------------------------------

def copter_rows(seconds: int = 90):
    """Return a copter flight: armed at 2 s, east at 6 m/s 3..87 s, 15 m up, 2 cores."""
    rows = [('MSG', [0, 'ArduCopter V4.5.7 (2a3dc4b7)']), ('PARM', [0, 'BATT_CAPACITY', 5200.0])]
    for i in range(seconds * 10):
        t = i * 100_000 + 1
        flying = 30 <= i < seconds * 10 - 30
        for core in (0, 1):  # a second EKF core, which must be left out
            rows.append(('XKF1', [t, core, 1.0, 2.0, 90.0, 0.0, 6.0 if flying else 0.0,
                                  0.0, 0.0, 0.0, 0.6 * max(0, i - 30), -15.0 if flying else 0.0]))
        if i % 10 == 5:
            rows.append(('BAT', [t + 1, 0, 15.0, 30.0 if flying else 2.0, 8.0 * i,
                                 100 - i // 10]))
    end = seconds * 10
    rows += [('EV', [20 * 100_000, 10]), ('EV', [29 * 100_000, 28]),
             ('EV', [(end - 29) * 100_000, 18]), ('EV', [(end - 5) * 100_000, 11])]
    rows.sort(key=lambda row: row[1][0])
    return rows


@pytest.mark.parametrize('writer', [write_dataflash_bin, write_dataflash_text])
def test_dataflash_copter_log(tmp_path, writer):
    path = writer(tmp_path / 'copter.bin', DF_TYPES, copter_rows())
    log = read_log(path)
    assert log.format == ('dataflash-binary' if writer is write_dataflash_bin
                          else 'dataflash-text')
    assert log.vehicle == 'ArduCopter V4.5.7'
    assert len(log.velocity) == 900  # core 0 only
    cruise = [s for s in log.velocity if s.x > 1.0]
    assert all(s.x == pytest.approx(6.0) and s.y == 0.0 for s in cruise)  # VE -> east
    assert max(s.z for s in log.pose) == pytest.approx(15.0)
    battery = log.battery[10]
    assert battery.current_a == pytest.approx(-30.0)
    assert battery.capacity_ah == pytest.approx(5.2)
    assert battery.charge_ah == pytest.approx(5.2 - 8.0 * 105 / 1000.0)
    assert battery.percentage == pytest.approx(0.90)
    # EV: armed 2 s, not landed 2.9 s, landed 87.1 s, disarmed 89.5 s.
    assert log.in_the_air(np.array([1.0, 2.5, 10.0, 88.0])).tolist() == [
        False, False, True, False]


@pytest.mark.parametrize('binary', [True, False])
def test_dataflash_index_decoding_equals_dfreader_loop(tmp_path, binary):
    from pymavlink import DFReader
    writer, reader = ((write_dataflash_bin, DFReader.DFReader_binary) if binary
                      else (write_dataflash_text, DFReader.DFReader_text))
    path = writer(tmp_path / 'copter', DF_TYPES, copter_rows(20))
    indexed = (_indexed_tables if binary else _indexed_text_tables)(reader(str(path)))
    looped = _looped_tables(reader(str(path)))
    assert indexed is not None
    for name in ('BAT', 'XKF1', 'EV'):
        assert {'TimeUS', 'Id'} & set(indexed[name])
        for column in indexed[name]:
            if column in ('stamp', FORMAT_KEY, OFFSET_KEY):
                continue
            assert np.allclose(indexed[name][column], looped[name][column]), (name, column)
        assert np.allclose(indexed[name]['stamp'], np.asarray(looped[name]['TimeUS']) * 1e-6)


def test_dataflash_old_copter_centi_units_and_gps_velocity(tmp_path):
    """Read ArduCopter 3.1's layout: CURR in hundredths without a time field, GPS velocity."""
    types = [('GPS', 130, 'BIHBcLLeeEefI', ['Status', 'TimeMS', 'Week', 'NSats', 'HDop',
                                            'Lat', 'Lng', 'RelAlt', 'Alt', 'Spd', 'GCrs',
                                            'VZ', 'T']),
             ('CURR', 9, 'hIhhhf', ['ThrOut', 'ThrInt', 'Volt', 'Curr', 'Vcc', 'CurrTot'])]
    rows = []
    for i in range(300):
        # TimeMS is the GPS time of week; T the time since boot, ms.
        rows.append(('GPS', [3, 100_000_000 + i * 200, 1774, 9, 2.0, -39.49, 176.74, 10.0,
                             50.0, 8.0, 90.0, -0.5, 60_000 + i * 200]))
        if i % 5 == 0:
            rows.append(('CURR', [500, 0, 1550, 3000, 4900, 10.0 * i]))
    path = write_dataflash_text(tmp_path / 'old.log', types, rows,
                                preamble=['', 'ArduCopter V3.1 (5c6503e2)', 'APM 2'])
    log = read_log(path)
    assert log.vehicle == 'ArduCopter V3.1'
    assert log.sources['battery'].startswith('CURR')
    assert log.battery[3].voltage_v == pytest.approx(15.5)
    assert log.battery[3].current_a == pytest.approx(-30.0)
    assert log.sources['velocity'].startswith('GPS')
    v = log.velocity[100]
    assert v.x == pytest.approx(8.0) and abs(v.y) < 1e-9 and v.z == pytest.approx(0.5)
    # Time comes from the GPS: 0.2 s apart, increasing.
    stamps = np.array([s.stamp_s for s in log.velocity])
    assert np.allclose(np.diff(stamps), 0.2, atol=1e-3)


@pytest.mark.parametrize('writer', [write_dataflash_bin, write_dataflash_text])
def test_dataflash_copter32_curr_in_hundredths_with_a_time_field(tmp_path, writer):
    """Read ArduCopter 3.2's CURR: TimeMS, and volts and amps as integer hundredths."""
    types = [('CURR', 9, 'IhIhhhf', ['TimeMS', 'Thr', 'ThrInt', 'Volt', 'Curr', 'Vcc',
                                     'CurrTot']),
             ('NKF1', 10, 'IccCffffffccce', ['TimeMS', 'Roll', 'Pitch', 'Yaw', 'VN', 'VE',
                                             'VD', 'PN', 'PE', 'PD', 'GX', 'GY', 'GZ', 'OH'])]
    rows = []
    for i in range(200):
        rows.append(('NKF1', [1000 + i * 100, 0, 0, 0, 4.0, 0.0, 0.0, 0.0, 0.0, -10.0,
                              0, 0, 0, 0]))
        if i % 2 == 0:
            rows.append(('CURR', [1001 + i * 100, 500, 0, 1480, 2550, 5000, 3.0 * i]))
    log = read_log(writer(tmp_path / 'ac32', types, rows))
    assert log.sources['battery'] == 'CURR (centi-units)'
    assert log.battery[5].voltage_v == pytest.approx(14.8)
    assert log.battery[5].current_a == pytest.approx(-25.5)
    assert log.battery[5].stamp_s == pytest.approx(2.001)
    assert log.velocity[7].y == pytest.approx(4.0)  # VN: north


def test_dataflash_without_gps_week_fails_in_one_line_or_reads(tmp_path):
    """Read ArduCopter 3.0's layout, whose GPS has no week (pymavlink's clock breaks)."""
    types = [('GPS', 130, 'BIBcLLeeEefI', ['Status', 'Time', 'NSats', 'HDop', 'Lat', 'Lng',
                                           'RelAlt', 'Alt', 'Spd', 'GCrs', 'VZ', 'T']),
             ('CURR', 9, 'hIhhhf', ['ThrOut', 'ThrInt', 'Volt', 'Curr', 'Vcc', 'CurrTot'])]
    rows = []
    for i in range(100):
        rows.append(('GPS', [3, 100_000_000 + i * 200, 9, 2.0, -39.49, 176.74, 10.0, 50.0,
                             8.0, 90.0, -0.5, i]))
        rows.append(('CURR', [500, 0, 1550, 3000, 4900, 10.0 * i]))
    path = write_dataflash_text(tmp_path / 'ac30.log', types, rows,
                                preamble=['ArduCopter V3.0.1'])
    reads_or_fails_in_one_line(path)


def test_dataflash_truncated_and_corrupt_binary(tmp_path):
    data = write_dataflash_bin(tmp_path / 'full.bin', DF_TYPES, copter_rows(30)).read_bytes()
    for cut in (10, 400, len(data) // 2, len(data) - 7):
        path = tmp_path / f'cut{cut}.bin'
        path.write_bytes(data[:cut])
        reads_or_fails_in_one_line(path)
    damaged = bytearray(data)
    for offset in range(300, len(damaged), 997):
        damaged[offset] ^= 0xFF
    path = tmp_path / 'damaged.bin'
    path.write_bytes(bytes(damaged))
    reads_or_fails_in_one_line(path)


def test_dataflash_without_battery_names_what_is_missing(tmp_path):
    rows = [row for row in copter_rows(10) if row[0] != 'BAT']
    with pytest.raises(LogError, match='no battery data'):
        read_log(write_dataflash_bin(tmp_path / 'nobat.bin', DF_TYPES, rows))


# --- real logs kept out of the project ---------------------------------------------------


def test_real_arducopter31_text_log():
    log = read_log(shared_log('arducopter31_quad_cruise.log'))
    assert log.vehicle == 'ArduCopter V3.1'
    power = np.array([s.voltage_v * -s.current_a for s in log.battery])
    # The shared README: 240 to 835 W in the air, CURR at about 1 Hz, a 4S pack.
    assert 200 < np.percentile(power[power > 100], 5) and power.max() < 900
    assert all(12.0 < s.voltage_v < 17.5 for s in log.battery)
    speeds = np.hypot([s.x for s in log.velocity], [s.y for s in log.velocity])
    assert 10.0 < speeds.max() < 13.0
    airborne = log.in_the_air(np.array([s.stamp_s for s in log.battery]))
    assert 80 < airborne.sum() < 110  # about 99 s airborne at 1 Hz


def test_real_arduplane_log_is_refused_as_not_a_multirotor():
    with pytest.raises(LogError, match='ArduPlane.*not a multi-rotor'):
        read_log(shared_log('arduplane_short.BIN'))


def test_real_px4_sitl_unknown_current():
    log = read_log(shared_log('px4_sitl_unknown_current.ulg'))
    assert all(math.isnan(s.current_a) for s in log.battery)
    assert any('-1 (unknown)' in note for note in log.notes)


@pytest.mark.parametrize('name', ['px4_f330_optimus_log001.ulg', 'px4_f450_short.ulg'])
def test_real_px4_logs_read(name, m100):
    log = read_log(shared_log(name))
    assert log.battery and log.velocity and log.vehicle.startswith('PX4 v1.')
    assert all(s.current_a <= 0.0 for s in log.battery if math.isfinite(s.current_a))


@pytest.mark.parametrize('kind', ['ulog', 'bin', 'log'])
def test_randomly_damaged_logs_never_raise_anything_but_a_log_error(tmp_path, kind):
    """Damage logs at random (seeded): each reads, or fails in one line, never a traceback."""
    if kind == 'ulog':
        clean = px4_flight(tmp_path / 'clean.ulg', seconds=20).read_bytes()
    elif kind == 'bin':
        clean = write_dataflash_bin(tmp_path / 'clean', DF_TYPES, copter_rows(20)).read_bytes()
    else:
        clean = write_dataflash_text(tmp_path / 'clean', DF_TYPES, copter_rows(20)).read_bytes()
    rng = np.random.default_rng(11)
    for trial in range(25):
        data = bytearray(clean)
        for _ in range(int(rng.integers(1, 40))):
            at = int(rng.integers(0, len(data)))
            action = rng.integers(0, 3)
            if action == 0:
                data[at] = int(rng.integers(0, 256))
            elif action == 1:
                del data[at:at + int(rng.integers(1, 50))]
            else:
                data[at:at] = bytes(rng.integers(0, 256, int(rng.integers(1, 50)),
                                                 dtype=np.uint8))
        path = tmp_path / f'damaged{trial}.{kind}'
        path.write_bytes(bytes(data))
        reads_or_fails_in_one_line(path)
