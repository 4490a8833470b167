"""uav-power replay and fit on synthetic bags written with rosbags (both storages)."""

import csv
import hashlib
import json
import math
from pathlib import Path
import subprocess

import numpy as np
import pytest
from support.bag_copies import with_a_second_pose

from uav_power_estimator.core.coefficients import coefficients_from_airframe
from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.core.estimator import BatterySample, Estimator, VelocitySample
from uav_power_estimator.jobs.replay import (
    ENDURANCE_COLUMNS, LEARNING_COLUMNS, REPLAY_COLUMNS)
from uav_power_estimator.sources.bags.synthetic import standard_segments, write_flight
from uav_power_estimator.sources.bags.writer import write_messages

OVERRIDE = 'model.vertical_variant=continuous'


@pytest.fixture(scope='module')
def truth(repo_root):
    return load_config(repo_root / 'config' / 'paper_table1.yaml', [OVERRIDE])


@pytest.fixture(scope='module', params=['sqlite3', 'mcap'])
def flight(request, tmp_path_factory, truth):
    folder = tmp_path_factory.mktemp(request.param)
    bag = folder / 'flight'
    write_flight(bag, build_power_model(truth), standard_segments(), storage=request.param,
                 noise_w=2.0, seed=7)
    return bag


def _run(cmd, *args):
    return subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True, timeout=300)


