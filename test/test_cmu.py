"""The CMU Matrice 100 converter, the shipped sample bags and the shipped airframe file."""

import csv
import gzip
import math
import subprocess

import numpy as np
import pytest

from uav_power_estimator.bags.flight_data import read_endurance, read_flight
from uav_power_estimator.bags.reader import bag_custom_data, find_topics, iter_samples, \
    open_bag
from uav_power_estimator.core.config import build_power_model, config_from_mapping, load_config, \
    read_parameter_file
from uav_power_estimator.core.estimator import Estimator
from uav_power_estimator.core.evaluation import (
    armed_from_power, flight_errors, future_means, metric_mask, px4_average_current,
    PX4_DEFAULT_AVERAGE_CURRENT_A)
from uav_power_estimator.datasets.cmu_m100 import COLUMNS, convert_flight, DatasetError, \
    read_flight_sheet, rotate_body_to_world, TB47D_CAPACITY_AH
from uav_power_estimator.replay import replay_bag

#: The shipped sample: flight number -> (commanded speed m/s, payload kg).
SAMPLE = {20: (8.0, 0.25), 60: (12.0, 0.25), 100: (12.0, 0.5), 110: (4.0, 0.0),
          221: (0.0, 0.0)}
#: What the README states for the cruise flights of the sample (evaluation flights, never
#: fitted): per flight, power MAPE and energy error above 7 m stay below these.
README_MAPE_PCT = 10.0
README_ENERGY_PCT = 2.0
#: The endurance's consumption rate against the mean power of the next minute, per flight.
ENDURANCE_60S_PCT = 5.0

SHEET_HEADER = ('flight,route,date,local_time,cruise_altitude_m,commanded_speed_mps,'
                'payload_g,battery_id,weather,temperature_c,battery_level_start,'
                'battery_level_end,completed,notes,rows\n')


def _row(time_s, *, quaternion=(0.0, 0.0, 0.0, 1.0), body=(0.0, 0.0, 0.0), voltage=24.0,
         current=10.0, altitude=300.0):
    values = dict.fromkeys(COLUMNS, 0.0)
    values.update(time=time_s, wind_speed=1.0, wind_angle=90.0, battery_voltage=voltage,
                  battery_current=current, position_x=-79.78, position_y=40.459,
                  position_z=altitude)
    values['orientation_x'], values['orientation_y'], values['orientation_z'], \
        values['orientation_w'] = quaternion
    values['velocity_x'], values['velocity_y'], values['velocity_z'] = body
    return values


@pytest.fixture()
def tiny_dataset(tmp_path):
    """Write a two-flight data set of a few rows in the CMU layout."""
    root = tmp_path / 'cmu'
    (root / 'flights').mkdir(parents=True)
    (root / 'flights.csv').write_text(
        SHEET_HEADER + '7,5,2019-07-24,16:22,25.0,8.0,250.0,,,,0.9,0.5,yes,,4\n'
        '8,5,2019-07-24,16:30,25.0,8.0,0.0,,,,0.9,0.5,yes,,2\n', encoding='utf-8')
    yaw90 = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))
    rows = [_row(0.0, quaternion=yaw90, body=(1.0, 0.0, 0.0), altitude=300.0),
            _row(0.5, quaternion=yaw90, body=(2.0, 0.0, 0.5), altitude=305.0),
            _row(0.5, quaternion=yaw90, body=(9.0, 9.0, 9.0), altitude=305.0),  # repeat
            _row(1.0, quaternion=yaw90, body=(3.0, 0.0, -0.5), current=12.5,
                 altitude=310.0)]
    with gzip.open(root / 'flights' / 'flight_007.csv.gz', 'wt', encoding='utf-8') as out:
        out.write(','.join(COLUMNS) + '\n')
        for row in rows:
            out.write(','.join(repr(float(row[c])) for c in COLUMNS) + '\n')
    with gzip.open(root / 'flights' / 'flight_008.csv.gz', 'wt', encoding='utf-8') as out:
        out.write('time,battery_voltage\n0.0,24.0\n')
    return root


