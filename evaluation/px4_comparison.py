#!/usr/bin/env python3
"""
Compare the node's power estimate with PX4's averaged-current estimate on real flights.

PX4 (src/lib/battery/battery.cpp, computeRemainingTime) predicts the time remaining as
remaining charge / averaged current: a first-order low-pass filter of the discharge
current with a 50 s time constant, updated only while armed, started at the parameter
BAT_AVRG_CURRENT (15 A by default). power_estimator predicts it as usable energy / power
estimate, the model's power at the current velocity times a smoothed measured/predicted
ratio (5 s). With the remaining charge or energy known, the relative error of either time
remaining is that of its consumption rate. So the benchmark scores each rate against
what the flight really drew next: at every sample in the air, the mean current or power
over the next H seconds (and until landing), as mean absolute percentage error per
flight, averaged over flights.

Flights: the evaluation flights of evaluation/cmu_m100.py (its split rule), which the
shipped config/dji_matrice100.yaml was not fitted on, each with its payload. "In the
air" is the evaluation protocol's: more than 7 m above take-off, current dropouts left
out. PX4 counts as armed from the first sample above 100 W (the motors spinning up).

Estimators:

- PX4, BAT_AVRG_CURRENT 15 A (its default);
- PX4, BAT_AVRG_CURRENT set to this airframe's hover current (a tuned PX4: the hover
  tests' 477 W at the flight's median voltage);
- power_estimator: the ``power_estimate_w`` it publishes with each time remaining (the
  replay CSV's column, which ``endurance/time_remaining`` divides the usable energy by),
  fed the bag the way ``uav-power replay`` feeds it (``sources.flights.read_endurance``,
  equal to the CSV sample by sample: ``test/jobs/test_published_outputs.py``):
  - learning off: the model's power of level flight at the current horizontal speed,
    times the measured/predicted ratio learned in steady level flight, with the ratio as
    the file sets it (pinned at 1 in config/dji_matrice100.yaml) and free (clamped to 0.5
    to 2, the defaults);
  - learning on (the default, core/learning.py): the learned model's power of level
    flight, each flight from a cold start (the file's own prior), and chained: the
    flights in date order (then by number), each starting from the learned file the
    previous one wrote (core/learned_file.py, written and read back as the node does).

Last, learning on against learning off (ratio as configured) flight by flight: the mean
of each flight's difference of MAPE and its 95 % bootstrap interval over the flights; and
the power the node publishes, ``power/adapted`` (cold start and chained) beside the
unadapted ``power/predicted``, against the measured power at each battery sample in the
air, as MAPE per flight by regime (core.dataset.classify), averaged over flights.

Usage: python evaluation/px4_comparison.py --data ../shared/data/cmu_m100 [--work DIR]
       [--flights evaluation|fitting] [--params FILE] [--param NAME=VALUE]...
"""

import argparse
import math
from pathlib import Path
import sys
import tempfile
import time
from typing import Dict, List, Optional, Tuple

import numpy as np

from cmu_m100 import (  # noqa: I100
    add_data_arguments, converted_flights, is_evaluation, run_reporting_errors)
from uav_power_estimator.core.config import apply_overrides, config_from_mapping
from uav_power_estimator.core.config import read_parameter_file
from uav_power_estimator.core.dataset import at_stamps, classify
from uav_power_estimator.core.evaluation import (
    armed_from_power, cumulative_integral, future_means, metric_mask, px4_average_current,
    PX4_DEFAULT_AVERAGE_CURRENT_A)
from uav_power_estimator.core.learned_file import (
    read_learned_state, write_learned_file)
from uav_power_estimator.core.learning import LearnedState
from uav_power_estimator.core.regime_rule import REGIME_NAMES
from uav_power_estimator.sources.flights import (
    EnduranceTrace, read_endurance, read_flight)

ROOT = Path(__file__).resolve().parents[1]

PARAMS = ROOT / 'config' / 'dji_matrice100.yaml'
#: Mean electrical power of the hover tests, flights 221 to 224 (the data set's README).
HOVER_TEST_POWER_W = 477.0
HORIZONS_S = (30.0, 60.0, 120.0)


