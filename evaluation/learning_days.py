#!/usr/bin/env python3
"""
Learning a new airframe from its unfitted base file, scored by day: no choice made on the day.

evaluation/px4_comparison.py scores the learning on the split rule's evaluation flights,
with its settings chosen on the fitting flights. Here every CMU Matrice 100 flight is
scored (both sides of the split rule), each by settings chosen without its day: flights of
one date share their weather, so the days are cut into folds of whole dates in order
(learning_folds.date_folds), and for each fold the learning's settings are chosen on the
other folds' flights and then scored on the fold's.

**The choices.** A small grid of the two settings the base file's learning was tuned by:
``learning.power_noise_fraction`` (how much one second teaches) and
``learning.descent_power_scale_sd`` (how far the descent may be from the base file's).
The setting kept for a fold has the least mean 60 s MAPE of the consumption rate over the
other folds' flights.

**What is scored.** What a user receives, fed as ``uav-power replay`` feeds it
(``sources.flights.read_endurance``), each flight from a cold start from
config/dji_matrice100_base.yaml with the flight's payload:

- ``power_estimate_w``, the rate ``endurance/time_remaining`` divides the usable energy by,
  against the mean power over the next 30, 60 and 120 s and to landing, MAPE % per flight
  averaged over flights, beside PX4's averaged current (BAT_AVRG_CURRENT default, and
  tuned to the hover tests' current), as px4_comparison.py scores them;
- ``power/adapted`` (and the unadapted ``power/predicted``) against the measured power at
  each battery sample in the air, MAPE % per flight by regime;
- per flying day, the mean over its flights of the signed error of ``power/adapted``'s
  energy in the air, beside the unadapted prediction's.

Usage: python evaluation/learning_days.py --data ../shared/data/cmu_m100 [--work DIR]
       [--folds N]
"""

import argparse
import itertools
import math
from pathlib import Path
import sys
import time
from typing import Dict, List, Tuple

import numpy as np

from cmu_m100 import add_data_arguments, converted_flights, run_reporting_errors  # noqa: I100
from learning_folds import date_folds
from px4_comparison import (
    future_truths, HORIZONS, HOVER_TEST_POWER_W, rate_mape, regime_mapes)
from uav_power_estimator.core.config import config_from_mapping, read_parameter_file
from uav_power_estimator.core.dataset import at_stamps
from uav_power_estimator.core.evaluation import (
    armed_from_power, metric_mask, px4_average_current, PX4_DEFAULT_AVERAGE_CURRENT_A)
from uav_power_estimator.core.regime_rule import REGIME_NAMES
from uav_power_estimator.sources.flights import read_endurance, read_flight

ROOT = Path(__file__).resolve().parents[1]

BASE = ROOT / 'config' / 'dji_matrice100_base.yaml'
#: The grid of settings chosen from, per fold.
GRID = {'learning.power_noise_fraction': (0.05, 0.10, 0.15, 0.30),
        'learning.descent_power_scale_sd': (0.3, 1.0),
        'learning.max_dynamic_fraction': (0.03, 0.3)}
#: The horizon a setting is chosen by.
CHOSEN_BY = '60 s'
PX4 = ('PX4, BAT_AVRG_CURRENT 15 A (default)', 'PX4, BAT_AVRG_CURRENT = hover current')
POWERS = ('power/predicted (unadapted)', 'power/adapted')
Setting = Tuple[float, ...]


class FlightScores:
    """One flight's scores: per setting of the grid, and what no setting changes."""

    def __init__(self) -> None:
        """Start empty."""
        #: rate[setting][horizon]: the consumption rate's MAPE %.
        self.rate: Dict[Setting, Dict[str, float]] = {}
        #: adapted[setting][regime]: power/adapted's MAPE %.
        self.adapted: Dict[Setting, Dict[str, float]] = {}
        #: energy[setting]: power/adapted's signed energy error in the air, %.
        self.energy: Dict[Setting, float] = {}
        self.px4: Dict[str, Dict[str, float]] = {name: {} for name in PX4}
        self.predicted: Dict[str, float] = {}
        self.predicted_energy = math.nan


def _energy_error(stamp: np.ndarray, measured: np.ndarray, estimate: np.ndarray,
                  mask: np.ndarray) -> float:
    """Return the signed error % of an estimate's energy over the samples in ``mask``."""
    rows = mask & np.isfinite(estimate)
    dt = np.diff(stamp, prepend=stamp[0])
    truth = float(np.sum(measured[rows] * dt[rows]))
    return (float(np.sum(estimate[rows] * dt[rows])) / truth - 1.0) * 100.0 if truth > 0 \
        else math.nan


