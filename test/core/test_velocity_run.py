"""
Velocity samples in runs (core/velocity_run.py) give the estimator's floats exactly.

Each stream is fed twice: one sample at a time, as the node does, and through a
:class:`RunFeeder`, as replay does. Every battery update, the latest velocity update, the
counts, the diagnostics and the state the next samples start from must be the same,
compared by ``repr`` (so bit for bit, NaN included).
"""

import math

import numpy as np
import pytest

from uav_power_estimator.core.config import config_from_mapping, load_config
from uav_power_estimator.core.estimator import (
    BatterySample, Estimator, VelocitySample, WindSample)
from uav_power_estimator.core.samples import PressureSample, TemperatureSample
from uav_power_estimator.core.velocity_run import MIN_RUN, RunFeeder, VelocityRun

NAN = math.nan


def _stream(*, seconds=400.0, seed=0, bad=True, wind_every=0, gap_at=None, air_at=None):
    """Return (kind, sample): velocity at 50 Hz, battery at 10 Hz, with the mishaps asked."""
    rng = np.random.default_rng(seed)
    out = []
    stamp, charge = 100.0, 4.0
    steps = int(seconds * 50)
    for i in range(steps):
        stamp += 0.02
        if gap_at is not None and i == gap_at:
            stamp += 20000.0  # far beyond 300 time constants of the speed average
        phase = (i // 1500) % 4
        speed = (0.0, 6.0, 12.0, 3.0)[phase] + rng.normal(0.0, 0.3)
        up = (0.0, 0.0, 2.0, -1.5)[(i // 700) % 4] + rng.normal(0.0, 0.1)
        x, y = speed * math.cos(i * 1e-3), speed * math.sin(i * 1e-3)
        sample = VelocitySample(stamp, x, y, up, stamp + 0.001)
        if bad and i % 997 == 5:
            sample = sample._replace(x=NAN)
        elif bad and i % 1231 == 7:
            sample = sample._replace(stamp_s=stamp - 0.05)  # out of order
        elif bad and i % 1409 == 9:
            sample = sample._replace(x=300.0)  # absurd speed
        elif bad and i % 1601 == 3:
            out.append(('velocity', sample))  # a duplicate stamp follows
        out.append(('velocity', sample))
        if i % 5 == 4:
            current = 20.0 + 5.0 * phase + rng.normal(0.0, 1.0)
            charge -= current * 0.1 / 3600.0
            voltage = 24.0 - 0.02 * current - 0.3 * (4.0 - charge)
            out.append(('battery', BatterySample(stamp + 0.005, voltage, -current, charge,
                                                 4.5, 4.5, NAN, stamp + 0.006)))
        if wind_every and i % wind_every == 11:
            out.append(('wind', WindSample(stamp, 2.0, -1.0, 0.0, stamp)))
        if air_at is not None and i in air_at:
            out.append(('static_pressure', PressureSample(stamp, 90000.0 - i, stamp)))
            out.append(('temperature', TemperatureSample(stamp, 30.0, stamp)))
    return out


def _state(estimator):
    speeds = estimator._speeds
    return repr((estimator.latest_velocity, estimator.accepted_counts(),
                 estimator.rejected_counts(), sorted(estimator.status(1e12).values.items()),
                 list(estimator._dynamic._history), estimator._interval_power_sum,
                 estimator._interval_count,
                 (speeds._sums, speeds._grown, speeds._growth, speeds._stamp_s)
                 if speeds is not None else None))


def _feed_one_at_a_time(config, stream):
    estimator, updates = Estimator(config), []
    handlers = _handlers(estimator, updates)
    handlers['velocity'] = estimator.add_velocity
    for kind, sample in stream:
        handlers[kind](sample)
    return estimator, updates


#: Whether each run of the test was computed at once (True) or went one at a time.
_COMPUTED = []


def _feed_in_runs(config, stream, **options):
    estimator, updates = Estimator(config), []
    feeder = RunFeeder(estimator, _handlers(estimator, updates), **options)
    for kind, sample in stream:
        feeder.feed(kind, sample)
    feeder.finish()
    _COMPUTED.extend(feeder.computed_at_once)
    return estimator, updates


@pytest.fixture(autouse=True)
def computed():
    """Record whether each run was computed at once (True) or went one at a time."""
    _COMPUTED.clear()
    return _COMPUTED


def _handlers(estimator, updates):
    def battery(sample):
        update = estimator.add_battery(sample)
        # The ratio reads the mean prediction over the battery sample's interval.
        updates.append(repr((update, estimator.latest_velocity, estimator.ratio.ratio,
                             estimator.ratio.instant, estimator.state().velocity_last_rejected,
                             estimator.rejected_counts())))
    return {'battery': battery, 'wind': estimator.add_wind,
            'static_pressure': estimator.add_static_pressure,
            'temperature': estimator.add_temperature}


def _assert_same(config, stream, **options):
    one, one_updates = _feed_one_at_a_time(config, stream)
    runs, run_updates = _feed_in_runs(config, stream, **options)
    assert len(one_updates) == len(run_updates) > 100
    for index, (a, b) in enumerate(zip(one_updates, run_updates)):
        assert a == b, index
    assert _state(one) == _state(runs)
    return one


@pytest.fixture()
def config(repo_root):
    return load_config(repo_root / 'config' / 'dji_matrice100.yaml')


def test_runs_give_the_same_floats_with_rejected_samples(config, computed):
    estimator = _assert_same(config, _stream())
    assert computed and all(computed)
    rejected = estimator.rejected_counts()
    for reason in ('non_finite', 'out_of_order', 'absurd_speed', 'duplicate_stamp'):
        assert rejected[f'velocity.{reason}'] > 0, reason


@pytest.mark.parametrize('run_length', [17, 600, 4096])
def test_runs_of_any_length_give_the_same_floats(config, run_length):
    _assert_same(config, _stream(seconds=120.0, seed=1), run_length=run_length)


def test_wind_samples_split_the_runs_and_give_the_same_floats(config):
    windy = config_from_mapping(dict(config.values, **{'use_wind': True}))
    estimator = _assert_same(windy, _stream(seconds=200.0, wind_every=173))
    assert estimator.accepted_counts()['wind'] > 10


def test_a_gap_beyond_the_speed_averages_reach_goes_one_sample_at_a_time(config, computed):
    _assert_same(config, _stream(seconds=200.0, gap_at=4000))
    assert True in computed and False in computed


def test_a_reconfigured_estimator_computes_the_rest_of_the_run_again(config, computed):
    # A static pressure and a temperature change the air density in the middle of a run.
    runs = len(_stream(seconds=200.0)) // 4096 + 1
    estimator = _assert_same(config, _stream(seconds=200.0, air_at={2500, 6001}))
    assert estimator.density_source != 'configured'
    assert computed.count(True) > runs


@pytest.mark.parametrize('values', [
    {'estimator.endurance_speed_time_constant_s': 0.0},
    {'model.kinetic_energy_gain': 0.0, 'model.power_lead_s': 0.0},
    {'learning.enabled': False, 'battery.cells': 0},
    {'velocity_frame': 'ned'},
])
def test_each_setting_gives_the_same_floats(config, values):
    _assert_same(config_from_mapping(dict(config.values, **values)),
                 _stream(seconds=150.0, seed=2))


def test_a_short_run_goes_one_sample_at_a_time(config):
    estimator = Estimator(config)
    table = np.array([[10.0 + 0.02 * i, 3.0, 0.0, 0.0, NAN] for i in range(MIN_RUN - 1)])
    run = VelocityRun(estimator, table)
    assert not run._batched and run.computed == []
    run.advance(len(table))
    assert estimator.accepted_counts()['velocity'] == MIN_RUN - 1