def paired_difference(a: Dict[int, float], b: Dict[int, float], *, resamples: int = 10_000,
                      seed: int = 0) -> Tuple[float, float, float]:
    """
    Return the 2.5 % point, the mean and the 97.5 % point of mean(a - b) over flights.

    Over the flights both score; the interval is a bootstrap over those flights.
    """
    shared = sorted(set(a) & set(b))
    if not shared:
        return math.nan, math.nan, math.nan
    difference = np.array([a[f] - b[f] for f in shared])
    draws = np.random.default_rng(seed).integers(0, len(shared), (resamples, len(shared)))
    means = difference[draws].mean(axis=1)
    return (float(np.percentile(means, 2.5)), float(difference.mean()),
            float(np.percentile(means, 97.5)))


def chained_replay(bag: Path, config, learned_file: Path, start
                   ) -> Tuple[EnduranceTrace, LearnedState]:
    """
    Replay a flight from the learned state ``start`` (None: the file's own prior).

    Its learned file is written and read back, as the node writes it and the next flight
    loads it: return the trace and the state the next flight starts from.
    """
    trace = read_endurance(bag, config, learned=start)
    write_learned_file(learned_file, config, trace.learned)
    return trace, read_learned_state(learned_file)


#: The estimators scored, in the tables' order.
ESTIMATORS = ('PX4, BAT_AVRG_CURRENT 15 A (default)', 'PX4, BAT_AVRG_CURRENT = hover current',
              'learning off, ratio as configured', 'learning off, ratio free (0.5 to 2)',
              'learning on, cold start', 'learning on, chained')
HORIZONS = (*(f'{h:.0f} s' for h in HORIZONS_S), 'to landing')
SUBSETS = ('every sample in the air', 'level flight only (forward and hover samples)')
#: errors[subset][estimator][horizon][flight]: a flight's MAPE %.
Errors = Dict[str, Dict[str, Dict[str, Dict[int, float]]]]
#: The published powers scored against the measured power, and the regimes they are by.
POWERS = ('power/predicted (unadapted)', 'power/adapted, cold start', 'power/adapted, chained')
POWER_REGIMES = ('every sample', *REGIME_NAMES)
#: power_errors[power][regime][flight]: a flight's MAPE %.
PowerErrors = Dict[str, Dict[str, Dict[int, float]]]


def no_power_errors() -> PowerErrors:
    """Return an empty table of the powers' errors."""
    return {name: {regime: {} for regime in POWER_REGIMES} for name in POWERS}


def regime_mapes(samples, mask: np.ndarray, estimate: np.ndarray) -> Dict[str, float]:
    """Return a power's MAPE % against the measured power by regime (20 samples or more)."""
    power = samples.measured_power_w
    regimes = classify(samples)
    out = {}
    for regime in POWER_REGIMES:
        rows = mask & np.isfinite(estimate) & np.isfinite(power)
        if regime != POWER_REGIMES[0]:
            rows &= regimes == regime
        if np.count_nonzero(rows) >= 20:
            out[regime] = float(np.mean(np.abs(estimate[rows] - power[rows])
                                        / power[rows])) * 100.0
    return out


def score_powers(power_errors: PowerErrors, flight: int, samples, mask: np.ndarray,
                 cold: EnduranceTrace, chained: EnduranceTrace) -> None:
    """Score the published powers of one flight against its measured power, by regime."""
    stamp = samples.stamp_s
    estimates = (at_stamps(stamp, cold.stamp_s, cold.predicted_power_w),
                 at_stamps(stamp, cold.stamp_s, cold.adapted_power_w),
                 at_stamps(stamp, chained.stamp_s, chained.adapted_power_w))
    for name, estimate in zip(POWERS, estimates):
        for regime, error in regime_mapes(samples, mask, estimate).items():
            power_errors[name][regime][flight] = error


def no_errors() -> Errors:
    """Return an empty table of errors."""
    return {subset: {n: {h: {} for h in HORIZONS} for n in ESTIMATORS} for subset in SUBSETS}


