"""The shipped sample bags and airframe file: replay, endurance and refit against the docs."""

import csv
import subprocess

import numpy as np
import pytest
from support.sample_flights import cruise_flights, SAMPLE, sample_bags

from uav_power_estimator.core.config import (
    build_power_model, config_from_mapping, load_config, read_parameter_file)
from uav_power_estimator.core.evaluation import (
    armed_from_power, flight_errors, future_means, metric_mask, px4_average_current,
    PX4_DEFAULT_AVERAGE_CURRENT_A)
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.bags.metadata import bag_custom_data
from uav_power_estimator.sources.flights import read_endurance, read_flight

#: What the README states for the cruise flights of the sample (evaluation flights, never
#: fitted): per flight, power MAPE and energy error above 7 m stay below these.
README_MAPE_PCT = 10.0
README_ENERGY_PCT = 2.0
#: The endurance's consumption rate against the mean power of the next minute, per flight.
ENDURANCE_60S_PCT = 5.0


def test_sample_bags_cover_hover_speeds_and_payload(repo_root):
    bags = sample_bags(repo_root)
    total = sum(f.stat().st_size for bag in bags.values() for f in bag.iterdir())
    assert total < 6e6  # 5.5 MB with the IMU (sensor_msgs/Imu: 9-value covariances)
    for number, (speed, payload) in SAMPLE.items():
        meta = bag_custom_data(bags[number])
        assert float(meta['commanded_speed_mps']) == speed
        assert float(meta['payload_kg']) == payload
        assert 'CC BY 4.0' in meta['source'] and '10.1184/R1/12683453' in meta['source']
    assert (repo_root / 'data' / 'sample' / 'README.md').is_file()


def test_replay_of_sample_within_readme_errors(repo_root, tmp_path):
    for number, bag, config in cruise_flights(repo_root):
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
    # evaluation/px4_comparison.py on the sample: the rate the time remaining divides by,
    # against the mean of what the flight drew over the next 60 s (samples above 7 m).
    for number, bag, config in cruise_flights(repo_root):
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
    bags = sample_bags(repo_root)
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


def test_the_shipped_file_reads_the_sample_bags_imu_and_the_adapted_power_gains(repo_root):
    """The shipped headline reads the accelerometer the bags carry: off, it scores worse."""
    values = read_parameter_file(repo_root / 'config' / 'dji_matrice100.yaml')
    for number, bag, config in cruise_flights(repo_root):
        assert config.model.thrust_exponent > 0.0
        samples = read_flight(bag, config).samples
        mask = metric_mask(samples)
        scores = []
        off = config_from_mapping(dict(values, **{
            'airframe.payload_kg': config.airframe.payload_kg, 'model.thrust_exponent': 0.0}))
        for used in (config, off):
            adapted = read_endurance(bag, used).adapted_power_w[mask]
            scores.append(flight_errors(samples.stamp_s[mask],
                                        samples.measured_power_w[mask], adapted)[0])
        assert scores[0] < scores[1], f'flight {number}: {scores}'
