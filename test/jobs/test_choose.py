"""Settings chosen by replay (jobs.choose): on the sample's real bags and synthetic ones."""

import csv
import json
import math
import subprocess

import numpy as np
import pytest

from uav_power_estimator.core.config import (
    build_power_model, load_config, read_parameter_file)
from uav_power_estimator.core.evaluation import flight_errors
from uav_power_estimator.core.yamlfile import write_parameter_file
from uav_power_estimator.jobs.choose import (
    choose, evenly, flight_mape, grid, Stage, STAGES, stages_of)
from uav_power_estimator.jobs.fit import read_for_fit, scored_flight
from uav_power_estimator.sources.bags.synthetic import standard_segments, write_flight

from support.sample_flights import sample_bags  # noqa: I100

OVERRIDE = 'model.vertical_variant=continuous'


def test_the_stages_are_named_run_in_their_order_and_an_unknown_one_is_named():
    assert stages_of('none') == ()
    assert [s.name for s in stages_of('thrust,lead')] == ['lead', 'thrust']
    assert [s.name for s in stages_of(' learning ')] == ['learning']
    with pytest.raises(ValueError, match="'speed'"):
        stages_of('lead,speed')
    with pytest.raises(ValueError):
        stages_of('')


def test_evenly_keeps_the_ends_and_spreads_the_rest():
    assert evenly(list(range(10)), 0) == list(range(10))
    assert evenly(list(range(10)), 20) == list(range(10))
    assert evenly(list(range(10)), 4) == [0, 3, 6, 9]
    assert evenly(list(range(10)), 1) == [0]


def test_grid_varies_the_last_name_fastest():
    assert grid({'a': (1, 2), 'b': (3, 4)}) == (
        {'a': 1, 'b': 3}, {'a': 1, 'b': 4}, {'a': 2, 'b': 3}, {'a': 2, 'b': 4})


@pytest.fixture(scope='module')
def shipped(repo_root):
    """Return the shipped file with the thrust off, and two sample flights as scored."""
    values = dict(read_parameter_file(repo_root / 'config' / 'dji_matrice100.yaml'),
                  **{'model.thrust_exponent': 0.0})
    bags = sample_bags(repo_root)
    flights = []
    for number in (20, 110):
        read = read_for_fit(bags[number], values)
        flights.append(scored_flight(str(bags[number]), read.payload_kg, read.selected))
    return values, flights


def test_the_thrust_is_chosen_where_it_scores_least(shipped):
    """On the sample's real flights, with their accelerometer."""
    values, flights = shipped
    stage = Stage('thrust', grid({'model.thrust_exponent': (0.0, 1.0)}), needs='imu')
    lines = []
    chosen, (report,) = choose(values, flights, (stage,), log=lines.append)
    scores = {c['model.thrust_exponent']: c['mape_pct'] for c in report['candidates']}
    # On these flights the accelerometer helps (docs/learning.md): the choice takes it.
    assert scores[1.0] < scores[0.0]
    assert report['chosen'] == {'model.thrust_exponent': 1.0}
    assert chosen == dict(values, **{'model.thrust_exponent': 1.0})
    assert lines == [f'  thrust: model.thrust_exponent 0: power MAPE {scores[0.0]:.3f} % '
                     '(2 of 2 flights scored)',
                     f'  thrust: model.thrust_exponent 1: power MAPE {scores[1.0]:.3f} % '
                     '(2 of 2 flights scored)',
                     f'choice of thrust on 2 flights: model.thrust_exponent 1 (power MAPE '
                     f'{scores[1.0]:.2f} %, 2 candidates)']


