#!/usr/bin/env python3
"""
Does learning make a fitted file worse? Every flight scored once, by a file not fitted on it.

evaluation/px4_comparison.py answers it on the split rule's 26 evaluation flights, which
leaves wide intervals. This benchmark cuts the CMU Matrice 100 flights into folds by
date, fits a file on all the other folds (``uav-power fit``'s path, fit_job.fit_bags, from
config/dji_matrice100_base.yaml, so each file has the prior that ``fit`` writes; with the
measured/predicted ratio pinned at 1, as in the shipped config/dji_matrice100.yaml), and
scores each fold's flights with its file, learning off and on, as px4_comparison.py
scores them (the consumption rate against the mean over the next 30, 60 and 120 s and
to landing; each flight from a cold start, and chained in date order through its fold).
So every flight is scored, each by a file fitted on other days.

**The fold rule.** The flying dates in order, each date's flights kept together; a date
goes to fold k when the flights of the dates before it are at least k fifths and less
than k + 1 fifths of all. Ground tests are left out (they are not converted).

Usage: python evaluation/learning_folds.py --data ../shared/data/cmu_m100 [--work DIR]
       [--folds N] [--flights all|fitting] [--param NAME=VALUE]...
"""

import argparse
from pathlib import Path
import sys
import tempfile
import time
from typing import Dict, List, Tuple

from cmu_m100 import (  # noqa: I100
    add_data_arguments, converted_flights, is_evaluation, run_reporting_errors)
from px4_comparison import (
    ESTIMATORS, HORIZONS, no_errors, paired_difference, print_differences, print_errors,
    score_flight, SUBSETS)
from uav_power_estimator.core.config import apply_overrides, read_parameter_file
from uav_power_estimator.jobs.fit import fit_bags

ROOT = Path(__file__).resolve().parents[1]

BASE = ROOT / 'config' / 'dji_matrice100_base.yaml'
#: The shipped fitted file's ratio: pinned at 1 (evaluation/cmu_m100.py says why).
PINNED = {'estimator.ratio_min': 1.0, 'estimator.ratio_max': 1.0}


def date_folds(dates: Dict[int, str], folds: int) -> Dict[int, int]:
    """Return each flight's fold (the fold rule of the module docstring)."""
    count = len(dates)
    fold_of_date: Dict[str, int] = {}
    before = 0
    for date in sorted(set(dates.values())):
        fold_of_date[date] = min(folds - 1, before * folds // count)
        before += sum(1 for d in dates.values() if d == date)
    return {flight: fold_of_date[date] for flight, date in dates.items()}


def main() -> int:
    """Fit and score fold by fold; print the tables over every flight."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    parser.add_argument('--folds', type=int, default=5, help='folds by date (default 5)')
    parser.add_argument('--flights', choices=('all', 'fitting'), default='all',
                        help='every flight, or the fitting flights of the split rule only '
                             '(choices of settings are made on these)')
    parser.add_argument('--param', action='append', default=[], metavar='NAME=VALUE',
                        help="override a parameter of each fold's file")
    args = parser.parse_args()
    started = time.perf_counter()
    sheet, bags, _context = converted_flights(Path(args.data), args.work)
    if args.flights == 'fitting':
        bags = {f: bag for f, bag in bags.items() if not is_evaluation(f, sheet[f].route)}
    fold = date_folds({f: sheet[f].date for f in bags}, args.folds)
    base_values = read_parameter_file(BASE)
    errors = no_errors()
    folder = Path(tempfile.mkdtemp(prefix='learning_folds_'))
    per_fold: List[Tuple[int, Dict[str, float]]] = []
    for k in range(args.folds):
        held = sorted((f for f in bags if fold[f] == k), key=lambda f: (sheet[f].date, f))
        if not held:
            continue
        training = [f for f in sorted(bags) if fold[f] != k]
        job = fit_bags([bags[f] for f in training], base_values, source=str(BASE))
        values = apply_overrides(dict(job.values, **PINNED), args.param)
        fold_errors = no_errors()
        chained_from = None
        for flight in held:
            chained_from = score_flight(
                fold_errors, flight, bags[flight],
                dict(values, **{'airframe.payload_kg': sheet[flight].payload_kg}),
                folder / f'learned_{k}.yaml', chained_from)
        for subset in SUBSETS:
            for name in ESTIMATORS:
                for h in HORIZONS:
                    errors[subset][name][h].update(fold_errors[subset][name][h])
        every = fold_errors[SUBSETS[0]]
        per_fold.append((k, {h: paired_difference(every[ESTIMATORS[4]][h],
                                                  every[ESTIMATORS[2]][h])[1]
                             for h in HORIZONS}))
        dates = sorted({sheet[f].date for f in held})
        print(f'fold {k}: {dates[0]} to {dates[-1]}, {len(held)} flights scored by a file '
              f'fitted on {len(training)}; '
              f'{time.perf_counter() - started:.0f} s', flush=True)
    overrides = f', with {", ".join(args.param)}' if args.param else ''
    print(f'\n{len(fold)} flights ({args.flights}) in {args.folds} folds by date, each scored '
          f'by a file fitted on the other folds{overrides}; '
          f'{time.perf_counter() - started:.0f} s\n')
    print_errors(errors)
    print_differences(errors)
    print('\nlearning on (cold start) less learning off, every sample, the mean of each fold:')
    print(f'{"fold":8s}' + ''.join(f'{h:>12s}' for h in HORIZONS))
    for k, row in per_fold:
        print(f'{k:<8d}' + ''.join(f'{row[h]:+12.2f}' for h in HORIZONS))
    return 0


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'learning_folds.py'))
