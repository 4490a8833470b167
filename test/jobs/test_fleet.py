"""uav-power fleet: the report's arithmetic, and one answer serially, in processes, on Dask."""

import csv
import json
import math
from pathlib import Path
import subprocess

import numpy as np
import pytest
from support.shared_logs import shared_log

from uav_power_estimator.cli.common import UsageError
from uav_power_estimator.cli.fleet import expand_flights
from uav_power_estimator.core.battery_resistance import internal_resistance_ohm
from uav_power_estimator.core.config import build_power_model, load_config, read_parameter_file
from uav_power_estimator.core.dataset import AlignedFlight
from uav_power_estimator.core.fleet_report import (
    flag_flights, flag_resistance, flight_figures, likely_reason, model_figures, ModelFigures,
    robust_z)
from uav_power_estimator.core.selection import SampleSelection
from uav_power_estimator.jobs.fleet import dask_batch, Engine, FleetJob, MAX_BATCH
from uav_power_estimator.sources.bags.synthetic import Segment, write_flight
from uav_power_estimator.sources.logs.synthetic import (
    dataflash_flight, DF_TYPES, write_dataflash_bin, write_dataflash_text)

REPO = Path(__file__).resolve().parents[2]
TABLE1 = REPO / 'config' / 'paper_table1.yaml'
OVERRIDE = 'model.vertical_variant=continuous'


def _air(stamps, h, v, power):
    n = len(stamps)
    return AlignedFlight(np.asarray(stamps, float), np.asarray(h, float),
                         np.asarray(v, float), np.asarray(power, float), np.full(n, 20.0),
                         np.full(n, 20.0))


def test_flight_figures_integrate_only_over_flight_intervals():
    # 0..10 s at 1 Hz, then a 60 s gap (landed and took off again), then 10 s more.
    stamps = list(range(11)) + [70 + i for i in range(11)]
    air = _air(stamps, [5.0] * 22, [0.0] * 22, [360.0] * 22)
    figures = flight_figures(air)
    assert figures.airborne_s == pytest.approx(20.0)
    assert figures.distance_m == pytest.approx(100.0)
    assert figures.energy_wh == pytest.approx(2.0)
    assert figures.wh_per_km == pytest.approx(20.0)
    assert figures.mean_power_w == pytest.approx(360.0)


def test_model_figures_bias_by_regime():
    # 60 s of hover then 60 s of forward flight; the flight draws 10 % more in forward.
    t = np.arange(120.0)
    h = np.where(t < 60, 0.0, 8.0)
    predicted = np.where(t < 60, 400.0, 500.0)
    measured = np.where(t < 60, 400.0, 550.0)
    fit = model_figures(_air(t, h, np.zeros(120), measured), predicted)
    assert fit.hover_bias_pct == pytest.approx(0.0, abs=1e-9)
    assert fit.forward_bias_pct == pytest.approx(10.0, abs=0.2)
    assert 0.0 < fit.energy_bias_pct < 10.0
    assert fit.power_mape_pct == pytest.approx(100 * (50 / 550) * 60 / 120, rel=0.02)


def test_robust_z_and_the_flag_rule():
    # The fleet: biases spread evenly over -3..3 % (energy) and -2..4 % (forward).
    normal = [ModelFigures(5.0, b, math.nan, f) for b, f in
              zip(np.linspace(-3.0, 3.0, 40), np.linspace(4.0, -2.0, 40))]
    windy = ModelFigures(9.0, 3.0, math.nan, 25.0)  # the whole flight dilutes it: 3 %
    z, which, flagged = flag_flights(normal + [windy], k=3.0)
    assert flagged[-1] and which[-1] == 'forward' and z[-1] > 3.0
    assert not any(flagged[:-1])
    assert np.all(np.isnan(robust_z([1.0, 1.0, 1.0, 1.0])))  # no spread: no z


