"""`uav-power plan`, `replay --mission` and `import-cmu --plans`, as a user runs them."""

import csv
import json
import subprocess

import pytest
from rosbags.highlevel import AnyReader
from support.bag_copies import with_a_second_pose

from uav_power_estimator.jobs.replay import (
    ENDURANCE_COLUMNS, LEARNING_COLUMNS, MISSION_COLUMNS, PACK_COLUMNS, REPLAY_COLUMNS)

pytestmark = pytest.mark.slow


def run(command, timeout=120):
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout)


def test_plan_prints_writes_and_judges(uav_power_cmd, repo_root, tmp_path):
    plan = repo_root / 'data' / 'sample' / 'flight_110.plan'
    params = repo_root / 'config' / 'dji_matrice100.yaml'
    out_json, out_csv, out_png = tmp_path / 'p.json', tmp_path / 'p.csv', tmp_path / 'p.png'
    done = run([*uav_power_cmd, 'plan', str(plan), '--params', str(params),
                '--state-of-charge', '0.9', '--json', str(out_json), '--csv', str(out_csv),
                '--plot', str(out_png)])
    assert done.returncode == 0, done.stderr
    document = json.loads(out_json.read_text())
    for key in ('energy_wh', 'energy_upper_wh', 'duration_s', 'distance_m', 'feasible',
                'legs', 'optimal_speed_mps'):
        assert key in document
    assert document['feasible'] is True
    assert document['energy_upper_wh'] > document['energy_wh'] > 0.0
    legs = document['legs']
    assert sum(leg['energy_wh'] for leg in legs) == pytest.approx(document['energy_wh'])
    assert sum(leg['duration_s'] for leg in legs) == pytest.approx(document['duration_s'])
    assert all({'distance_m', 'duration_s', 'energy_wh'} <= set(leg) for leg in legs)
    rows = list(csv.DictReader(out_csv.open()))
    assert len(rows) == len(legs)
    assert out_png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert 'verdict: FITS' in done.stdout and 'energy-optimal speed' in done.stdout
    assert document['usable_energy_rule'] == 'cutoff_voltage'  # the file has its circuit
    # A tiny battery: the same plan does not fit, and the JSON says so, by either rule.
    for tiny in (['battery.capacity_ah=0.6'], ['battery.cells=0', 'battery.energy_wh=20.0']):
        done = run([*uav_power_cmd, 'plan', str(plan), '--params', str(params),
                    *[f'--param={value}' for value in tiny], '--json', str(tmp_path / 'q.json')])
        assert done.returncode == 0, done.stderr
        assert json.loads((tmp_path / 'q.json').read_text())['feasible'] is False
        assert 'DOES NOT FIT' in done.stdout


BAD_PLANS = {
    'not_json.plan': '{"fileType": "Plan", "mission": ',
    'wrong_type.plan': json.dumps({'fileType': 'Fence', 'mission': {'version': 2}}),
    'no_items.plan': json.dumps({'fileType': 'Plan', 'mission': {
        'version': 2, 'items': [], 'plannedHomePosition': [47.0, 8.0, 400.0]}}),
    'no_coordinates.plan': json.dumps({'fileType': 'Plan', 'mission': {
        'version': 2, 'plannedHomePosition': [47.0, 8.0, 400.0], 'items': [
            {'type': 'SimpleItem', 'command': 16, 'frame': 3,
             'params': [0, 0, 0, None, None, None, 30]}]}}),
    'zero_speed.plan': json.dumps({'fileType': 'Plan', 'mission': {
        'version': 2, 'plannedHomePosition': [47.0, 8.0, 400.0], 'items': [
            {'type': 'SimpleItem', 'command': 178, 'frame': 2,
             'params': [1, 0, -1, 0, 0, 0, 0]}]}}),
    'zero_speed.csv': 'east_m,north_m,up_m,speed_mps\n0,0,20,0\n',
}


@pytest.mark.parametrize('name', sorted(BAD_PLANS))
def test_bad_plans_exit_2_with_one_line(uav_power_cmd, repo_root, tmp_path, name):
    plan = tmp_path / name
    plan.write_text(BAD_PLANS[name])
    out = tmp_path / 'out.json'
    done = run([*uav_power_cmd, 'plan', str(plan), '--params',
                str(repo_root / 'config' / 'dji_matrice100.yaml'), '--json', str(out)])
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and str(plan) in lines[0] and 'Traceback' not in done.stderr
    assert not out.exists()


@pytest.mark.parametrize('option, value', [('--wind', '5'), ('--wind', 'x,90'),
                                           ('--state-of-charge', '1.5')])
