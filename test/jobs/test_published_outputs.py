"""
What the user receives is what the evaluations score: the replay's CSV and the plan's JSON.

On a real flight of the shipped sample: the CSV's ``time_remaining_s`` is its usable energy
over its ``power_estimate_w`` on every row; the speed average of
``estimator.endurance_speed_time_constant_s`` reaches it; and ``read_endurance``, the
in-process shortcut of the evaluation scripts, equals the CSV sample by sample.
(``test/system/test_parity.py`` holds the node's topics equal to the CSV.) The plan's
energies that ``evaluation/mission_energy.py`` scores in-process are those of
``uav-power plan --json``.
"""

import csv
import json
import math
import subprocess

import numpy as np
import pytest

from support.sample_flights import cruise_flights
from uav_power_estimator.core.config import config_from_mapping, load_config
from uav_power_estimator.core.mission.energy import mission_energy
from uav_power_estimator.core.mission.plan import read_mission
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.flights import read_endurance


def _flight(repo_root, number=20):
    return next((bag, config) for n, bag, config in cruise_flights(repo_root) if n == number)


def _replay(bag, config, path):
    replay_bag(bag, config, path)
    with open(path, newline='', encoding='utf-8') as stream:
        rows = list(csv.DictReader(stream))
    return {name: np.array([float(row[name] or 'nan') for row in rows]) for name in rows[0]}


def _with(config, **values):
    return config_from_mapping(dict(config.values, **values))


def test_time_remaining_is_usable_energy_over_the_power_estimate_on_every_row(
        repo_root, tmp_path):
    bag, config = _flight(repo_root)
    columns = _replay(bag, config, tmp_path / 'r.csv')
    time_s, usable, power = (columns['time_remaining_s'], columns['usable_energy_wh'] * 3600.0,
                             columns['power_estimate_w'])
    defined = np.isfinite(time_s)
    assert np.count_nonzero(defined) > 500
    np.testing.assert_allclose(time_s[defined], usable[defined] / power[defined], rtol=1e-12)
    # Where it is undefined, the energy or a positive rate is missing.
    assert not np.any(np.isfinite(usable[~defined]) & (power[~defined] > 0.0))


def test_the_speed_average_reaches_the_published_time_remaining(repo_root, tmp_path):
    bag, config = _flight(repo_root)
    times = {tau: _replay(bag, _with(config, **{
        'estimator.endurance_speed_time_constant_s': tau}), tmp_path / f'{tau}.csv')[
            'time_remaining_s'] for tau in (0.0, 30.0, 120.0)}
    defined = np.isfinite(times[0.0])
    for tau in (30.0, 120.0):
        differ = np.abs(times[tau][defined] / times[0.0][defined] - 1.0) > 1e-3
        assert np.count_nonzero(differ) > 0.2 * np.count_nonzero(defined), tau
    assert not np.allclose(times[30.0][defined], times[120.0][defined])


@pytest.mark.parametrize('learning', [True, False])
def test_the_evaluations_shortcut_equals_the_replay_csv_sample_by_sample(
        repo_root, tmp_path, learning):
    bag, config = _flight(repo_root)
    config = _with(config, **{'learning.enabled': learning})
    columns = _replay(bag, config, tmp_path / 'r.csv')
    trace = read_endurance(bag, config)
    assert trace.stamp_s.size == columns['stamp_s'].size > 500
    np.testing.assert_array_equal(trace.stamp_s, columns['stamp_s'])
    for field, column in (('power_estimate_w', 'power_estimate_w'),
                          ('adapted_power_w', 'adapted_power_w'),
                          ('time_remaining_s', 'time_remaining_s')):
        # The CSV's text is the shortest round trip: equal to the last bit.
        np.testing.assert_array_equal(getattr(trace, field), columns[column], err_msg=field)
    assert math.isfinite(float(np.nanmean(trace.time_remaining_s)))