def test_internal_resistance_from_the_sag_under_load():
    # A pack emptying (its open-circuit voltage falls) while the current grows and swings.
    t = np.arange(0.0, 600.0, 0.1)
    rng = np.random.default_rng(3)
    current = 12.0 + 0.01 * t + 4.0 * np.sin(0.7 * t) + rng.normal(0.0, 0.3, t.size)
    voltage = 25.0 - 0.004 * t - 0.06 * current + rng.normal(0.0, 0.005, t.size)
    assert internal_resistance_ohm(t, voltage, current) == pytest.approx(0.06, rel=0.02)
    # A straight line through every sample takes the pack's emptying for sag.
    slope = -np.polyfit(current, voltage, 1)[0]
    assert slope > 0.08
    # A current that hardly varies tells nothing; nor do a few samples.
    steady = np.full(t.size, 15.0) + rng.normal(0.0, 0.05, t.size)
    assert math.isnan(internal_resistance_ohm(t, voltage, steady))
    assert math.isnan(internal_resistance_ohm(t[:3], voltage[:3], current[:3]))


def test_the_battery_rule_flags_only_a_pack_that_sags_more():
    z, flagged = flag_resistance([50.0, 52.0, 49.0, 51.0, 50.0, 30.0, 90.0, math.nan])
    assert flagged.tolist() == [False] * 5 + [False, True, False]  # a low one is no fault
    assert z[6] > 3.0 and z[5] < -3.0 and math.isnan(z[7])
    # The floor: near-identical packs are not flagged for a milliohm.
    assert not flag_resistance([50.0, 50.0, 50.0, 50.0, 52.0])[1].any()


def test_likely_reason_tells_the_air_from_the_weight():
    wind = likely_reason(ModelFigures(9, 6.0, 1.0, 14.0), 'forward', 0.5, 1.0)
    assert 'wind or drag' in wind
    heavy = likely_reason(ModelFigures(9, 10.0, 11.0, 10.0), 'energy', 0.5, 1.0)
    assert 'weight or propulsion' in heavy
    light = likely_reason(ModelFigures(9, -8.0, -10.0, -8.0), 'hover', 0.0, 0.0)
    assert 'lighter' in light
    nothing = likely_reason(ModelFigures(9, 8.0, math.nan, math.nan), 'energy', 0.0, 0.0)
    assert 'too little' in nothing


# --- the command -------------------------------------------------------------------------


def _segments(i):
    """Return flight ``i``: take-off, hover, two cruise speeds (by flight), hover, landing."""
    return [Segment(5.0, ground=True), Segment(20.0, vertical_mps=1.0 + 0.2 * (i % 3)),
            Segment(40.0), Segment(30.0, horizontal_mps=6.0 + i % 4),
            Segment(30.0, horizontal_mps=10.0 + i % 3), Segment(30.0),
            Segment(20.0, vertical_mps=-1.0), Segment(5.0, ground=True)]


#: The packs' internal resistance in the fleet, ohm: flight 5 flies a worn pack.
PACK_OHM, WORN_PACK_OHM = 0.05, 0.12


@pytest.fixture(scope='module')
def fleet(tmp_path_factory):
    """
    Eight flights of one airframe, one of them in a wind (more drag), and a broken one.

    Two packs take turns (``PACK_A``, ``PACK_B``), and the windy flight flies a worn one
    (``PACK_C``, :data:`WORN_PACK_OHM`); each pack's voltage falls as it empties.
    """
    folder = tmp_path_factory.mktemp('fleet')
    truth = load_config(TABLE1, [OVERRIDE])
    windy = load_config(TABLE1, [OVERRIDE,
                                 'airframe.fuselage_flat_plate_area_horizontal_m2=0.03'])
    for i in range(8):
        model = build_power_model(windy if i == 5 else truth)
        pack = 'PACK_C' if i == 5 else f'PACK_{"AB"[i % 2]}'
        write_flight(folder / f'flight_{i:02d}', model, _segments(i), storage='mcap',
                     noise_w=3.0, seed=i, start_s=1_700_000_000.0 + 86400.0 * i,
                     custom_data={'battery_id': pack}, voltage_fall_v_per_s=0.004,
                     internal_resistance_ohm=WORN_PACK_OHM if i == 5 else PACK_OHM)
    (folder / 'broken.ulg').write_bytes(b'ULog\x01\x12\x35\x01' + bytes(100))
    return folder