def future_truths(t_air: np.ndarray, p_air: np.ndarray, i_air: np.ndarray
                  ) -> List[Tuple[np.ndarray, Dict[str, np.ndarray]]]:
    """
    Return, per horizon of :data:`HORIZONS`, the samples scored and what was drawn next.

    Over the samples in the air only (dropouts left out), as the metrics: the mean power
    and current over the next H seconds, and until landing (the mean over what is left of
    the flight in the air, from 30 s before it). A horizon with fewer than 20 samples to
    score has none.
    """
    end = t_air[-1]
    out = []
    for horizon in [*HORIZONS_S, math.inf]:
        if math.isinf(horizon):
            cumulative_p = cumulative_integral(t_air, p_air)
            cumulative_i = cumulative_integral(t_air, i_air)
            span = end - t_air
            with np.errstate(invalid='ignore', divide='ignore'):
                true_p = (cumulative_p[-1] - cumulative_p) / span
                true_i = (cumulative_i[-1] - cumulative_i) / span
            valid = span >= 30.0
        else:
            true_p = future_means(t_air, p_air, end, horizon)
            true_i = future_means(t_air, i_air, end, horizon)
            valid = np.isfinite(true_p)
        if np.count_nonzero(valid) < 20:
            valid = np.zeros_like(valid)
        out.append((valid, {'power': true_p, 'current': true_i}))
    return out


def rate_mape(rate: np.ndarray, truth: np.ndarray, rows: np.ndarray) -> float:
    """Return the MAPE % of a rate against the truth over rows (NaN under 20 of them)."""
    ok = rows & np.isfinite(rate)
    if np.count_nonzero(ok) < 20:
        return math.nan
    return float(np.mean(np.abs(rate[ok] - truth[ok]) / truth[ok])) * 100.0


def score_flight(errors: Errors, flight: int, bag: Path, flight_values: Dict,
                 learned_file: Path, chained_from,
                 power_errors: Optional[PowerErrors] = None) -> LearnedState:
    """
    Score one flight's estimators into ``errors``; return the state the chain goes on from.

    :param flight_values: the airframe file's values with the flight's payload.
    :param chained_from: the learned state the flight starts from when chained (None:
        the file's own prior).
    """
    names = ESTIMATORS
    off = {'learning.enabled': False}
    config = config_from_mapping(dict(flight_values, **off))
    samples = read_flight(bag, config).samples
    mask = metric_mask(samples)
    learning = config_from_mapping(dict(flight_values, **{'learning.enabled': True}))
    chained, chained_from = chained_replay(bag, learning, learned_file, chained_from)
    if np.count_nonzero(mask) < 100:
        return chained_from
    stamp, power = samples.stamp_s, samples.measured_power_w
    free = config_from_mapping(dict(flight_values, **off, **{
        'estimator.ratio_min': 0.5, 'estimator.ratio_max': 2.0}))
    configured, ratio_free = read_endurance(bag, config), read_endurance(bag, free)
    cold = read_endurance(bag, learning)
    if power_errors is not None:
        score_powers(power_errors, flight, samples, mask, cold, chained)
    # The aligned samples are the accepted battery messages, with the same stamps.
    voltage = at_stamps(stamp, configured.stamp_s, configured.voltage_v)
    current = power / voltage
    armed = armed_from_power(power)
    # What a user would set: the hover tests' power at this flight's median voltage.
    hover_a = HOVER_TEST_POWER_W / float(np.median(voltage[mask]))
    px4 = {names[0]: px4_average_current(stamp, current, armed,
                                         PX4_DEFAULT_AVERAGE_CURRENT_A),
           names[1]: px4_average_current(stamp, current, armed, hover_a)}
    estimate = np.column_stack([at_stamps(stamp, trace.stamp_s, trace.power_estimate_w)
                                for trace in (configured, ratio_free, cold, chained)])
    level = np.isin(classify(samples), ('forward', 'hover'))[mask]
    rates = ((names[0], px4[names[0]][mask], 'current'),
             (names[1], px4[names[1]][mask], 'current'),
             *((name, estimate[mask, k], 'power') for k, name in enumerate(names[2:])))
    for h, (valid, truths) in zip(HORIZONS, future_truths(stamp[mask], power[mask],
                                                          current[mask])):
        for name, rate, kind in rates:
            for subset, rows in zip(SUBSETS, (valid, valid & level)):
                error = rate_mape(rate, truths[kind], rows)
                if math.isfinite(error):
                    errors[subset][name][h][flight] = error
    return chained_from