def _digest(folder: Path) -> str:
    h = hashlib.sha256()
    for path in sorted(folder.rglob('*')):
        if path.is_file():
            h.update(path.name.encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def test_replay_csv_and_output_bag(uav_power_cmd, repo_root, flight, tmp_path, truth):
    before = _digest(flight)
    out, out_bag = tmp_path / 'replay.csv', tmp_path / 'out_bag'
    result = _run(uav_power_cmd, 'replay', flight, '--params',
                  repo_root / 'config' / 'paper_table1.yaml', '--param', OVERRIDE, '--param',
                  'battery.energy_wh=99.9', '--csv', out, '--bag-out', out_bag)
    assert result.returncode == 0, result.stderr
    assert _digest(flight) == before, 'the input bag was modified'
    with open(out, newline='', encoding='utf-8') as stream:
        rows = list(csv.reader(stream))
    assert tuple(rows[0]) == REPLAY_COLUMNS + LEARNING_COLUMNS + ENDURANCE_COLUMNS
    body = rows[1:]
    # One row per battery message, the same as the estimator fed by hand.
    estimator = Estimator(load_config(repo_root / 'config' / 'paper_table1.yaml',
                                      [OVERRIDE, 'battery.energy_wh=99.9']))
    from uav_power_estimator.sources.bags.reader import find_topics, iter_samples, open_bag
    expected = []
    with open_bag(flight) as reader:
        last = None
        for kind, sample in iter_samples(reader, find_topics(reader, flight), flight):
            if kind == 'velocity':
                last = estimator.add_velocity(sample)
            elif kind == 'battery':
                update = estimator.add_battery(sample)
                expected.append((sample.stamp_s, last.predicted_power_w,
                                 update.measured_power_w, update.time_remaining_s,
                                 update.adapted_power_w, update.power_estimate_w))
    assert len(body) == len(expected)
    for row, (stamp, predicted, measured, time_left, adapted, estimate) in zip(body, expected):
        assert float(row[0]) == stamp
        assert float(row[4]) == pytest.approx(predicted, rel=1e-12)
        assert float(row[3]) == pytest.approx(measured, rel=1e-12)
        assert float(row[5]) == pytest.approx(time_left, rel=1e-9)
        assert float(row[7]) == pytest.approx(adapted, rel=1e-12)
        assert float(row[8]) == pytest.approx(estimate, rel=1e-12)
    from rosbags.highlevel import AnyReader
    with AnyReader([out_bag]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts['/power/measured'] == len(body)
    assert counts['/endurance/time_remaining'] == len(body)
    assert counts['/endurance/range_remaining'] == len(body)
    assert counts['/power/predicted'] == counts['/mavros/local_position/velocity_local']
    assert counts['/power/adapted'] == len(body)
    assert counts['/diagnostics'] > 10
    assert counts['/mavros/local_position/pose'] > 0
    assert 'power MAPE' in result.stdout


def test_replay_undefined_cells_are_empty(uav_power_cmd, repo_root, tmp_path):
    bag = tmp_path / 'b'
    from uav_power_estimator.sources.bags.writer import battery_state, twist_stamped
    write_messages(bag, [
        ('/battery', 'sensor_msgs/msg/BatteryState', 1, battery_state(1.0, 22.0, -10.0)),
        ('/vel', 'geometry_msgs/msg/TwistStamped', 2, twist_stamped(1.05, 1, 0, 0)),
        ('/battery', 'sensor_msgs/msg/BatteryState', 3, battery_state(1.1, 22.0, float('nan')))])
    out = tmp_path / 'r.csv'
    result = _run(uav_power_cmd, 'replay', bag, '--params',
                  repo_root / 'config' / 'paper_table1.yaml', '--csv', out)
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader(open(out, encoding='utf-8')))[1:]
    assert rows[0][1:3] == ['', ''] and rows[0][4] == '' and rows[0][5] == ''
    assert rows[1][3] == '' and rows[1][5] == ''


def test_replay_takes_the_air_density_from_the_bag(uav_power_cmd, repo_root, tmp_path):
    from uav_power_estimator.sources.bags.writer import (
        battery_state, fluid_pressure, temperature, twist_stamped)
    from uav_power_estimator.core.atmosphere import air_density_kgpm3
    from uav_power_estimator.core.config import config_from_mapping, read_parameter_file
    messages = []
    for i in range(20):
        t = 1.0 + 0.1 * i
        messages += [
            ('/mavros/imu/static_pressure', 'sensor_msgs/msg/FluidPressure', 10 * i,
             fluid_pressure(t, 85000.0)),
            ('/mavros/imu/temperature_baro', 'sensor_msgs/msg/Temperature', 10 * i + 1,
             temperature(t, 35.0)),
            # A second temperature (the IMU's): the baro's is taken.
            ('/mavros/imu/temperature_imu', 'sensor_msgs/msg/Temperature', 10 * i + 2,
             temperature(t, 60.0)),
            ('/vel', 'geometry_msgs/msg/TwistStamped', 10 * i + 3, twist_stamped(t, 0, 0, 0)),
            ('/battery', 'sensor_msgs/msg/BatteryState', 10 * i + 4,
             battery_state(t + 0.01, 22.0, -10.0))]
    bag = tmp_path / 'air'
    write_messages(bag, messages)
    out = tmp_path / 'r.csv'
    params = repo_root / 'config' / 'paper_table1.yaml'
    result = _run(uav_power_cmd, 'replay', bag, '--params', params, '--csv', out)
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader(open(out, encoding='utf-8')))[1:]
    rho = air_density_kgpm3(pressure_pa=85000.0, temperature_c=35.0)
    sensed = config_from_mapping(dict(read_parameter_file(params),
                                      **{'airframe.air_density_kgpm3': rho}))
    assert float(rows[-1][4]) == pytest.approx(build_power_model(sensed).hover_power_w,
                                               rel=1e-12)
    # With the density from the file, the sensors are not used.
    result = _run(uav_power_cmd, 'replay', bag, '--params', params, '--csv', out,
                  '--param', 'environment.density_source=airframe')
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader(open(out, encoding='utf-8')))[1:]
    assert float(rows[-1][4]) == pytest.approx(
        build_power_model(load_config(params)).hover_power_w, rel=1e-12)


def _bad_file(tmp_path, content: bytes) -> Path:
    path = tmp_path / 'bad.yaml'
    path.write_bytes(content)
    return path


@pytest.mark.parametrize('case', ['missing', 'empty', 'truncated', 'corrupt', 'not_a_bag',
                                  'unknown_storage', 'bad_params', 'unreadable_params',
                                  'bad_param_value', 'unknown_param', 'bag_out_exists'])