def _run(cmd, *args, timeout=600):
    return subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def _outputs(folder: Path):
    return ((folder / 'fitted.yaml').read_text(), (folder / 'flights.csv').read_text(),
            json.loads((folder / 'fit_report.json').read_text()))


def test_fleet_reports_flags_and_lists_failures(fleet, uav_power_cmd, tmp_path):
    out = tmp_path / 'serial'
    done = _run(uav_power_cmd, 'fleet', fleet, '--params', TABLE1, '--param', OVERRIDE,
                '--write', 'generic', '--min-height', 3, '--out', out)
    assert done.returncode == 1, done.stderr  # one flight failed, the rest reported
    assert f'failed: {fleet / "broken.ulg"}:' in done.stderr
    failed = next(line for line in done.stderr.splitlines() if line.startswith('failed: '))
    assert failed.count(str(fleet / 'broken.ulg')) == 1, failed  # the file named once
    import re
    assert re.search(r'wall time: map [0-9.]+ s, reduce [0-9.]+ s, outputs [0-9.]+ s',
                     done.stderr), done.stderr
    assert re.search(r'client CPU time: map [0-9.]+ s, reduce [0-9.]+ s, outputs [0-9.]+ s; '
                     r'in all [0-9.]+ s', done.stderr), done.stderr
    assert 'fleet: 9 flights, 8 read, 1 failed' in done.stdout
    assert 'flagged: flight_05 (forward bias' in done.stdout, done.stdout
    assert 'wind or drag' in done.stdout
    rows = list(csv.DictReader((out / 'flights.csv').open()))
    assert [row['name'] for row in rows] == [f'flight_{i:02d}' for i in range(8)]
    assert [row['flagged'] for row in rows].count('True') == 1
    assert rows[3]['date'] == '2023-11-17'
    for row in rows:
        assert float(row['airborne_s']) > 100.0 and float(row['energy_wh']) > 0.0
        assert float(row['power_mape_pct']) < (20.0 if row['name'] == 'flight_05' else 2.0)
    import pyarrow.parquet as pq
    table = pq.read_table(out / 'flights.parquet')
    assert table.column_names == list(rows[0]) and table.num_rows == 8
    assert table.column('energy_wh').to_pylist() == pytest.approx(
        [float(row['energy_wh']) for row in rows])
    report = json.loads((out / 'fit_report.json').read_text())
    assert report['fleet']['failed'][0]['path'] == str(fleet / 'broken.ulg')
    assert report['fleet']['summary']['flagged'] == 1
    assert (out / 'plots' / 'energy_bias_by_date.png').stat().st_size > 1000
    assert not (out / '.fleet_samples').exists()
    # Each pack's internal resistance, and the worn one flagged.
    for row in rows:
        worn = row['name'] == 'flight_05'
        assert float(row['battery_resistance_mohm']) == pytest.approx(
            1000 * (WORN_PACK_OHM if worn else PACK_OHM), rel=0.03), row['name']
        assert row['battery_flagged'] == str(worn) and row['battery'] == (
            'PACK_C' if worn else f'PACK_{"AB"[int(row["name"][-1]) % 2]}')
    assert 'battery flagged: flight_05, PACK_C: internal resistance 120 mOhm against the ' \
        'median 50 mOhm of the fleet' in done.stdout, done.stdout
    # The flight that drew more flew that pack: its likely reason says so.
    assert 'and its pack sags more than the median pack (120 mOhm)' in rows[5]['likely_reason']
    assert not rows[5]['likely_reason'].startswith('and')
    summary = report['fleet']['summary']
    assert summary['battery_flagged'] == 1
    assert summary['battery_resistance_mohm_by_battery']['PACK_C']['flights'] == 1
    assert summary['battery_resistance_mohm_by_battery']['PACK_A']['median'] == \
        pytest.approx(1000 * PACK_OHM, rel=0.03)
    assert (out / 'plots' / 'battery_resistance_by_date.png').stat().st_size > 1000
    # The fleet fit recovers the airframe's hover power (the truth's, within 2 %).
    truth = build_power_model(load_config(TABLE1, [OVERRIDE])).hover_power_w
    assert report['fleet']['summary']['hover_power_w'] == pytest.approx(truth, rel=0.02)


