#!/usr/bin/env python3
"""
What ``uav-power fit --choose`` gives a user: the file fitted with and without each stage.

Both files are fitted by ``uav-power fit``'s code (``fit_job.fit_bags``, its defaults but
``--choose``) from config/dji_matrice100_base.yaml on the split rule's fitting flights
(``datasets.cmu_m100.is_evaluation``), and each evaluation flight is replayed once with
each file through ``uav-power replay``'s code (learning on, from a cold start). Printed:
the power MAPE of ``power/adapted`` (the headline) and ``power/predicted`` on the samples
that count, mean over the flights and over those on routes the fit never saw, and each
fit's time (the fits run one after the other on the same machine: compare their ratio).

Usage: python evaluation/fit_choice.py --data ../shared/data/cmu_m100 [--work DIR]
"""

import argparse
from pathlib import Path
import sys
import tempfile
import time
from typing import Dict

from cmu_m100 import (  # noqa: I100
    add_data_arguments, BASE, converted_flights, mean_mape, replay_columns,
    run_reporting_errors, SEEN_ROUTES)
from uav_power_estimator.core.config import config_from_mapping, read_parameter_file
from uav_power_estimator.datasets.cmu_m100 import is_evaluation
from uav_power_estimator.jobs.choose import DEFAULT_STAGES, STAGES
from uav_power_estimator.jobs.fit import fit_bags
from uav_power_estimator.sources.flights import read_flight

#: The variants fitted: ``--choose none``, the lead and the thrust, and the default (every
#: stage).
VARIANTS = {names: tuple(STAGES[s] for s in names.split(',')) if names != 'none' else ()
            for names in ('none', 'lead,thrust', ','.join(DEFAULT_STAGES))}


def main() -> int:
    """Fit both files, score them, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    args = parser.parse_args()
    sheet, bags, _context = converted_flights(Path(args.data), args.work)
    base_values = read_parameter_file(BASE)
    fit_set = [f for f in sorted(bags) if not is_evaluation(f, sheet[f].route)]
    eval_set = [f for f in sorted(bags) if is_evaluation(f, sheet[f].route)]
    unseen = [f for f in eval_set if sheet[f].route not in SEEN_ROUTES]
    flights = {f: read_flight(bags[f], config_from_mapping(dict(
        base_values, **{'airframe.payload_kg': sheet[f].payload_kg}))).samples
        for f in eval_set}
    print(f'fit on {len(fit_set)} flights, scored on {len(eval_set)} ({len(unseen)} on '
          'unseen routes)')
    rows: Dict[str, Dict[str, float]] = {}
    with tempfile.TemporaryDirectory(prefix='fit_choice_') as folder:
        for name, stages in VARIANTS.items():
            started = time.perf_counter()
            job = fit_bags([bags[f] for f in fit_set], base_values, source=str(BASE),
                           stages=stages,
                           log=lambda line: print(line) if 'choice' in line else None)
            seconds = time.perf_counter() - started
            tables = replay_columns(job.values, eval_set, flights, bags, sheet,
                                    Path(folder) / 'replay.csv',
                                    ('adapted_power_w', 'predicted_power_w'))
            rows[name] = {'seconds': seconds}
            for column in ('adapted_power_w', 'predicted_power_w'):
                for label, numbers in (('all', eval_set), ('unseen', unseen)):
                    rows[name][f'{column} {label}'] = mean_mape(
                        {f: tables[f][column] for f in numbers}, flights)
            model = config_from_mapping(job.values).model
            print(f'--choose {name}: lead {model.power_lead_s:g} s, window '
                  f'{model.acceleration_window_s:g} s, thrust {model.thrust_exponent:g}; '
                  f'fit {seconds:.0f} s')
    print(f'\n{"--choose":>12} {"adapted %":>10} {"unseen":>8} {"predicted %":>12} '
          f'{"unseen":>8} {"fit s":>7}')
    for name, row in rows.items():
        print(f'{name:>12} {row["adapted_power_w all"]:10.2f} '
              f'{row["adapted_power_w unseen"]:8.2f} {row["predicted_power_w all"]:12.2f} '
              f'{row["predicted_power_w unseen"]:8.2f} {row["seconds"]:7.0f}')
    return 0


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'fit_choice.py'))