def test_bad_plan_options_exit_2(uav_power_cmd, repo_root, option, value):
    done = run([*uav_power_cmd, 'plan', str(repo_root / 'data' / 'sample' / 'flight_020.plan'),
                '--params', str(repo_root / 'config' / 'dji_matrice100.yaml'), option, value])
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1


def test_wind_costs_energy(uav_power_cmd, repo_root, tmp_path):
    energies = []
    for wind in (None, '8,90'):
        out = tmp_path / f'{wind is None}.json'
        command = [*uav_power_cmd, 'plan',
                   str(repo_root / 'data' / 'sample' / 'flight_020.plan'), '--params',
                   str(repo_root / 'config' / 'dji_matrice100.yaml'), '--json', str(out)]
        done = run(command + (['--wind', wind] if wind else []))
        assert done.returncode == 0, done.stderr
        energies.append(json.loads(out.read_text())['energy_wh'])
    # Hovering and climbing in an 8 m/s wind is flying at 8 m/s airspeed: it costs.
    assert energies[1] != pytest.approx(energies[0], rel=1e-3)


def test_plan_says_which_legs_the_cruise_speed_limit_slows(uav_power_cmd, repo_root, tmp_path):
    # Flight 60 flies its legs at 12 m/s: a limit of 10 m/s slows them and lengthens it.
    documents = []
    for limit in ('0', '10'):
        out = tmp_path / f'{limit}.json'
        done = run([*uav_power_cmd, 'plan', str(repo_root / 'data' / 'sample' / 'flight_060.plan'),
                    '--params', str(repo_root / 'config' / 'dji_matrice100.yaml'),
                    f'--param=mission.cruise_speed_limit_mps={limit}', '--json', str(out)])
        assert done.returncode == 0, done.stderr
        documents.append(json.loads(out.read_text()))
    free, limited = documents
    assert free['cruise_speed_limit_mps'] is None and free['legs_at_speed_limit'] == 0
    assert limited['cruise_speed_limit_mps'] == 10.0 and limited['legs_at_speed_limit'] >= 2
    assert limited['duration_s'] > free['duration_s']


def test_plan_takes_the_environment(uav_power_cmd, repo_root, tmp_path):
    from uav_power_estimator.core.config import load_config
    from uav_power_estimator.core.mission.energy import mission_energy
    from uav_power_estimator.core.mission.plan import read_mission
    plan = repo_root / 'data' / 'sample' / 'flight_110.plan'
    params = repo_root / 'config' / 'dji_matrice100.yaml'
    energies = []
    for temperature in (30.0, -10.0):
        overrides = ['environment.density_source=environment',
                     f'environment.temperature_c={temperature}', 'environment.elevation_m=300']
        out = tmp_path / f'{temperature}.json'
        done = run([*uav_power_cmd, 'plan', str(plan), '--params', str(params), '--json',
                    str(out), *(f'--param={o}' for o in overrides)])
        assert done.returncode == 0, done.stderr
        energies.append(json.loads(out.read_text())['energy_wh'])
        config = load_config(params, overrides)
        expected = mission_energy(read_mission(plan), config).simulated_j / 3600.0
        assert energies[-1] == pytest.approx(
            expected * (1.0 + config.mission.energy_error_mean), rel=1e-9)
    # Cold air is dense: less power to hover and cruise.
    assert energies[1] < 0.97 * energies[0]