def test_serial_processes_and_dask_give_the_same_answer(fleet, uav_power_cmd, tmp_path):
    common = ['--params', TABLE1, '--param', OVERRIDE, '--write', 'generic',
              '--min-height', 3]
    flights = sorted(str(p) for p in fleet.glob('flight_*'))
    serial = _run(uav_power_cmd, 'fleet', *flights, *common, '--out', tmp_path / 'a')
    assert serial.returncode == 0, serial.stderr
    pool = _run(uav_power_cmd, 'fleet', *flights, *common, '--out', tmp_path / 'b',
                '--jobs', 2)
    assert pool.returncode == 0, pool.stderr
    from dask.distributed import LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host='127.0.0.1',
                      dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith('tcp://127.0.0.1:')
        dask = _run(uav_power_cmd, 'fleet', *flights, *common, '--out', tmp_path / 'c',
                    '--scheduler', cluster.scheduler_address)
        # A fleet this small is a flight a task; in batches (of 3 here) the same outcomes.
        assert dask_batch(len(flights), 2) == 1
        job = FleetJob(read_parameter_file(TABLE1), (OVERRIDE,), str(TABLE1),
                       SampleSelection(min_height_m=3.0))
        with Engine(scheduler=cluster.scheduler_address, batch=3) as engine:
            batched = sorted(engine.flights(flights, job), key=lambda o: o.index)
    with Engine() as engine:
        alone = list(engine.flights(flights, job))
    assert [(o.index, o.size, o.figures) for o in batched] == \
        [(o.index, o.size, o.figures) for o in alone]
    assert all(np.array_equal(b.selected.measured_power_w, a.selected.measured_power_w)
               for b, a in zip(batched, alone))
    assert dask.returncode == 0, dask.stderr
    assert _outputs(tmp_path / 'a') == _outputs(tmp_path / 'b') == _outputs(tmp_path / 'c')


def test_dask_batches_cut_a_fleet_into_a_few_tasks_a_worker():
    assert dask_batch(9, 2) == 1
    assert dask_batch(172, 2) == 6  # the CMU fleet: 29 tasks
    assert dask_batch(10_000, 2) == MAX_BATCH
    assert dask_batch(10_000, 400) == 2
    assert dask_batch(0, 0) == 1


def test_a_bag_with_damaged_metadata_is_listed_with_its_path_once(uav_power_cmd, repo_root,
                                                                  tmp_path):
    import shutil
    sample = repo_root / 'data' / 'sample' / 'flight_110'
    damaged = tmp_path / 'damaged'
    shutil.copytree(sample, damaged)
    (damaged / 'metadata.yaml').write_bytes(b'rosbag2_\xff\xfe: [')
    done = _run(uav_power_cmd, 'fleet', damaged, sample, '--params',
                repo_root / 'config' / 'dji_matrice100_base.yaml', '--out', tmp_path / 'out')
    assert done.returncode == 1, done.stderr  # the damaged bag failed, the sample went on
    failed = [line for line in done.stderr.splitlines() if line.startswith('failed: ')]
    assert len(failed) == 1 and failed[0].startswith(f'failed: {damaged}/metadata.yaml: ')
    assert failed[0].count(str(damaged)) == 1, failed[0]
    assert 'fleet: 2 flights, 1 read, 1 failed' in done.stdout


def test_a_damaged_plan_beside_a_flight_fails_that_flight_and_the_fleet_goes_on(
        uav_power_cmd, repo_root, tmp_path):
    import shutil
    sample = repo_root / 'data' / 'sample'
    for number in (20, 110):
        shutil.copytree(sample / f'flight_{number:03d}', tmp_path / f'flight_{number:03d}')
    (tmp_path / 'flight_020.plan').write_text('{"fileType": "Plan", "mission": ')
    done = _run(uav_power_cmd, 'fleet', tmp_path / 'flight_020', tmp_path / 'flight_110',
                '--params', repo_root / 'config' / 'dji_matrice100_base.yaml', '--out',
                tmp_path / 'out')
    assert done.returncode == 1, done.stderr
    failed = [line for line in done.stderr.splitlines() if line.startswith('failed: ')]
    assert len(failed) == 1 and 'flight_020.plan: not JSON' in failed[0], failed
    assert 'fleet: 2 flights, 1 read, 1 failed' in done.stdout