def score_flight(bag: Path, values: Dict, settings: List[Setting]) -> FlightScores:
    """Score one flight: PX4 and the unadapted prediction once, the learning per setting."""
    scores = FlightScores()
    off = config_from_mapping(dict(values, **{'learning.enabled': False}))
    samples = read_flight(bag, off).samples
    mask = metric_mask(samples)
    if np.count_nonzero(mask) < 100:
        return scores
    stamp, power = samples.stamp_s, samples.measured_power_w
    first = True
    for setting in settings:
        config = config_from_mapping(dict(values, **dict(zip(GRID, setting))))
        trace = read_endurance(bag, config)
        if first:
            voltage = at_stamps(stamp, trace.stamp_s, trace.voltage_v)
            current = power / voltage
            armed = armed_from_power(power)
            hover_a = HOVER_TEST_POWER_W / float(np.median(voltage[mask]))
            px4 = [px4_average_current(stamp, current, armed, amps)[mask]
                   for amps in (PX4_DEFAULT_AVERAGE_CURRENT_A, hover_a)]
            truths = future_truths(stamp[mask], power[mask], current[mask])
            predicted = at_stamps(stamp, trace.stamp_s, trace.predicted_power_w)
            scores.predicted = regime_mapes(samples, mask, predicted)
            scores.predicted_energy = _energy_error(stamp, power, predicted, mask)
            for h, (valid, truth) in zip(HORIZONS, truths):
                for name, rate in zip(PX4, px4):
                    scores.px4[name][h] = rate_mape(rate, truth['current'], valid)
            first = False
        estimate = at_stamps(stamp, trace.stamp_s, trace.power_estimate_w)[mask]
        scores.rate[setting] = {h: rate_mape(estimate, truth['power'], valid)
                                for h, (valid, truth) in zip(HORIZONS, truths)}
        adapted = at_stamps(stamp, trace.stamp_s, trace.adapted_power_w)
        scores.adapted[setting] = regime_mapes(samples, mask, adapted)
        scores.energy[setting] = _energy_error(stamp, power, adapted, mask)
    return scores


def _mean(values: List[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def choose(scores: Dict[int, FlightScores], flights: List[int],
           settings: List[Setting]) -> Setting:
    """Return the setting with the least mean MAPE at :data:`CHOSEN_BY` over ``flights``."""
    return min(settings, key=lambda s: _mean([scores[f].rate[s].get(CHOSEN_BY, math.nan)
                                              for f in flights if s in scores[f].rate]))


def _cell(values: List[float]) -> str:
    finite = [v for v in values if math.isfinite(v)]
    return f'{np.mean(finite):10.2f} ({len(finite):3d})' if finite else f'{"-":>16s}'


def main() -> int:
    """Score every flight by settings chosen on other days; print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    parser.add_argument('--folds', type=int, default=5, help='folds by date (default 5)')
    args = parser.parse_args()
    started = time.perf_counter()
    sheet, bags, _context = converted_flights(Path(args.data), args.work)
    values = read_parameter_file(BASE)
    settings: List[Setting] = list(itertools.product(*GRID.values()))
    scores = {flight: score_flight(bag, dict(values, **{
        'airframe.payload_kg': sheet[flight].payload_kg}), settings)
        for flight, bag in sorted(bags.items())}
    scored = [f for f in scores if scores[f].rate]
    fold_of = date_folds({f: sheet[f].date for f in scored}, args.folds)
    chosen: Dict[int, Setting] = {}
    print(f'{len(scored)} flights on {len({sheet[f].date for f in scored})} days, '
          f'{args.folds} folds of whole dates, from a cold start ({BASE.name}), '
          f'{time.perf_counter() - started:.0f} s')
    print(f'settings chosen per fold by the least mean {CHOSEN_BY} MAPE on the other folds '
          f'(grid: {", ".join(f"{k} {v}" for k, v in GRID.items())})')
    for fold in range(args.folds):
        inside = [f for f in scored if fold_of[f] == fold]
        others = [f for f in scored if fold_of[f] != fold]
        setting = choose(scores, others, settings)
        chosen.update(dict.fromkeys(inside, setting))
        dates = sorted({sheet[f].date for f in inside})
        print(f'  fold {fold}: {len(inside):3d} flights, {dates[0]} to {dates[-1]}: '
              + ', '.join(f'{k.split(".")[1]} {v}' for k, v in zip(GRID, setting)))

    print('\nthe consumption rate against the mean over the next H seconds, every sample in '
          'the air, MAPE % per flight averaged over flights (flights scored)')
    print(f'{"estimator":40s}' + ''.join(f'{h:>16s}' for h in HORIZONS))
    for name in PX4:
        print(f'{name:40s}' + ''.join(_cell([scores[f].px4[name].get(h, math.nan)
                                             for f in scored]) for h in HORIZONS))
    print(f'{"learning on, cold start, chosen by day":40s}' + ''.join(
        _cell([scores[f].rate[chosen[f]].get(h, math.nan) for f in scored])
        for h in HORIZONS))

    regimes = ('every sample', *REGIME_NAMES)
    print('\nthe published power against the measured power at each battery sample in the '
          'air, MAPE % per flight averaged over flights (flights scored)')
    print(f'{"power":32s}' + ''.join(f'{r:>16s}' for r in regimes))
    for name, table in ((POWERS[0], {f: scores[f].predicted for f in scored}),
                        (POWERS[1], {f: scores[f].adapted[chosen[f]] for f in scored})):
        print(f'{name:32s}' + ''.join(_cell([table[f].get(r, math.nan) for f in scored])
                                      for r in regimes))

    print('\nper flying day: the mean over its flights of the signed energy error in the '
          'air, %')
    print(f'{"date":12s}{"flights":>8s}{"predicted":>12s}{"adapted":>10s}')
    days: Dict[str, List[int]] = {}
    for f in scored:
        days.setdefault(sheet[f].date, []).append(f)
    means = []
    for date, flights in sorted(days.items()):
        adapted = _mean([scores[f].energy[chosen[f]] for f in flights])
        means.append(adapted)
        print(f'{date:12s}{len(flights):8d}'
              f'{_mean([scores[f].predicted_energy for f in flights]):+12.2f}{adapted:+10.2f}')
    print(f"adapted, the days' means: from {min(means):+.2f} to {max(means):+.2f} %")
    return 0


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'learning_days.py'))