def test_rotation_of_body_velocity_to_enu():
    # Yawed 90 degrees left (body x points north): body forward is world north (ENU y).
    q = np.array([0.0]), np.array([0.0]), np.array([math.sin(math.pi / 4)]), \
        np.array([math.cos(math.pi / 4)])
    east, north, up = rotate_body_to_world(*q, np.array([2.0]), np.array([0.0]),
                                           np.array([1.0]))
    assert (east[0], north[0], up[0]) == pytest.approx((0.0, 2.0, 1.0), abs=1e-12)


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_converter_frames_signs_stamps_and_round_trip(tiny_dataset, tmp_path, storage):
    sheet = read_flight_sheet(tiny_dataset)
    out = tmp_path / f'bag_{storage}'
    result = convert_flight(tiny_dataset, 7, out, sheet=sheet, storage=storage)
    assert result.dropped_rows == 1  # the repeated stamp
    assert bag_custom_data(out)['payload_kg'] == '0.25'
    start = sheet[7].start_epoch_s
    samples = {'velocity': [], 'battery': [], 'pose': []}
    with open_bag(out) as reader:
        topics = find_topics(reader, out)
        assert topics.velocity.topic == '/mavros/local_position/velocity_local'
        assert topics.battery.topic == '/mavros/battery'
        assert topics.pose.topic == '/mavros/local_position/pose'
        for kind, sample in iter_samples(reader, topics, out):
            if kind in samples:
                samples[kind].append(sample)
        # frame_id and the unmeasured fields, read through the generic deserialiser
        battery = next(reader.deserialize(raw, c.msgtype) for c, _t, raw in
                       reader.messages(connections=[topics.battery]))
        twist = next(reader.deserialize(raw, c.msgtype) for c, _t, raw in
                     reader.messages(connections=[topics.velocity]))
    assert twist.header.frame_id == 'map'
    assert math.isnan(battery.charge) and math.isnan(battery.percentage)
    assert battery.design_capacity == pytest.approx(TB47D_CAPACITY_AH)
    velocity = samples['velocity']
    assert [v.stamp_s - start for v in velocity] == pytest.approx([0.0, 0.5, 1.0], abs=1e-6)
    # Body forward under a 90-degree yaw is north: ENU (0, v, up).
    assert [c for v in velocity for c in (v.x, v.y, v.z)] == pytest.approx(
        [0.0, 1.0, 0.0, 0.0, 2.0, 0.5, 0.0, 3.0, -0.5], abs=1e-9)
    # Current is negative while discharging, as in sensor_msgs/BatteryState.
    assert [b.current_a for b in samples['battery']] == pytest.approx([-10.0, -10.0, -12.5])
    assert [p.z for p in samples['pose']] == pytest.approx([0.0, 5.0, 10.0])
    # The node's estimator reads the converted signs back as discharge power.
    estimator = Estimator(load_config('config/dji_matrice100.yaml'))
    powers = [estimator.add_battery(b).measured_power_w for b in samples['battery']]
    assert powers == pytest.approx([240.0, 240.0, 300.0], rel=1e-6)


def test_converter_names_a_missing_column(tiny_dataset, tmp_path):
    with pytest.raises(DatasetError, match=r'flight_008\.csv\.gz: missing column'):
        convert_flight(tiny_dataset, 8, tmp_path / 'bad')
    assert not (tmp_path / 'bad').exists()


