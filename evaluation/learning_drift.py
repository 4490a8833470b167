#!/usr/bin/env python3
"""
Drift over time: fit on the earlier dates, fly the later ones with and without learning.

A model fitted in one season meets other days: other air, other batteries, other
payloads. This benchmark splits the CMU Matrice 100 flights by date, fits
(``uav-power fit``'s path, fit_job.fit_bags, from config/dji_matrice100_base.yaml) on
the earlier dates, and replays the later dates' flights through the estimator with that
fitted file, learning off and on (each flight from a cold start, and chained in date
order from the learned file the previous flight wrote).

**The split rule.** The flying dates in order; the earlier dates are the first dates
that together hold at least 80 % of the data set's flights, the later dates the rest.
On the 181 flights here: up to 2019-07-18 (146 flights, fitted on) against 2019-07-24,
2019-08-05 and 2019-09-19 (35 flights). Ground tests and hover tests are left out of the
scored flights.

**What it reports** on the later flights, each with its payload, over the samples in the
air (evaluation/cmu_m100.py's protocol: above 7 m, current dropouts left out):

- the power MAPE and signed energy error of ``power/predicted`` (the fitted file's
  feed-forward, the same with learning on or off) and of ``power/adapted`` (the learned
  model, learning on);
- the endurance error: the consumption rate against the mean power over the next 60 s,
  MAPE per flight, as evaluation/px4_comparison.py scores it, learning off and on;
- whether learning absorbs the new day within a minute of level flight: the energy error
  of ``power/predicted`` and of ``power/adapted`` (cold start) over the level forward
  flight (the fits' regime) before and after each flight's first minute of it.

Usage: python evaluation/learning_drift.py --data ../shared/data/cmu_m100 [--work DIR]
"""

import argparse
from pathlib import Path
import sys
import tempfile
import time
from typing import Dict, List

import numpy as np

from cmu_m100 import add_data_arguments, converted_flights, run_reporting_errors  # noqa: I100
from px4_comparison import chained_replay
from uav_power_estimator.core.config import config_from_mapping
from uav_power_estimator.core.config import read_parameter_file
from uav_power_estimator.core.dataset import at_stamps, classify
from uav_power_estimator.core.evaluation import (
    cumulative_integral, future_means, metric_mask)
from uav_power_estimator.core.integrals import energy_bias
from uav_power_estimator.datasets.cmu_m100 import GROUND_TESTS
from uav_power_estimator.jobs.fit import fit_bags
from uav_power_estimator.sources.flights import read_endurance, read_flight

ROOT = Path(__file__).resolve().parents[1]

BASE = ROOT / 'config' / 'dji_matrice100_base.yaml'
#: The earlier dates hold at least this share of the flights.
EARLIER_SHARE = 0.8
HORIZON_S = 60.0
#: "Within a minute of level flight": the level flight before and after this much of it.
LEVEL_MINUTE_S = 60.0


def split_dates(sheet) -> str:
    """Return the last of the earlier dates (the split rule of the module docstring)."""
    dates = sorted({info.date for info in sheet.values()})
    total, count = len(sheet), 0
    for date in dates:
        count += sum(1 for info in sheet.values() if info.date == date)
        if count >= EARLIER_SHARE * total:
            return date
    return dates[-1]


def _scores(stamp, measured, predicted, mask) -> Dict[str, float]:
    t, m, p = stamp[mask], measured[mask], predicted[mask]
    ok = np.isfinite(p)
    t, m, p = t[ok], m[ok], p[ok]
    energy_m = cumulative_integral(t, m)[-1]
    energy_p = cumulative_integral(t, p)[-1]
    return {'mape': float(np.mean(np.abs(p - m) / m)) * 100.0,
            'energy': (energy_p / energy_m - 1.0) * 100.0}


def _bias(stamp, measured, predicted, mask) -> float:
    """Return the predicted over measured energy less 1 (%) over the masked samples."""
    ok = mask & np.isfinite(predicted) & np.isfinite(measured)
    if np.count_nonzero(ok) < 20:
        return float('nan')
    bias = energy_bias(stamp, measured, predicted, ok)  # measured over predicted, less 1
    return (1.0 / (1.0 + bias) - 1.0) * 100.0