def test_replay_errors(uav_power_cmd, repo_root, flight, tmp_path, case):
    params = repo_root / 'config' / 'paper_table1.yaml'
    bag, extra = flight, []
    if case == 'missing':
        bag = tmp_path / 'nope'
    elif case == 'empty':
        bag = tmp_path / 'empty'
        bag.mkdir()
    elif case in ('truncated', 'corrupt'):
        import shutil
        bag = tmp_path / 'copy'
        shutil.copytree(flight, bag)
        data = next(p for p in bag.iterdir() if p.suffix in ('.db3', '.mcap'))
        content = data.read_bytes()
        data.write_bytes(content[:len(content) // 4] if case == 'truncated'
                         else b'\x13' * len(content))
    elif case == 'unknown_storage':
        import shutil
        bag = tmp_path / 'copy'
        shutil.copytree(flight, bag)
        meta = bag / 'metadata.yaml'
        text = meta.read_text()
        assert 'storage_identifier: ' in text
        meta.write_text(text.replace('storage_identifier: mcap', 'storage_identifier: parquet')
                        .replace('storage_identifier: sqlite3', 'storage_identifier: parquet'))
    elif case == 'not_a_bag':
        bag = tmp_path / 'file.txt'
        bag.write_text('hello')
    elif case == 'bad_params':
        params = _bad_file(tmp_path, b'/**:\n  ros__parameters: [1\n')
    elif case == 'unreadable_params':
        params = tmp_path / 'none.yaml'
    elif case == 'bad_param_value':
        extra = ['--param', 'airframe.rotors=-1']
    elif case == 'unknown_param':
        extra = ['--param', 'airframe.propellers=4']
    elif case == 'bag_out_exists':
        (tmp_path / 'exists').mkdir()
        extra = ['--bag-out', tmp_path / 'exists']
    out = tmp_path / 'out.csv'
    before = set(tmp_path.iterdir())
    result = _run(uav_power_cmd, 'replay', bag, '--params', params, *extra, '--csv', out)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'error' in lines[0], result.stderr
    assert 'Traceback' not in result.stderr
    assert not out.exists()
    assert set(tmp_path.iterdir()) == before


def test_fit_recovers_the_coefficients(uav_power_cmd, repo_root, flight, tmp_path, truth):
    out, report = tmp_path / 'fitted.yaml', tmp_path / 'report.json'
    plots = tmp_path / 'plots'
    result = _run(uav_power_cmd, 'fit', flight, '--params',
                  repo_root / 'config' / 'paper_table1.yaml', '--param', OVERRIDE,
                  '--out', out, '--report', report, '--plots', plots)
    assert result.returncode == 0, result.stderr
    data = json.loads(report.read_text())
    exact = coefficients_from_airframe(truth.airframe)
    for regime, names in (('forward', ('c1', 'c2', 'c3', 'c4', 'c5')),
                          ('ascent', ('c6', 'c7', 'c8', 'c9')),
                          ('descent', ('c6', 'c7', 'c8', 'c9'))):
        fit = data['regimes'][regime]['proposed']
        assert fit['fitted'], fit['reason']
        for name in names:
            # Tolerance: four standard errors of the least-squares estimate (the data, not
            # the test, decide how well each coefficient is identified).
            true, got = getattr(exact, name), fit['coefficients'][name]
            error = fit['standard_errors'][name]
            assert abs(got - true) <= 4 * error, (regime, name, got, true, error)
        for model in ('proposed', 'liu2017', 'constant'):
            entry = data['regimes'][regime][model]
            for key in ('n_samples', 'coefficients', 'mae_w', 'rmse_w', 'mape_pct',
                        'binned_mae_w', 'binned_rmse_w'):
                assert key in entry
        assert data['regimes'][regime]['proposed']['rmse_w'] < \
            data['regimes'][regime]['constant']['rmse_w']
    assert set(data['optimal_speeds']) == {'forward', 'ascent', 'descent'}
    # The fitted model predicts within 1 % of the truth over the fitted speed ranges.
    fitted = load_config(out)
    assert fitted.fitted is not None
    model, reference = build_power_model(fitted), build_power_model(truth)
    for h, v in ([(s, 0.0) for s in np.linspace(0, 14, 29)]
                 + [(0.0, s) for s in np.linspace(0.1, 4, 20)]
                 + [(0.0, -s) for s in np.linspace(0.1, 2.5, 13)]):
        assert model.power(h, v)[0] == pytest.approx(reference.power(h, v)[0], rel=0.01)
    names = {p.name for p in plots.iterdir()}
    assert {'fig11_forward.png', 'fig9_forward.png', 'timeseries_flight.png'} <= names


def test_fit_keeps_base_for_a_regime_without_data(uav_power_cmd, repo_root, tmp_path, truth):
    bag = tmp_path / 'level_only'
    segments = standard_segments(ascent=(1.0,), descent=(1.0,), seconds=20.0)
    write_flight(bag, build_power_model(truth), segments, noise_w=2.0)
    out, report = tmp_path / 'f.yaml', tmp_path / 'r.json'
    result = _run(uav_power_cmd, 'fit', bag, '--params',
                  repo_root / 'config' / 'paper_table1.yaml', '--param', OVERRIDE,
                  '--write', 'regimes', '--out', out, '--report', report)
    assert result.returncode == 0, result.stderr
    data = json.loads(report.read_text())
    ascent = data['regimes']['ascent']['proposed']
    assert not ascent['fitted'] and 'populated bins' in ascent['reason']
    base = coefficients_from_airframe(truth.airframe.with_payload(0.0))
    fitted = load_config(out)
    assert fitted.fitted.ascent.c8 == pytest.approx(base.c8)
    assert 'not fitted' in result.stdout


def test_fitted_file_loads_in_the_node(repo_root, flight, tmp_path, uav_power_cmd,
                                       processes):
    import signal
    import sys
    out = tmp_path / 'fitted.yaml'
    result = _run(uav_power_cmd, 'fit', flight, '--params',
                  repo_root / 'config' / 'paper_table1.yaml', '--out', out)
    assert result.returncode == 0, result.stderr
    # The processes fixture gives the node the default SIGINT: a suite run in the
    # background of a shell would hand it SIGINT ignored, and the node would never stop.
    node = processes.start_node([Path(sys.executable).parent / 'power_estimator',
                                 '--ros-args', '--params-file', out])
    node.send_signal(signal.SIGINT)
    assert node.wait(timeout=30) == 0, processes.report(node)


def test_fit_errors(uav_power_cmd, repo_root, tmp_path):
    out = tmp_path / 'f.yaml'
    result = _run(uav_power_cmd, 'fit', tmp_path / 'nope', '--params',
                  repo_root / 'config' / 'paper_table1.yaml', '--out', out)
    assert result.returncode == 2 and 'no such bag' in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not out.exists()


def test_replay_matches_estimator_math():
    """A NaN-free sanity check of the numbers the CSV is compared against."""
    assert math.isclose(BatterySample(1.0, 20.0, -5.0).voltage_v * 5.0, 100.0)
    assert VelocitySample(1.0, 3.0, 4.0, 0.0).x == 3.0


def test_fit_on_a_subset_matches_the_full_fit(flight, repo_root, tmp_path, uav_power_cmd):
    reports = {}
    for cap in ('0', '2000'):
        report = tmp_path / f'r{cap}.json'
        result = _run(uav_power_cmd, 'fit', flight, '--params',
                      repo_root / 'config' / 'paper_table1.yaml', '--param', OVERRIDE,
                      '--max-fit-samples', cap, '--out', tmp_path / f'f{cap}.yaml',
                      '--report', report)
        assert result.returncode == 0, result.stderr
        reports[cap] = json.loads(report.read_text())
    for regime in ('forward', 'ascent', 'descent', 'generic'):
        full = reports['0']['regimes'][regime]['proposed']
        part = reports['2000']['regimes'][regime]['proposed']
        # Metrics are on all samples in both; the subset fit is as good to 2 %.
        assert part['n_samples'] == full['n_samples']
        assert part['rmse_w'] == pytest.approx(full['rmse_w'], rel=0.02)
    bad = _run(uav_power_cmd, 'fit', flight, '--params',
               repo_root / 'config' / 'paper_table1.yaml', '--max-fit-samples', '-1',
               '--out', tmp_path / 'bad.yaml')
    assert bad.returncode == 2 and '--max-fit-samples' in bad.stderr


@pytest.mark.slow
def test_descent_fit_stays_valid_over_its_data(repo_root, tmp_path):
    """
    Regression: a descent fit whose thrust (L) turned negative inside the data is refitted.

    From the physical start of dji_matrice100_base.yaml, the least squares on this
    synthetic hour put C8 v^2 above C7 at 2.5 m/s; the descent fit was then dropped.
    It is now solved again with C8 = u C7 / v_max^2, u <= 0.98.
    """
    from uav_power_estimator.sources.flights import read_flight
    from uav_power_estimator.core.calibration import start_coefficients
    from uav_power_estimator.core.dataset import classify
    from uav_power_estimator.core.fitting import FitOptions, fit_vertical
    from uav_power_estimator.core.regimes import regime_samples
    from uav_power_estimator.core.selection import SampleSelection, select_for_fit
    fitted_config = load_config(repo_root / 'config' / 'dji_matrice100.yaml')
    bag = tmp_path / 'hour'
    lap = standard_segments()
    write_flight(bag, build_power_model(fitted_config), lap * 5, pose=False)
    flight = read_flight(bag, fitted_config)
    samples = select_for_fit(flight.samples,
                             hover_power_w=build_power_model(fitted_config).hover_power_w,
                             selection=SampleSelection()).samples
    base = load_config(repo_root / 'config' / 'dji_matrice100_base.yaml')
    descent = regime_samples(samples, classify(samples))['descent']
    result = fit_vertical(descent, start_coefficients(base),
                          FitOptions(variant=base.vertical_variant, max_samples=8000),
                          descent=True)
    assert result.coefficients is not None, result.reason
    top = float(np.max(np.abs(descent.vertical_speed_mps)))
    c = result.coefficients
    assert c.c8 * top ** 2 < c.c7


def test_replay_of_a_ground_run_says_it_has_no_figure_in_the_air(
        uav_power_cmd, repo_root, tmp_path, truth):
    from uav_power_estimator.sources.bags.synthetic import Segment
    bag = tmp_path / 'ground'
    write_flight(bag, build_power_model(truth), [Segment(20.0, ground=True)], storage='mcap')
    result = _run(uav_power_cmd, 'replay', bag, '--params',
                  repo_root / 'config' / 'paper_table1.yaml', '--csv', tmp_path / 'r.csv')
    assert result.returncode == 0, result.stderr
    assert 'in the air (0 rows' in result.stdout
    assert 'none, so no power MAPE and no energy error' in result.stdout
    assert 'nan' not in result.stdout


def test_a_bag_of_several_poses_replays_and_names_its_pose_where_one_is_read(
        repo_root, tmp_path, uav_power_cmd):
    """A motion-capture pose beside mavros's: replay reads the pose with a plan only."""
    from uav_power_estimator.core.config import read_parameter_file, config_from_mapping
    from uav_power_estimator.core.mission.plan import read_mission
    from uav_power_estimator.jobs.replay import replay_bag
    from uav_power_estimator.sources.bags.reader import BagError
    sample = repo_root / 'data' / 'sample' / 'flight_110'
    plan = sample.with_suffix('.plan')
    bag = with_a_second_pose(sample, tmp_path / 'two_poses', '/vrpn/m100/pose')
    config = config_from_mapping(read_parameter_file(repo_root / 'config' /
                                                     'dji_matrice100.yaml'))
    # Without a plan no height is read: the same CSV as from the bag of one pose.
    replay_bag(sample, config, tmp_path / 'one.csv')
    replay_bag(bag, config, tmp_path / 'two.csv')
    assert (tmp_path / 'two.csv').read_bytes() == (tmp_path / 'one.csv').read_bytes()
    # With a plan the pose is read, so it must be named, and then it is the same again.
    mission = read_mission(plan)
    with pytest.raises(BagError, match='several geometry_msgs/msg/PoseStamped.*--pose-topic'):
        replay_bag(bag, config, tmp_path / 'refused.csv', mission=mission)
    assert not (tmp_path / 'refused.csv').exists()
    replay_bag(sample, config, tmp_path / 'one_plan.csv', mission=mission)
    result = _run(uav_power_cmd, 'replay', bag, '--params',
                  repo_root / 'config' / 'dji_matrice100.yaml', '--mission', plan,
                  '--pose-topic', '/mavros/local_position/pose',
                  '--csv', tmp_path / 'two_plan.csv')
    assert result.returncode == 0, result.stderr
    assert (tmp_path / 'two_plan.csv').read_bytes() == (tmp_path / 'one_plan.csv').read_bytes()
    # Mavros's setpoints beside its local position: mavros's local position is the pose.
    setpoint = with_a_second_pose(sample, tmp_path / 'setpoint',
                                  '/mavros/setpoint_position/local')
    replay_bag(setpoint, config, tmp_path / 'setpoint_plan.csv', mission=mission)
    assert (tmp_path / 'setpoint_plan.csv').read_bytes() == \
        (tmp_path / 'one_plan.csv').read_bytes()
