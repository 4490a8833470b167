"""The CMU Matrice 100 converter (uav-power import-cmu) on a tiny data set of its format."""

import gzip
import math
import shutil
import subprocess

import numpy as np
import pytest

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.estimator import Estimator
from uav_power_estimator.datasets.cmu_m100 import COLUMNS, convert_flight, DatasetError, \
    read_flight_sheet, rotate_body_to_world, TB47D_CAPACITY_AH
from uav_power_estimator.sources.bags.metadata import bag_custom_data
from uav_power_estimator.sources.bags.reader import find_topics, iter_samples, open_bag

SHEET_HEADER = ('flight,route,date,local_time,cruise_altitude_m,commanded_speed_mps,'
                'payload_g,battery_id,weather,temperature_c,battery_level_start,'
                'battery_level_end,completed,notes,rows\n')


def _row(time_s, *, quaternion=(0.0, 0.0, 0.0, 1.0), body=(0.0, 0.0, 0.0), voltage=24.0,
         current=10.0, altitude=300.0, longitude=-79.78):
    values = dict.fromkeys(COLUMNS, 0.0)
    values.update(time=time_s, wind_speed=1.0, wind_angle=90.0, battery_voltage=voltage,
                  battery_current=current, position_x=longitude, position_y=40.459,
                  position_z=altitude)
    values['orientation_x'], values['orientation_y'], values['orientation_z'], \
        values['orientation_w'] = quaternion
    values['velocity_x'], values['velocity_y'], values['velocity_z'] = body
    values['linear_acceleration_z'] = -9.8 - time_s  # the body frame, gravity included
    return values


@pytest.fixture()
def tiny_dataset(tmp_path):
    """Write a two-flight data set of a few rows in the CMU layout."""
    root = tmp_path / 'cmu'
    (root / 'flights').mkdir(parents=True)
    (root / 'flights.csv').write_text(
        SHEET_HEADER + '7,5,2019-07-24,16:22,25.0,8.0,250.0,AIRLAB.BAT004,,,0.9,0.5,yes,,4\n'
        '8,5,2019-07-24,16:30,25.0,8.0,0.0,,,,0.9,0.5,yes,,2\n', encoding='utf-8')
    yaw90 = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))
    rows = [_row(0.0, quaternion=yaw90, body=(1.0, 0.0, 0.0), altitude=300.0),
            _row(0.5, quaternion=yaw90, body=(2.0, 0.0, 0.5), altitude=305.0),
            _row(0.5, quaternion=yaw90, body=(9.0, 9.0, 9.0), altitude=305.0),  # repeat
            _row(1.0, quaternion=yaw90, body=(3.0, 0.0, -0.5), current=12.5,
                 altitude=310.0, longitude=-79.7799)]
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
    assert bag_custom_data(out)['battery_id'] == 'AIRLAB.BAT004'  # the fleet's battery
    start = sheet[7].start_epoch_s
    samples = {'velocity': [], 'battery': [], 'pose': [], 'global_position': [], 'imu': []}
    order = []
    with open_bag(out) as reader:
        topics = find_topics(reader, out, with_global=True, with_imu=True)
        assert topics.imu.topic == '/mavros/imu/data'
        assert topics.global_position.topic == '/mavros/global_position/global'
        assert topics.velocity.topic == '/mavros/local_position/velocity_local'
        assert topics.battery.topic == '/mavros/battery'
        assert topics.pose.topic == '/mavros/local_position/pose'
        for kind, sample in iter_samples(reader, topics, out):
            if kind in samples:
                samples[kind].append(sample)
                order.append(kind)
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
    # The specific force of each row, before the row's battery sample, which meets it.
    assert [c for a in samples['imu'] for c in (a.x, a.y, a.z)] == pytest.approx(
        [0.0, 0.0, -9.8, 0.0, 0.0, -10.3, 0.0, 0.0, -10.8])
    assert [a.stamp_s for a in samples['imu']] == [v.stamp_s for v in velocity]
    assert order[:5] == ['velocity', 'imu', 'battery', 'pose', 'global_position']
    # East of the take-off point by 0.0001 degree of longitude at 40.459 N: about 8.47 m
    # (a spherical Earth's figure; WGS 84 differs by a few parts in a thousand).
    east = math.radians(1e-4) * 6_371_000.0 * math.cos(math.radians(40.459))
    assert [p.x for p in samples['pose']] == pytest.approx([0.0, 0.0, east], rel=5e-3,
                                                           abs=1e-9)
    # Along the parallel, not the great circle east: 5 micrometres north of it.
    assert [p.y for p in samples['pose']] == pytest.approx([0.0, 0.0, 0.0], abs=1e-5)
    fixes = samples['global_position']
    assert [c for g in fixes for c in (g.latitude_deg, g.longitude_deg, g.altitude_m)] == \
        pytest.approx([40.459, -79.78, 300.0, 40.459, -79.78, 305.0, 40.459, -79.7799, 310.0])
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