def test_replay_with_a_mission_adds_its_columns(uav_power_cmd, repo_root, tmp_path):
    sample = repo_root / 'data' / 'sample'
    out, bag_out = tmp_path / 'r.csv', tmp_path / 'out_bag'
    done = run([*uav_power_cmd, 'replay', str(sample / 'flight_020'), '--params',
                str(repo_root / 'config' / 'dji_matrice100.yaml'), '--csv', str(out),
                '--mission', str(sample / 'flight_020.plan'), '--bag-out', str(bag_out)],
               timeout=300)
    assert done.returncode == 0, done.stderr
    with out.open() as stream:
        reader = csv.reader(stream)
        header = next(reader)
        rows = list(reader)
    # The shipped file has its pack's circuit: the pack's columns come last.
    assert tuple(header) == (REPLAY_COLUMNS + MISSION_COLUMNS + LEARNING_COLUMNS
                             + ENDURANCE_COLUMNS + PACK_COLUMNS)
    remaining = [row[7] for row in rows]
    # Empty until the first pose, then defined; zero or near it at touchdown.
    assert remaining[0] == '' and all(cell != '' for cell in remaining[10:])
    values = [float(cell) for cell in remaining[10:]]
    assert values[0] > 10.0 and min(values) < 0.5
    # The leg flown, as plan's table numbers it: from the take-off to the landing, in order.
    legs = [int(row[header.index('mission_leg')]) for row in rows
            if row[header.index('mission_leg')]]
    planned = run([*uav_power_cmd, 'plan', str(sample / 'flight_020.plan'), '--params',
                   str(repo_root / 'config' / 'dji_matrice100.yaml'), '--json',
                   str(tmp_path / 'plan.json')])
    assert planned.returncode == 0, planned.stderr
    table = json.loads((tmp_path / 'plan.json').read_text())['legs']
    assert legs[0] == 1 and legs[-1] == len(table) and legs == sorted(legs)
    assert len(set(legs)) >= len(table) - 1  # each leg seen (a short one may be stepped over)
    # The resistance the flight's steps measure, beside the R0 in force.
    measured = [row[header.index('internal_resistance_measured_ohm')] for row in rows]
    assert any(measured) and all(0.0 < float(m) < 1.0 for m in measured if m)
    with AnyReader([bag_out]) as reader:
        topics = {c.topic for c in reader.connections}
    assert {'/mission/energy_remaining', '/endurance/return_energy',
            '/endurance/return_margin'} <= topics
    plain = tmp_path / 'plain.csv'
    done = run([*uav_power_cmd, 'replay', str(sample / 'flight_020'), '--params',
                str(repo_root / 'config' / 'dji_matrice100.yaml'), '--csv', str(plain)])
    assert done.returncode == 0, done.stderr
    with plain.open() as stream:
        assert tuple(next(csv.reader(stream))) == (REPLAY_COLUMNS + LEARNING_COLUMNS
                                                   + ENDURANCE_COLUMNS + PACK_COLUMNS)


def test_replay_with_a_bad_mission_exits_2(uav_power_cmd, repo_root, tmp_path):
    bad = tmp_path / 'bad.plan'
    bad.write_text('[]')
    out = tmp_path / 'r.csv'
    done = run([*uav_power_cmd, 'replay', str(repo_root / 'data' / 'sample' / 'flight_020'),
                '--params', str(repo_root / 'config' / 'dji_matrice100.yaml'), '--csv',
                str(out), '--mission', str(bad)])
    assert done.returncode == 2 and str(bad) in done.stderr and not out.exists()


def test_plan_costs_a_delivery_whole_and_refuses_a_fixed_wing_plan(
        uav_power_cmd, repo_root, tmp_path):
    from support.qgc_plans import at, DELIVERY, plan, TAKEOFF
    params = repo_root / 'config' / 'dji_matrice100.yaml'
    delivery = tmp_path / 'delivery.plan'
    delivery.write_text(plan(DELIVERY))
    out = tmp_path / 'd.json'
    done = run([*uav_power_cmd, 'plan', str(delivery), '--params', str(params), '--json',
                str(out), '--plot', str(tmp_path / 'd.png')])
    assert done.returncode == 0, done.stderr
    document = json.loads(out.read_text())
    assert document['distance_m'] > 180.0 + 2 * 25.0
    assert [leg['kind'] for leg in document['legs']].count('land') == 2
    wing = tmp_path / 'wing.plan'
    wing.write_text(plan([TAKEOFF, at(50, 0, 30)], vehicleType=1))
    refused = run([*uav_power_cmd, 'plan', str(wing), '--params', str(params)])
    assert refused.returncode == 2 and refused.stderr.count('\n') == 1, refused.stderr
    assert 'vehicleType 1 (fixed wing)' in refused.stderr
    forced = run([*uav_power_cmd, 'plan', str(wing), '--params', str(params),
                  '--as-multirotor'])
    assert forced.returncode == 0, forced.stderr
    assert 'note: the plan is for vehicleType 1 (fixed wing): costed as a multirotor' \
        in forced.stdout


def test_plan_prints_a_long_table_by_its_ends_and_writes_every_leg(
        uav_power_cmd, repo_root, tmp_path):
    from uav_power_estimator.cli.plan import PRINTED_ENDS, PRINTED_LEGS
    params = repo_root / 'config' / 'dji_matrice100.yaml'
    for points in (PRINTED_LEGS - 2, PRINTED_LEGS + 500):  # a take-off and a landing more
        plan = tmp_path / f'w{points}.csv'
        plan.write_text('east_m,north_m,up_m,speed_mps\n' + ''.join(
            f'{200 * (i % 2)},{10 * i + 10},30,8\n' for i in range(points)))
        out_csv, out_json = tmp_path / f'w{points}_legs.csv', tmp_path / f'w{points}.json'
        done = run([*uav_power_cmd, 'plan', str(plan), '--params', str(params),
                    '--csv', str(out_csv), '--json', str(out_json)])
        assert done.returncode == 0, done.stderr
        legs = json.loads(out_json.read_text())['legs']
        assert len(legs) == points + 2 == len(list(csv.DictReader(out_csv.open())))
        printed = [line for line in done.stdout.splitlines()
                   if line.split()[:1] and line.split()[0].isdigit()]
        more = [line for line in done.stdout.splitlines() if 'legs more' in line]
        if len(legs) <= PRINTED_LEGS:
            assert len(printed) == len(legs) and not more
        else:
            assert [int(line.split()[0]) for line in printed] == [
                *range(1, PRINTED_ENDS + 1), *range(len(legs) - PRINTED_ENDS + 1, len(legs) + 1)]
            assert more == [f' ... {len(legs) - 2 * PRINTED_ENDS} legs more: every leg is in '
                            '--json and --csv']