def test_a_flight_scores_what_the_replay_csv_a_user_gets(shipped, tmp_path, uav_power_cmd):
    """The power MAPE of ``uav-power replay``'s CSV on the flight's samples that count."""
    values, flights = shipped
    chosen = dict(values, **{'model.thrust_exponent': 1.0})
    flight = flights[1]
    params = tmp_path / 'chosen.yaml'
    write_parameter_file(params, dict(chosen, **{'airframe.payload_kg': flight.payload_kg}))
    out = tmp_path / 'replay.csv'
    done = subprocess.run([*uav_power_cmd, 'replay', flight.path, '--params', str(params),
                           '--csv', str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = {float(r['stamp_s']): float(r['adapted_power_w'] or 'nan')
            for r in csv.DictReader(out.open())}
    predicted = np.array([rows.get(t, math.nan) for t in flight.stamp_s])
    ok = np.isfinite(predicted)
    expected = flight_errors(flight.stamp_s[ok], flight.measured_w[ok], predicted[ok])[0]
    assert flight_mape(flight, chosen, 'adapted_power_w')[0] == pytest.approx(expected,
                                                                              rel=1e-12)


@pytest.fixture(scope='module')
def synthetic(tmp_path_factory, repo_root):
    """Return a synthetic flight without an accelerometer, and the file it flies."""
    truth = load_config(repo_root / 'config' / 'paper_table1.yaml', [OVERRIDE])
    bag = tmp_path_factory.mktemp('choose') / 'flight'
    write_flight(bag, build_power_model(truth), standard_segments(), noise_w=2.0, seed=3)
    values = dict(read_parameter_file(repo_root / 'config' / 'paper_table1.yaml'),
                  **{'model.vertical_variant': 'continuous'})
    read = read_for_fit(bag, values)
    return values, scored_flight(str(bag), read.payload_kg, read.selected)


def test_without_an_accelerometer_the_thrust_keeps_the_file(synthetic):
    values, flight = synthetic
    values = dict(values, **{'model.thrust_exponent': 0.75})
    chosen, (report,) = choose(values, [flight], (STAGES['thrust'],))
    assert report['chosen'] is None and 'no flight has imu samples' in report['why']
    assert chosen == values
    # Every candidate scored alike: the factor is 1 without the accelerometer.
    assert len({c['mape_pct'] for c in report['candidates']}) == 1


def test_the_lead_is_chosen_on_the_predicted_power(synthetic):
    """The synthetic flight is the model itself: no lead fits it best."""
    values, flight = synthetic
    chosen, (report,) = choose(values, [flight], (STAGES['lead'],))
    best = min(report['candidates'], key=lambda c: c['mape_pct'])
    assert report['chosen'] == {name: best[name] for name in report['chosen']}
    assert chosen['model.power_lead_s'] == best['model.power_lead_s'] == 0.0
    assert report['stage'] == 'lead' and report['flights'] == 1


def test_a_flight_too_short_to_score_leaves_the_file(synthetic):
    values, flight = synthetic
    short = scored_flight(flight.path, flight.payload_kg, read_for_fit(
        flight.path, values).selected.select(np.arange(len(flight.stamp_s)) < 5))
    chosen, (report,) = choose(values, [short], (STAGES['lead'],))
    assert report['chosen'] is None and 'no flight could be scored' in report['why']
    assert chosen == values


def test_fit_chooses_and_reports_and_none_keeps_the_base(uav_power_cmd, repo_root, synthetic,
                                                         tmp_path):
    _, flight = synthetic
    table1 = repo_root / 'config' / 'paper_table1.yaml'
    common = [flight.path, '--params', str(table1), '--param', OVERRIDE,
              '--param', 'model.power_lead_s=0.5']
    chosen = subprocess.run([*uav_power_cmd, 'fit', *common, '--out', str(tmp_path / 'a.yaml'),
                             '--report', str(tmp_path / 'a.json')],
                            capture_output=True, text=True, timeout=300)
    assert chosen.returncode == 0, chosen.stderr
    assert 'choice of lead on 1 flight: model.power_lead_s 0' in chosen.stdout
    assert 'choice of thrust: no flight has imu samples' in chosen.stdout
    report = json.loads((tmp_path / 'a.json').read_text())
    assert [c['stage'] for c in report['choices']] == ['lead', 'thrust', 'learning']
    assert read_parameter_file(tmp_path / 'a.yaml')['model.power_lead_s'] == 0.0
    assert ('# Chosen by replaying the flights (--choose): lead model.power_lead_s 0, '
            'model.acceleration_window_s 1; thrust kept (no flight has imu samples); learning '
            'learning.power_noise_fraction '
            in (tmp_path / 'a.yaml').read_text())
    kept = subprocess.run([*uav_power_cmd, 'fit', *common, '--out', str(tmp_path / 'b.yaml'),
                           '--choose', 'none'], capture_output=True, text=True, timeout=300)
    assert kept.returncode == 0, kept.stderr
    assert 'choice of' not in kept.stdout
    assert 'Chosen by' not in (tmp_path / 'b.yaml').read_text()
    assert read_parameter_file(tmp_path / 'b.yaml')['model.power_lead_s'] == 0.5
    for option, value, words in (('--choose', 'lead,speed', "--choose 'speed'"),
                                 ('--choose-flights', '-1', '--choose-flights must be')):
        bad = subprocess.run([*uav_power_cmd, 'fit', *common, '--out',
                              str(tmp_path / 'c.yaml'), option, value],
                             capture_output=True, text=True, timeout=300)
        assert bad.returncode == 2 and words in bad.stderr, bad.stderr
        assert len(bad.stderr.strip().splitlines()) == 1
        assert not (tmp_path / 'c.yaml').exists()


def test_a_shaking_accelerometer_leaves_the_thrust_as_the_file_has_it(repo_root):
    """The shipped PX4 ULog (MIT): its accelerometer is read, and gated as noise."""
    log = repo_root / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg'
    values = dict(read_parameter_file(repo_root / 'config' / 'dji_matrice100_base.yaml'),
                  **{'airframe.mass_kg': 4.5, 'model.thrust_exponent': 1.0})
    read = read_for_fit(log, values)
    flight = scored_flight(str(log), read.payload_kg, read.selected)
    chosen, (report,) = choose(values, [flight], (STAGES['thrust'],))
    assert report['chosen'] is None and 'every candidate scored alike' in report['why']
    assert all(math.isfinite(c['mape_pct']) for c in report['candidates'])
    assert chosen == values


def test_a_replay_of_the_choice_starts_cold_and_writes_no_learned_file(synthetic, tmp_path):
    values, flight = synthetic
    learned = tmp_path / 'learned.yaml'
    cold = flight_mape(flight, values, 'adapted_power_w')
    warm = flight_mape(flight, dict(values, **{'learning.output_file': str(learned)}),
                       'adapted_power_w')
    assert warm == cold and not learned.exists()