def test_import_cmu_writes_plans_a_planner_could_have_made(tiny_dataset, tmp_path,
                                                           uav_power_cmd):
    from uav_power_estimator.core.mission.plan import read_mission
    out = tmp_path / 'bags'
    command = [*uav_power_cmd, 'import-cmu', str(tiny_dataset), '--out', str(out),
               '--flights', '7', '--storage', 'sqlite3', '--plans']
    done = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert '1 plans' in done.stdout
    mission = read_mission(out / 'flight_007.plan')
    # The flight sheet's cruise altitude and commanded speed; this short track never
    # reaches half the cruise altitude, so no turn point: up, back over home, and down.
    assert mission.steps[0].kind == 'takeoff' and mission.steps[0].up_m == 25.0
    assert mission.default_speed_mps == 8.0 and mission.steps[-1].kind == 'land'
    # A flight whose sheet has no cruise altitude keeps its bag and gets no plan, and the
    # summary says why; the other flights are converted and planned.
    sheet = tiny_dataset / 'flights.csv'
    sheet.write_text(sheet.read_text(encoding='utf-8')
                     + '9,5,2019-07-24,16:40,,8.0,0.0,,,,0.9,0.5,yes,,2\n', encoding='utf-8')
    shutil.copy(tiny_dataset / 'flights' / 'flight_007.csv.gz',
                tiny_dataset / 'flights' / 'flight_009.csv.gz')
    both = subprocess.run([*uav_power_cmd, 'import-cmu', str(tiny_dataset), '--out',
                           str(tmp_path / 'both'), '--flights', '7,9', '--storage', 'sqlite3',
                           '--plans'], capture_output=True, text=True, timeout=120)
    assert both.returncode == 0, both.stderr
    assert 'wrote 2 bags' in both.stdout and '1 plans' in both.stdout
    assert 'no plan for flights 9: no cruise altitude in the flight sheet' in both.stdout
    assert (tmp_path / 'both' / 'flight_009' / 'metadata.yaml').is_file()
    assert not (tmp_path / 'both' / 'flight_009.plan').exists()
    # An existing plan is never overwritten.
    (out / 'flight_007').rename(tmp_path / 'moved')
    again = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert again.returncode == 2 and 'flight_007.plan: already exists' in again.stderr


def test_the_sheet_s_states_of_charge_are_checked_and_go_to_the_bag(tiny_dataset, tmp_path,
                                                                    uav_power_cmd):
    sheet_path = tiny_dataset / 'flights.csv'
    # Flight 7's crew wrote percentages (as the real sheet's flight 8 does), and an end
    # that is no state of charge at all.
    sheet_path.write_text(sheet_path.read_text().replace(',0.9,0.5,yes,,4', ',57,-3,yes,,4'))
    info = read_flight_sheet(tiny_dataset)[7]
    assert info.battery_level_start == pytest.approx(0.57)
    assert math.isnan(info.battery_level_end)
    assert info.corrections == ('flight 7: battery_level_start 57 read as 57 %',
                                'flight 7: battery_level_end -3 is no state of charge: '
                                'not read')
    assert read_flight_sheet(tiny_dataset)[8].battery_level_start == 0.9
    out = tmp_path / 'bags'
    done = subprocess.run([*uav_power_cmd, 'import-cmu', str(tiny_dataset), '--out', str(out),
                           '--flights', '7', '--storage', 'sqlite3'],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert 'flight sheet: flight 7: battery_level_start 57 read as 57 %' in done.stdout
    custom = bag_custom_data(out / 'flight_007')
    assert float(custom['state_of_charge_start']) == pytest.approx(0.57)
    assert 'state_of_charge_end' not in custom