def print_errors(errors: Errors) -> None:
    """Print each estimator's MAPE per horizon, averaged over the flights scored."""
    print('error of the consumption rate against the mean over the next H seconds, '
          'MAPE % per flight averaged over flights (flights scored)')
    for subset in SUBSETS:
        print(f'\n{subset}')
        print(f'{"estimator":40s}' + ''.join(f'{h:>16s}' for h in HORIZONS))
        for name in ESTIMATORS:
            cells = ''.join(f'{np.mean(list(v.values())):10.2f} ({len(v):3d})' if v
                            else f'{"-":>16s}' for v in errors[subset][name].values())
            print(f'{name:40s}{cells}')


def print_differences(errors: Errors) -> None:
    """Print learning on less learning off, flight by flight, with bootstrap intervals."""
    print('\nlearning on less learning off (ratio as configured), percentage points: the '
          "mean over flights of each flight's difference [95 % bootstrap interval]")
    print(f'{"":26s}' + ''.join(f'{h:>22s}' for h in HORIZONS))
    for subset, short in zip(SUBSETS, ('every sample', 'level flight')):
        for name in ESTIMATORS[4:]:
            cells = []
            for h in HORIZONS:
                low, mean, high = paired_difference(errors[subset][name][h],
                                                    errors[subset][ESTIMATORS[2]][h])
                cells.append(f'{mean:+7.2f} [{low:+5.2f},{high:+5.2f}]')
            print(f'{short:13s}{name.split(", ")[1]:13s}' + ''.join(cells))


def print_powers(power_errors: PowerErrors) -> None:
    """Print the published powers' MAPE by regime, averaged over the flights scored."""
    print('\nthe published power against the measured power at each battery sample in the '
          'air, MAPE % per flight averaged over flights (flights scored)')
    print(f'{"power":32s}' + ''.join(f'{r:>16s}' for r in POWER_REGIMES))
    for name in POWERS:
        cells = ''.join(f'{np.mean(list(v.values())):10.2f} ({len(v):3d})' if v
                        else f'{"-":>16s}' for v in power_errors[name].values())
        print(f'{name:32s}{cells}')


def main() -> int:
    """Score the estimators over the evaluation flights and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    parser.add_argument('--flights', choices=('evaluation', 'fitting'), default='evaluation',
                        help='which side of the split rule to score (choices of settings '
                             'are made on the fitting flights)')
    parser.add_argument('--params', default=str(PARAMS), metavar='FILE',
                        help='the airframe file (default config/dji_matrice100.yaml)')
    parser.add_argument('--param', action='append', default=[], metavar='NAME=VALUE',
                        help='override a parameter of that file')
    args = parser.parse_args()
    started = time.perf_counter()
    data = Path(args.data)
    sheet, bags, _context = converted_flights(data, args.work)
    values = apply_overrides(read_parameter_file(args.params), args.param)
    errors, power_errors = no_errors(), no_power_errors()
    evaluation = args.flights == 'evaluation'
    flights = sorted((f for f in bags if is_evaluation(f, sheet[f].route) == evaluation),
                     key=lambda f: (sheet[f].date, f))
    learned_file = Path(tempfile.mkdtemp(prefix='px4_comparison_')) / 'learned.yaml'
    chained_from = None
    for flight in flights:
        chained_from = score_flight(
            errors, flight, bags[flight],
            dict(values, **{'airframe.payload_kg': sheet[flight].payload_kg}),
            learned_file, chained_from, power_errors)
    overrides = f' with {", ".join(args.param)}' if args.param else ''
    print(f'{len(flights)} {args.flights} flights ({args.params}{overrides}), '
          f'{time.perf_counter() - started:.0f} s')
    print_errors(errors)
    print_differences(errors)
    print_powers(power_errors)
    print(f'\nchained: learned at the end {chained_from}')
    return 0


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'px4_comparison.py'))