def test_expand_flights(fleet, tmp_path):
    found = expand_flights([str(fleet)])
    names = ['broken.ulg'] + [f'flight_{i:02d}' for i in range(8)]
    assert [Path(f).name for f in found] == names
    pattern = expand_flights([str(fleet / 'flight_0[12]'), str(fleet / 'flight_01')])
    assert [Path(f).name for f in pattern] == ['flight_01', 'flight_02']
    with pytest.raises(UsageError, match='matches nothing'):
        expand_flights([str(fleet / 'nope_*')])
    (tmp_path / 'empty').mkdir()
    with pytest.raises(UsageError, match='no bag or flight log'):
        expand_flights([str(tmp_path / 'empty')])


def test_an_unreachable_scheduler_is_one_line_and_leaves_nothing(fleet, uav_power_cmd,
                                                                 tmp_path):
    import os
    out = tmp_path / 'out'
    env = dict(os.environ, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT='2s')
    done = subprocess.run([*uav_power_cmd, 'fleet', str(fleet / 'flight_00'), '--params',
                           str(TABLE1), '--out', str(out), '--scheduler', 'tcp://127.0.0.1:9'],
                          capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and 'tcp://127.0.0.1:9' in lines[0], done.stderr
    assert not out.exists()


def test_a_worker_writes_to_the_store_only_where_it_finds_its_token(fleet, tmp_path):
    from uav_power_estimator.jobs.fleet import FleetJob, map_flight, SampleStore
    store = SampleStore(tmp_path / 'store')
    assert SampleStore(tmp_path / 'store').token == store.token  # reopened: same token
    job = FleetJob(read_parameter_file(TABLE1), (OVERRIDE,), str(TABLE1),
                   SampleSelection(min_height_m=3.0))
    path = str(fleet / 'flight_00')
    here = map_flight(0, path, job, str(store.folder), store.token)
    assert here.selected is None and here.size > 0  # written by the worker itself
    stored = store.get(0)
    assert len(stored) == here.size
    # A worker elsewhere (another machine: no such folder, or another store) sends them back.
    for folder, token in ((str(tmp_path / 'elsewhere'), store.token),
                          (str(store.folder), 'another')):
        assert not SampleStore.reachable(folder, token)
        back = map_flight(1, path, job, folder, token)
        assert back.selected is not None and len(back.selected) == here.size
        assert np.array_equal(back.selected.measured_power_w, stored.measured_power_w)
    assert not (store.folder / 'flight_0000001.npy').exists()


def _pools_after_scipy():
    import scipy.linalg  # noqa: F401  (loads scipy's OpenBLAS)
    from threadpoolctl import threadpool_info
    return threadpool_info()


def test_local_workers_run_one_blas_thread(tmp_path):
    from concurrent.futures import ProcessPoolExecutor
    from uav_power_estimator.jobs.fleet import one_blas_thread
    from threadpoolctl import threadpool_info
    with ProcessPoolExecutor(max_workers=1, initializer=one_blas_thread) as pool:
        before = pool.submit(threadpool_info).result()
        assert before and all(pool_['num_threads'] == 1 for pool_ in before)
        # A library loaded later (scipy's own OpenBLAS) starts with one thread too.
        after = pool.submit(_pools_after_scipy).result()
        assert len(after) >= len(before)
        assert all(pool_['num_threads'] == 1 for pool_ in after), after


def test_the_store_gathers_every_kth_sample_of_each_flight_in_order(tmp_path):
    from uav_power_estimator.jobs.fleet import SampleStore
    store = SampleStore(tmp_path / 'store')
    flights = {3: _air(np.arange(5.0), np.ones(5), np.zeros(5), 100.0 + np.arange(5.0)),
               1: _air(10.0 + np.arange(4.0), np.ones(4), np.zeros(4), 200.0 + np.arange(4.0))}
    for index, air in flights.items():
        store.put(index, air)
    together = store.gather({1: 4, 3: 5}, every=2)
    assert together.stamp_s.tolist() == [10.0, 12.0, 0.0, 2.0, 4.0]
    assert together.measured_power_w.tolist() == [200.0, 202.0, 100.0, 102.0, 104.0]
    with pytest.raises(RuntimeError, match='flight 3 holds'):
        store.gather({3: 7})


def _one_log_fleet(uav_power_cmd, log: Path, mass_kg: float, out: Path):
    """Run ``fleet`` and ``fit`` on one log (the base file, that mass); return its row."""
    common = ['--params', REPO / 'config' / 'dji_matrice100_base.yaml', '--param',
              f'airframe.mass_kg={mass_kg}', '--write', 'generic', '--min-height', 2]
    fleet = _run(uav_power_cmd, 'fleet', log, *common, '--out', out / 'fleet')
    assert fleet.returncode == 0, fleet.stderr
    assert 'fleet: 1 flights, 1 read, 0 failed' in fleet.stdout
    fit = _run(uav_power_cmd, 'fit', log, *common, '--out', out / 'fit.yaml')
    assert fit.returncode == 0, fit.stderr
    assert read_parameter_file(out / 'fleet' / 'fitted.yaml') == \
        read_parameter_file(out / 'fit.yaml')
    rows = list(csv.DictReader((out / 'fleet' / 'flights.csv').open()))
    assert [row['name'] for row in rows] == [log.name]
    return rows[0]


def test_a_real_ulog_in_the_fleet_fits_as_uav_power_fit_does(uav_power_cmd, tmp_path):
    """A flight log (the shipped PX4 ULog, MIT) is a fleet's flight like a bag."""
    log = REPO / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg'
    assert float(_one_log_fleet(uav_power_cmd, log, 4.5, tmp_path)['energy_wh']) > 1.0


def test_dataflash_logs_in_the_fleet_fit_as_uav_power_fit_does(uav_power_cmd, tmp_path):
    """Binary and text DataFlash logs are a fleet's flights; a damaged one is listed."""
    truth = load_config(TABLE1, [OVERRIDE])
    model = build_power_model(truth)
    logs = []
    for i in range(4):
        writer, suffix = ((write_dataflash_bin, 'bin') if i % 2 == 0
                          else (write_dataflash_text, 'log'))
        logs.append(writer(tmp_path / f'copter_{i}.{suffix}', DF_TYPES,
                           dataflash_flight(model, _segments(i), seed=i)))
    damaged = tmp_path / 'damaged.bin'
    damaged.write_bytes(logs[0].read_bytes()[:40])
    common = ['--params', TABLE1, '--param', OVERRIDE, '--write', 'generic',
              '--min-height', 3]
    fleet = _run(uav_power_cmd, 'fleet', *logs, damaged, *common, '--out', tmp_path / 'fleet')
    assert fleet.returncode == 1, fleet.stderr  # the damaged log failed, the rest went on
    assert 'fleet: 5 flights, 4 read, 1 failed' in fleet.stdout, fleet.stdout
    assert f'failed: {damaged}:' in fleet.stderr
    fit = _run(uav_power_cmd, 'fit', *logs, *common, '--out', tmp_path / 'fit.yaml')
    assert fit.returncode == 0, fit.stderr
    assert read_parameter_file(tmp_path / 'fleet' / 'fitted.yaml') == \
        read_parameter_file(tmp_path / 'fit.yaml')
    rows = list(csv.DictReader((tmp_path / 'fleet' / 'flights.csv').open()))
    assert [row['name'] for row in rows] == [path.name for path in logs]
    assert all(float(row['power_mape_pct']) < 2.0 for row in rows)
    report = json.loads((tmp_path / 'fleet' / 'fit_report.json').read_text())
    hover_w = report['fleet']['summary']['hover_power_w']
    assert hover_w == pytest.approx(model.hover_power_w, rel=0.02)


def test_a_real_dataflash_log_in_the_fleet_fits_as_fit_does(uav_power_cmd, tmp_path):
    """The real ArduCopter 3.1 log (GPL-3.0, not shipped: skipped when absent)."""
    row = _one_log_fleet(uav_power_cmd, shared_log('arducopter31_quad_cruise.log'), 1.5,
                         tmp_path)
    assert float(row['airborne_s']) > 60.0 and float(row['energy_wh']) > 5.0


def test_a_fleet_that_never_hovers_says_so_in_its_summary(uav_power_cmd, tmp_path):
    """With no hover sample in any flight, the hover power has no spread to print."""
    model = build_power_model(load_config(TABLE1, [OVERRIDE]))
    for i in range(3):
        write_flight(tmp_path / f'flight_{i}', model, [
            Segment(3.0, ground=True), Segment(10.0, vertical_mps=2.0),
            Segment(40.0, horizontal_mps=7.0 + i), Segment(10.0, vertical_mps=-2.0),
            Segment(3.0, ground=True)], storage='mcap', noise_w=3.0, seed=i)
    done = _run(uav_power_cmd, 'fleet', *(tmp_path / f'flight_{i}' for i in range(3)),
                '--params', TABLE1, '--param', OVERRIDE, '--write', 'generic',
                '--min-height', 3, '--out', tmp_path / 'out')
    assert done.returncode == 0, done.stderr
    assert 'no flight hovers: no spread' in done.stdout, done.stdout
    assert 'nan' not in done.stdout.lower(), done.stdout
    rows = list(csv.DictReader((tmp_path / 'out' / 'flights.csv').open()))
    assert [row['hover_bias_pct'] for row in rows] == ['', '', '']


def test_a_flight_never_in_the_air_is_named_in_the_summary(uav_power_cmd, tmp_path):
    """A ground test is read, fits nothing, and the summary says which flight it was."""
    model = build_power_model(load_config(TABLE1, [OVERRIDE]))
    flights = tmp_path / 'flights'  # a folder of flights; the report goes beside it
    flights.mkdir()
    for i in range(3):
        write_flight(flights / f'flight_{i}', model, _segments(i), storage='mcap',
                     noise_w=3.0, seed=i)
    write_flight(flights / 'ground_test', model, [Segment(60.0, ground=True)],
                 storage='mcap', seed=9)
    done = _run(uav_power_cmd, 'fleet', flights, '--params', TABLE1, '--param', OVERRIDE,
                '--write', 'generic', '--min-height', 3, '--out', tmp_path / 'out')
    assert done.returncode == 0, done.stderr
    assert 'fleet: 4 flights, 4 read, 0 failed' in done.stdout, done.stdout
    assert 'never in the air: 1 flight read with no sample in the air' in done.stdout
    assert done.stdout.rstrip().splitlines()[1].endswith(': ground_test'), done.stdout
    report = json.loads((tmp_path / 'out' / 'fit_report.json').read_text())
    assert report['fleet']['summary']['never_in_the_air'] == ['ground_test']


def test_local_workers_are_capped_at_the_flights_the_cores_and_the_memory():
    from uav_power_estimator.jobs.fleet import local_workers
    from uav_power_estimator.jobs.fleet.engine import WORKER_BUDGET_MB
    assert local_workers(4, 10, cores=8, available_mb=8000.0) == (4, '')
    assert local_workers(32, 2, cores=8, available_mb=8000.0) == (
        2, '--jobs 32: 2 workers, one per flight (2)')
    assert local_workers(10 ** 30, 50, cores=2, available_mb=8000.0) == (
        2, f'--jobs {10 ** 30}: 2 workers, one per core (2)')
    workers, why = local_workers(8, 50, cores=16, available_mb=2.5 * WORKER_BUDGET_MB)
    assert workers == 2 and 'MB available' in why, why
    assert local_workers(8, 50, cores=16, available_mb=10.0)[0] == 1
    assert local_workers(3, 0, cores=16, available_mb=None)[0] == 1  # no flights: one
    # The machine's own figures are read when not given.
    workers, _why = local_workers(1000, 1000)
    assert 1 <= workers <= 1000
