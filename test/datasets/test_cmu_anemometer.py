"""The wind learned in flight against the anemometer's, on real sample flights (CMU)."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.config import apply_overrides, read_parameter_file
from uav_power_estimator.datasets.cmu_anemometer import anemometer_wind, flight_series, level_rows
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.flights import config_for_bag


def _read_csv(path):
    import csv
    with open(path, newline='', encoding='utf-8') as stream:
        rows = list(csv.DictReader(stream))
    return {key: np.array([float(r[key] or 'nan') for r in rows]) for key in rows[0]}


@pytest.mark.parametrize('flight', ['flight_060', 'flight_110'])  # 12 and 4 m/s
def test_the_learned_wind_ends_closer_to_the_anemometer_than_calm(repo_root, tmp_path, flight):
    # evaluation/wind_check.py over all 167 flights, in small: the anemometer's magnitude
    # gives the flight's steady wind, and the wind the learner holds at the end of the
    # level flight is nearer it than saying calm.
    bag = repo_root / 'data' / 'sample' / flight
    series = flight_series(bag)
    reference = anemometer_wind(series)
    assert max(reference.sd_mps) < 0.3 and reference.speed_mps > 1.5, reference
    values = apply_overrides(read_parameter_file(repo_root / 'config' / 'dji_matrice100.yaml'),
                             ['learning.wind_sd_mps=5.0', 'learning.wind_publish_sd_mps=30'])
    config = config_for_bag(values, bag)
    out = tmp_path / 'replay.csv'
    replay_bag(bag, config, out)
    table = _read_csv(out)
    last = series['stamp_s'][level_rows(series)][-1]
    row = int(np.flatnonzero(table['stamp_s'] <= last)[-1])
    learned = table['wind_east_mps'][row], table['wind_north_mps'][row]
    assert all(map(math.isfinite, learned))
    error = math.hypot(learned[0] - reference.x_mps, learned[1] - reference.y_mps)
    assert error < 0.75 * reference.speed_mps, (learned, reference)