def test_import_cmu_command(tiny_dataset, tmp_path, uav_power_cmd):
    out = tmp_path / 'bags'
    done = subprocess.run([*uav_power_cmd, 'import-cmu', str(tiny_dataset), '--out', str(out),
                           '--flights', '7', '--storage', 'sqlite3'],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert (out / 'flight_007' / 'metadata.yaml').is_file()
    bad = subprocess.run([*uav_power_cmd, 'import-cmu', str(tiny_dataset), '--out',
                          str(tmp_path / 'more'), '--flights', '8'],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    assert len(bad.stderr.strip().splitlines()) == 1 and 'flight_008' in bad.stderr


def _sample_bags(repo_root):
    folder = repo_root / 'data' / 'sample'
    bags = {n: folder / f'flight_{n:03d}' for n in SAMPLE}
    missing = [str(p) for p in bags.values() if not (p / 'metadata.yaml').is_file()]
    assert not missing, f'sample bags missing: {missing}'
    return bags


def _cruise_flights(repo_root):
    """Yield (number, bag, shipped config with its payload) of the sample's cruise flights."""
    values = read_parameter_file(repo_root / 'config' / 'dji_matrice100.yaml')
    for number, bag in _sample_bags(repo_root).items():
        if SAMPLE[number][0] == 0.0:
            continue  # the hover test flies at 3 m: no sample above 7 m
        yield number, bag, config_from_mapping(dict(values, **{
            'airframe.payload_kg': float(bag_custom_data(bag)['payload_kg'])}))


def test_sample_bags_cover_hover_speeds_and_payload(repo_root):
    bags = _sample_bags(repo_root)
    total = sum(f.stat().st_size for bag in bags.values() for f in bag.iterdir())
    assert total < 5e6
    for number, (speed, payload) in SAMPLE.items():
        meta = bag_custom_data(bags[number])
        assert float(meta['commanded_speed_mps']) == speed
        assert float(meta['payload_kg']) == payload
        assert 'CC BY 4.0' in meta['source'] and '10.1184/R1/12683453' in meta['source']
    assert (repo_root / 'data' / 'sample' / 'README.md').is_file()


def test_replay_of_sample_within_readme_errors(repo_root, tmp_path):
    for number, bag, config in _cruise_flights(repo_root):
        out = tmp_path / f'{number}.csv'
        replay_bag(bag, config, out)
        with open(out, newline='', encoding='utf-8') as stream:
            predicted = {float(r['stamp_s']): float(r['predicted_power_w'] or 'nan')
                         for r in csv.DictReader(stream)}
        samples = read_flight(bag, config).samples
        mask = metric_mask(samples)
        assert np.count_nonzero(mask) > 300
        p = np.array([predicted[t] for t in samples.stamp_s[mask]])
        mape, energy = flight_errors(samples.stamp_s[mask], samples.measured_power_w[mask], p)
        assert mape < README_MAPE_PCT, f'flight {number}: MAPE {mape:.2f} %'
        assert energy < README_ENERGY_PCT, f'flight {number}: energy error {energy:.2f} %'


def test_endurance_of_sample_beats_px4_default(repo_root):
    # benchmarks/px4_comparison.py on the sample: the rate the time remaining divides by,
    # against the mean of what the flight drew over the next 60 s (samples above 7 m).
    for number, bag, config in _cruise_flights(repo_root):
        samples = read_flight(bag, config).samples
        trace = read_endurance(bag, config)
        assert np.array_equal(trace.stamp_s, samples.stamp_s)
        mask = metric_mask(samples)
        stamp, power = samples.stamp_s[mask], samples.measured_power_w[mask]
        current = samples.measured_power_w / trace.voltage_v
        armed = armed_from_power(samples.measured_power_w)
        px4 = px4_average_current(samples.stamp_s, current, armed,
                                  PX4_DEFAULT_AVERAGE_CURRENT_A)[mask]
        true_power = future_means(stamp, power, stamp[-1], 60.0)
        true_current = future_means(stamp, current[mask], stamp[-1], 60.0)
        ok = np.isfinite(true_power)
        ours = np.mean(np.abs(trace.power_estimate_w[mask][ok] - true_power[ok])
                       / true_power[ok]) * 100.0
        theirs = np.mean(np.abs(px4[ok] - true_current[ok]) / true_current[ok]) * 100.0
        assert ours < ENDURANCE_60S_PCT, f'flight {number}: {ours:.2f} %'
        assert ours < theirs, f'flight {number}: {ours:.2f} % against PX4 {theirs:.2f} %'


def test_fit_on_sample_matches_shipped_coefficients(repo_root, tmp_path, uav_power_cmd):
    bags = _sample_bags(repo_root)
    fitted = tmp_path / 'fitted.yaml'
    done = subprocess.run([*uav_power_cmd, 'fit', *map(str, bags.values()), '--params',
                           str(repo_root / 'config' / 'dji_matrice100_base.yaml'),
                           '--min-height', '7', '--write', 'generic', '--out', str(fitted)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    # FITTED.yaml keeps the base file's sources of the physical parameters.
    from uav_power_estimator.core.yamlfile import read_parameter_notes
    base_notes = read_parameter_notes(repo_root / 'config' / 'dji_matrice100_base.yaml')
    assert base_notes and read_parameter_notes(fitted) == base_notes
    shipped = build_power_model(load_config(repo_root / 'config' / 'dji_matrice100.yaml'))
    refit = build_power_model(load_config(fitted))
    # C1 and C3 trade against each other (only their sum, the hover power, is pinned by
    # the data), so the curves are compared, not the coefficients: over the envelope the
    # sample flew (level cruise to 12 m/s, vertical climbs and descents to 3 m/s, and
    # cruise with |vertical speed| up to 1 m/s), within 5 %; hover within 3 %.
    assert refit.hover_power_w == pytest.approx(shipped.hover_power_w, rel=0.03)
    envelope = [(h, v) for h in np.arange(0.0, 12.5, 1.0) for v in (-1.0, 0.0, 1.0)]
    envelope += [(0.0, v) for v in (-3.0, -2.0, 2.0, 3.0)]
    for h, v in envelope:
        assert refit.power(h, v)[0] == pytest.approx(shipped.power(h, v)[0], rel=0.05), (h, v)


def _stderr_on_a_terminal(command):
    """Run ``command`` with stderr on a pseudo-terminal of 80 columns; return (rc, bytes)."""
    import fcntl
    import os
    import pty
    import struct
    import termios
    primary, secondary = pty.openpty()
    # A bare pty has 0 columns, where tqdm draws an empty bar.
    fcntl.ioctl(secondary, termios.TIOCSWINSZ, struct.pack('HHHH', 24, 80, 0, 0))
    try:
        done = subprocess.run(command, stdout=subprocess.PIPE, stderr=secondary, timeout=120)
        os.close(secondary)
        secondary = -1
        chunks = []
        while True:
            try:
                chunk = os.read(primary, 65536)
            except OSError:  # the terminal closed
                break
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        if secondary >= 0:
            os.close(secondary)
        os.close(primary)
    return done.returncode, b''.join(chunks)


def test_progress_bar_on_a_terminal_only(repo_root, tmp_path, uav_power_cmd):
    bag = _sample_bags(repo_root)[110]
    params = str(repo_root / 'config' / 'dji_matrice100.yaml')
    command = [*uav_power_cmd, 'replay', str(bag), '--params', params, '--csv']
    piped = subprocess.run([*command, str(tmp_path / 'a.csv')], capture_output=True,
                           text=True, timeout=120)
    assert piped.returncode == 0 and 'msg/s' not in piped.stderr and '%|' not in piped.stderr
    code, terminal = _stderr_on_a_terminal([*command, str(tmp_path / 'b.csv')])
    assert code == 0
    assert b'flight_110: ' in terminal and b'%|' in terminal


def test_fit_shows_a_progress_bar_on_a_terminal(repo_root, tmp_path, uav_power_cmd):
    bag = _sample_bags(repo_root)[20]
    code, terminal = _stderr_on_a_terminal(
        [*uav_power_cmd, 'fit', str(bag), '--params',
         str(repo_root / 'config' / 'dji_matrice100_base.yaml'), '--out',
         str(tmp_path / 'f.yaml')])
    assert code == 0
    assert b'flight_020: ' in terminal and b'%|' in terminal


@pytest.mark.ros
@pytest.mark.slow
def test_demo_plays_the_sample_into_the_live_node(repo_root, uav_power_cmd):
    done = subprocess.run([*uav_power_cmd, 'demo', '--bag',
                           str(repo_root / 'data' / 'sample' / 'flight_110'), '--params',
                           str(repo_root / 'config' / 'dji_matrice100.yaml'), '--rate', '20',
                           '--seconds', '3'], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert 'DDS: shared memory, localhost' in done.stdout
    summary = done.stdout.strip().splitlines()[-1]
    published = int(summary.split('published ')[1].split(' ')[0])
    assert published > 50, summary
    bad = subprocess.run([*uav_power_cmd, 'demo', '--bag', str(repo_root / 'nope'), '--params',
                          str(repo_root / 'config' / 'dji_matrice100.yaml')],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