def test_replay_with_the_wind_learned_adds_its_columns(uav_power_cmd, repo_root, tmp_path):
    sample = repo_root / 'data' / 'sample'
    out = tmp_path / 'r.csv'
    done = run([*uav_power_cmd, 'replay', str(sample / 'flight_110'), '--params',
                str(repo_root / 'config' / 'dji_matrice100.yaml'), '--csv', str(out),
                '--param', 'learning.wind_sd_mps=5.0'], timeout=300)
    assert done.returncode == 0, done.stderr
    from uav_power_estimator.jobs.replay import WIND_COLUMNS
    with out.open() as stream:
        reader = csv.reader(stream)
        header = next(reader)
        rows = list(reader)
    assert tuple(header[-2:]) == WIND_COLUMNS and len(rows) > 1000
    # The Matrice 100's level power moves by 3 % from 2 to 10 m/s through the air: its
    # power cannot tell the wind, and the estimate is never published (docs/learning.md).
    assert all(row[-2] == row[-1] == '' for row in rows)
    # Without learning.wind_sd_mps the columns are not there.
    plain = tmp_path / 'plain.csv'
    done = run([*uav_power_cmd, 'replay', str(sample / 'flight_110'), '--params',
                str(repo_root / 'config' / 'dji_matrice100.yaml'), '--csv', str(plain)],
               timeout=300)
    assert done.returncode == 0, done.stderr
    with plain.open() as stream:
        assert not set(WIND_COLUMNS) & set(next(csv.reader(stream)))


def test_plan_flies_a_cold_pack_and_says_what_the_temperature_did(
        uav_power_cmd, repo_root, tmp_path):
    plan = repo_root / 'data' / 'sample' / 'flight_110.plan'
    params = repo_root / 'config' / 'dji_matrice100.yaml'
    documents = {}
    for temperature in ('25', '-5'):
        out = tmp_path / f'plan_{temperature}.json'
        result = subprocess.run([*uav_power_cmd, 'plan', str(plan), '--params', str(params),
                                 '--temperature', temperature, '--json', str(out)],
                                capture_output=True, text=True, check=False, timeout=300)
        assert result.returncode == 0, result.stderr
        assert f'note: the pack at {temperature} C: R0' in result.stdout
        documents[temperature] = json.loads(out.read_text())
    warm, cold = documents['25'], documents['-5']
    assert 'x1.00 from 25 C' in warm['temperature_note']
    assert cold['temperature_c'] == -5.0
    assert cold['landing_voltage_v'] < warm['landing_voltage_v']
    assert cold['usable_energy_wh'] < warm['usable_energy_wh']


def test_plan_flown_reads_the_topics_it_is_told_to(uav_power_cmd, repo_root, tmp_path):
    sample = repo_root / 'data' / 'sample' / 'flight_110'
    bag = with_a_second_pose(sample, tmp_path / 'two', '/vrpn/m100/pose')
    common = [str(sample.with_suffix('.plan')), '--params',
              str(repo_root / 'config' / 'dji_matrice100.yaml')]
    alone = run([*uav_power_cmd, 'plan', *common, '--flown', str(sample)])
    refused = run([*uav_power_cmd, 'plan', *common, '--flown', str(bag)])
    told = run([*uav_power_cmd, 'plan', *common, '--flown', str(bag),
                '--pose-topic', '/mavros/local_position/pose'])
    assert alone.returncode == 0 and told.returncode == 0, alone.stderr + told.stderr
    assert refused.returncode == 2 and '--pose-topic' in refused.stderr, refused.stderr
    flown = [line for line in alone.stdout.splitlines() if line.startswith('flown: ')]
    assert len(flown) == 1
    assert [line for line in told.stdout.splitlines() if line.startswith('flown: ')] == \
        [flown[0].replace(str(sample), str(bag))]
    without = run([*uav_power_cmd, 'plan', *common, '--pose-topic',
                   '/mavros/local_position/pose'])
    assert without.returncode == 2 and 'give --flown' in without.stderr, without.stderr