def _endurance(stamp, measured, estimate, mask) -> float:
    t, m, e = stamp[mask], measured[mask], estimate[mask]
    truth = future_means(t, m, t[-1], HORIZON_S)
    ok = np.isfinite(truth) & np.isfinite(e)
    return float(np.mean(np.abs(e[ok] - truth[ok]) / truth[ok])) * 100.0 if ok.any() \
        else float('nan')


def main() -> int:
    """Fit on the earlier dates, score the later ones; print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    args = parser.parse_args()
    started = time.perf_counter()
    data = Path(args.data)
    sheet, bags, _context = converted_flights(data, args.work)
    last_early = split_dates(sheet)
    early = [f for f in bags if sheet[f].date <= last_early]
    late = sorted((f for f in bags if sheet[f].date > last_early
                   and f not in GROUND_TESTS), key=lambda f: (sheet[f].date, f))
    base_values = read_parameter_file(BASE)
    job = fit_bags([bags[f] for f in sorted(early)], base_values, source=str(BASE))
    folder = Path(tempfile.mkdtemp(prefix='learning_drift_'))
    print(f'fitted on {len(early)} flights up to {last_early}, scoring {len(late)} later '
          f'flights ({", ".join(sorted({sheet[f].date for f in late}))}); '
          f'{time.perf_counter() - started:.0f} s')
    rows: Dict[str, List[float]] = {}

    def add(name: str, value: float) -> None:
        rows.setdefault(name, []).append(value)

    learned_file = folder / 'learned.yaml'
    chained_from = None
    for flight in late:
        values = dict(job.values, **{'airframe.payload_kg': sheet[flight].payload_kg})
        off = config_from_mapping(dict(values, **{'learning.enabled': False}))
        on = config_from_mapping(dict(values, **{'learning.enabled': True}))
        samples = read_flight(bags[flight], off).samples
        mask = metric_mask(samples)
        chained, chained_from = chained_replay(bags[flight], on, learned_file, chained_from)
        if np.count_nonzero(mask) < 100:
            continue
        stamp, measured = samples.stamp_s, samples.measured_power_w
        traces = {'off': read_endurance(bags[flight], off),
                  'cold': read_endurance(bags[flight], on), 'chained': chained}
        at = {name: {key: at_stamps(stamp, trace.stamp_s, getattr(trace, key))
                     for key in ('predicted_power_w', 'adapted_power_w', 'power_estimate_w')}
              for name, trace in traces.items()}
        for name, key in (('predicted', ('off', 'predicted_power_w')),
                          ('adapted, cold', ('cold', 'adapted_power_w')),
                          ('adapted, chained', ('chained', 'adapted_power_w'))):
            scores = _scores(stamp, measured, at[key[0]][key[1]], mask)
            add(f'{name}: power MAPE %', scores['mape'])
            add(f'{name}: energy error %', scores['energy'])
        for name in traces:
            add(f'endurance at {HORIZON_S:.0f} s, learning {name}: MAPE %',
                _endurance(stamp, measured, at[name]['power_estimate_w'], mask))
        # Within a minute of level flight: the energy error in level forward flight before
        # and after the flight's first LEVEL_MINUTE_S of it (flights with less: NaN).
        level = mask & (classify(samples) == 'forward')
        flown = np.cumsum(np.where(level, np.minimum(np.diff(stamp, prepend=stamp[0]), 1.0),
                                   0.0))
        for part, chosen in (('first minute', level & (flown < LEVEL_MINUTE_S)),
                             ('after it', level & (flown >= LEVEL_MINUTE_S))):
            for name, series in (('predicted', at['off']['predicted_power_w']),
                                 ('adapted, cold', at['cold']['adapted_power_w'])):
                add(f'level flight, {part}: {name}, energy error %',
                    _bias(stamp, measured, series, chosen))
    print(f'{len(rows[next(iter(rows))])} flights scored, {time.perf_counter() - started:.0f} s')
    print(f'{"":58s}{"mean":>8s}{"mean |.|":>10s}{"flights":>9s}')
    for name, values in rows.items():
        v = np.asarray(values)
        print(f'{name:58s}{np.nanmean(v):8.2f}{np.nanmean(np.abs(v)):10.2f}'
              f'{np.count_nonzero(np.isfinite(v)):9d}')
    return 0


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'learning_drift.py'))