def test_the_plan_energies_scored_in_process_are_those_of_the_plans_json(
        uav_power_cmd, repo_root, tmp_path):
    plan = repo_root / 'data' / 'sample' / 'flight_110.plan'
    params = repo_root / 'config' / 'dji_matrice100.yaml'
    override = 'airframe.payload_kg=0.25'
    out = tmp_path / 'plan.json'
    subprocess.run([*uav_power_cmd, 'plan', str(plan), '--params', str(params), '--param',
                    override, '--json', str(out)], check=True, capture_output=True)
    document = json.loads(out.read_text(encoding='utf-8'))
    planned = mission_energy(read_mission(plan), load_config(params, [override]))
    assert document['energy_wh'] == planned.expected_j / 3600.0
    assert document['energy_upper_wh'] == planned.upper_j / 3600.0
    assert document['duration_s'] == planned.duration_s
    assert document['distance_m'] == planned.distance_m > 100.0


def test_the_cheap_level_power_of_the_speed_mix_equals_the_learned_models(repo_root):
    """The power estimate's shortcut (three parts at the bins) against the model itself."""
    import dataclasses

    from uav_power_estimator.core.estimator import Estimator
    from uav_power_estimator.sources.bags.reader import feed_samples, find_topics, open_bag

    bag, config = _flight(repo_root)
    values = dict(config.values, **{'model.coefficients': 'physical'})  # the base's, learning
    estimator = Estimator(config_from_mapping(values))
    pairs = []

    def battery(sample):
        if estimator.add_battery(sample) is None or estimator._speeds is None:
            return
        model = estimator.adapted_model()
        slow = estimator._speeds.mean_power(lambda v: model.power_array(v, 0.0)[0])
        pairs.append((estimator.power_estimate_w(), slow * estimator._endurance_ratio()))

    with open_bag(bag) as reader:
        topics = dataclasses.replace(find_topics(reader, bag, with_air=True), pose=None)
        feed_samples(reader, topics, bag, {'velocity': estimator.add_velocity,
                                           'battery': battery})
    fast, slow = np.array(pairs).T
    assert fast.size > 500 and np.all(np.isfinite(fast))
    np.testing.assert_allclose(fast, slow, rtol=1e-10)
    learned = estimator.learned_state().values
    assert abs(learned[0] - 1.0) > 0.05 and abs(learned[1]) > 0.01, learned  # it learned


def test_the_published_adapted_power_equals_the_learned_models(repo_root):
    """``power/adapted`` from the learner's parts against the rebuilt learned model."""
    import dataclasses

    from uav_power_estimator.core.estimator import Estimator
    from uav_power_estimator.sources.bags.reader import feed_samples, find_topics, open_bag

    bag, config = _flight(repo_root)
    values = dict(config.values, **{'model.coefficients': 'physical'})  # the base's, learning
    estimator = Estimator(config_from_mapping(values))
    pairs, vertical = [], []

    def battery(sample):
        update = estimator.add_battery(sample)
        latest = estimator.latest_velocity
        if update is None or latest is None or not np.isfinite(update.adapted_power_w):
            return
        model = estimator.adapted_model()
        slow = (model.power(latest.air_horizontal_speed_mps, latest.air_vertical_speed_mps)[0]
                + latest.predicted_power_w - latest.steady_power_w)
        pairs.append((update.adapted_power_w, slow))
        vertical.append(latest.air_vertical_speed_mps)

    with open_bag(bag) as reader:
        topics = dataclasses.replace(find_topics(reader, bag, with_air=True), pose=None)
        feed_samples(reader, topics, bag, {'velocity': estimator.add_velocity,
                                           'battery': battery})
    fast, slow = np.array(pairs).T
    vertical = np.array(vertical)
    assert fast.size > 500 and np.any(vertical > 0.5) and np.any(vertical < -0.5)
    np.testing.assert_allclose(fast, slow, rtol=1e-11)
    assert abs(estimator.learned_state().values[2] - 1.0) > 0.01  # the climb scale moved
