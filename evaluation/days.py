#!/usr/bin/env python3
"""
Every figure on days nobody tuned on: cross-validation grouped by date, nested.

Flights of one day share their weather, so a split that puts a day's flights on both sides
carries the day into the score. Here every CMU Matrice 100 flight (the ground tests fly
nothing and are left out) is scored by files made without its day: the flying dates, in
order and each kept whole, are cut into ``--folds`` folds (learning_folds.date_folds),
and for each fold everything is made again on the other folds' flights alone:

- the shipped file's fit (cmu_m100.fit_shipped: the generic 3-D fit, the kinetic-energy
  term, the power lead and the acceleration window chosen by replay on those flights, the
  ratio pinned at 1, the learning's prior, the thrust's exponent and the learning's
  settings (:data:`LEARNING`, :func:`learning_stage`), chosen by replay);
- the missions' kinematics, their error models (grouped by day,
  core.mission.calibrate.error_model) and ``mission.evidence_fraction``, chosen on those
  flights (mission_energy.fit_mission_values);

and the fold's own flights are scored once, with what a user receives: the replay's CSV
(``uav-power replay``, learning on as shipped, each flight from a cold start) and the
plan's energy, duration and bound (``uav-power plan``'s code), as cmu_m100.py and
mission_energy.py score them.

**Measures**, per flight: the power MAPE of ``power/adapted`` (the headline) and of
``power/predicted`` on the samples that count (more than 7 m above take-off, no current
dropout), the absolute energy error of each in the air; the remaining mission's energy
MAPE, the return energy's on the leg home and with the final descent (flown at the
commanded speed); the plan's absolute energy and duration errors; whether the bound held
and by how much it over-estimated. "Unseen routes" are the flights whose route no
training flight of their fold flew.

**Each measure three ways:** the mean over flights; a 95 % interval over days (the 2.5th
and 97.5th percentiles of that mean over 2,000 draws of the days with replacement, each
day with all its flights; seed 0); and the worst day (the day whose flights' mean is
worst). The bound's coverage is also given per fold.

``--records DIR`` keeps each fold's per-flight records there (``fold_K.json``) as the fold
ends, and a later run with the same folder reads the folds it finds instead of running
them again: empty the folder after a change of code or options.

Usage: python evaluation/days.py --data ../shared/data/cmu_m100 [--work DIR] [--folds N]
       [--jobs N] [--records DIR] [--param NAME=VALUE]...
"""

import argparse
from concurrent.futures import ProcessPoolExecutor
import dataclasses
import json
import math
import multiprocessing
from pathlib import Path
import sys
import tempfile
import time
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from cmu_m100 import (  # noqa: I100
    add_data_arguments, BASE, converted_flights, fit_shipped, LEARNING, replay_columns,
    run_reporting_errors)
from learning_folds import date_folds
from mission_energy import (
    _bag_series, BEFORE, DURING, fit_mission_values, mission_bags, score_mission_flight)
from uav_power_estimator.core.atomic import atomic_output
from uav_power_estimator.core.config import (
    apply_overrides, config_from_mapping, read_parameter_file)
from uav_power_estimator.core.evaluation import flight_errors, metric_mask
from uav_power_estimator.core.integrals import cumulative_integral
from uav_power_estimator.core.jsonfile import json_safe
from uav_power_estimator.jobs.choose import Stage
from uav_power_estimator.sources.flights import config_for_bag, read_flight

#: Fewer samples that count than this, and a flight's power is not scored.
MIN_SCORED = 20
#: The measures, their labels and whether a higher value is worse.
MEASURES: Tuple[Tuple[str, str, bool], ...] = (
    ('adapted', 'power MAPE, power/adapted (shipped file)', True),
    ('predicted', 'power MAPE, power/predicted', True),
    ('adapted_energy', 'energy error per flight, power/adapted', True),
    ('predicted_energy', 'energy error per flight, power/predicted', True),
    ('remaining', 'remaining-mission energy MAPE', True),
    ('return', 'return energy MAPE, the leg home', True),
    ('return_landing', 'return energy MAPE, leg home and final descent', True),
    ('px4_return_landing', "  PX4's RTL estimate as energy, the same", True),
    ('ours', 'plan energy, absolute error', True),
    ('duration', 'plan duration, absolute error', True),
    ('covered', '95 % bound: flights covered', False),
    ('over', '95 % bound: mean over-estimate', True),
)
Record = Dict[str, object]


def every_fold_chance(sizes: Sequence[int], miss: float, share: float = 0.95) -> float:
    """
    Return the chance that every fold has ``share`` of its flights covered.

    Each flight is missed with probability ``miss``, independently of the others
    (binomial): a fold of n flights may miss n - ceil(share n) of them.
    """
    chance = 1.0
    for n in sizes:
        allowed = n - math.ceil(share * n - 1e-9)
        chance *= sum(math.comb(n, m) * miss ** m * (1.0 - miss) ** (n - m)
                      for m in range(allowed + 1))
    return chance


def learning_stage(given: Sequence[str]) -> Optional[Stage]:
    """
    Return :data:`LEARNING` without the settings given on the command line (None: no choice).

    The fold's fit (:func:`cmu_m100.fit_shipped`) chooses them on every second training
    flight, as the shipped file's: the file was fitted on those flights, so the choice sees
    them at their best; it is made inside the training folds, not on days the file has
    never seen.
    """
    candidates = tuple({name: value for name, value in candidate.items() if name not in given}
                       for candidate in LEARNING.candidates)
    unique = tuple(dict(items) for items in dict.fromkeys(
        tuple(candidate.items()) for candidate in candidates if candidate))
    return dataclasses.replace(LEARNING, candidates=unique) if unique else None


def fold_records(k: int, data: str, work: str, folds: int, overrides: Sequence[str]
                 ) -> Tuple[List[Record], List[str]]:
    """Fit on every fold but ``k``; score fold ``k``'s flights. Returns records and log."""
    lines: List[str] = []
    sheet, bags, _context = converted_flights(Path(data), work)
    missions = mission_bags(Path(data), sheet, bags)
    fold = date_folds({f: sheet[f].date for f in bags}, folds)
    base_values = read_parameter_file(BASE)
    flights = {f: read_flight(bag, config_from_mapping(dict(
        base_values, **{'airframe.payload_kg': sheet[f].payload_kg}))).samples
        for f, bag in bags.items()}
    training = [f for f in sorted(bags) if fold[f] != k]
    held = [f for f in sorted(bags) if fold[f] == k]
    routes = {sheet[f].route for f in training}
    with tempfile.TemporaryDirectory(prefix=f'days_{k}_') as folder:
        stage = learning_stage([override.split('=', 1)[0] for override in overrides])
        fitted = fit_shipped(flights, bags, sheet, training, base_values, Path(folder),
                             learning=stage, log=lines.append)
        values = apply_overrides(fitted.values, overrides)
        learning = ', '.join(f'{name.split(".")[1]} {values[name]:g}'
                             for name in (stage.candidates[0] if stage else ()))
        tables = replay_columns(values, held, flights, bags, sheet,
                                Path(folder) / 'replay.csv',
                                ('adapted_power_w', 'predicted_power_w'))
    records: Dict[int, Record] = {}
    for f in held:
        s = flights[f]
        record: Record = {'flight': f, 'day': sheet[f].date, 'fold': k,
                          'unseen': sheet[f].route not in routes}
        for name, column in (('adapted', 'adapted_power_w'),
                             ('predicted', 'predicted_power_w')):
            estimate = tables[f][column]
            mask = metric_mask(s) & np.isfinite(estimate)
            if np.count_nonzero(mask) >= MIN_SCORED:
                mape, energy = flight_errors(s.stamp_s[mask], s.measured_power_w[mask],
                                             estimate[mask])
                record[name], record[f'{name}_energy'] = mape, energy
        mask = metric_mask(s) & np.isfinite(tables[f]['adapted_power_w'])
        if np.count_nonzero(mask) >= MIN_SCORED:
            measured = cumulative_integral(s.stamp_s[mask], s.measured_power_w[mask])[-1]
            adapted = cumulative_integral(s.stamp_s[mask],
                                          tables[f]['adapted_power_w'][mask])[-1]
            record['adapted_signed'] = (adapted - measured) / measured * 100.0
        records[f] = record
    mission_training = [f for f in training if f in missions]
    data_of = {f: read_flight(missions[f], config_for_bag(values, missions[f]))
               for f in missions if fold[f] != k or f in held}
    series = {f: _bag_series(missions[f]) for f in data_of}
    mission_values, flat = fit_mission_values(values, data_of, missions, sheet,
                                              mission_training, series, log=lines.append)
    for f in held:
        if f not in missions:
            continue
        before: Dict[str, List[float]] = {name: [] for name in BEFORE}
        during: Dict[str, List[float]] = {name: [] for name in DURING}
        row = score_mission_flight(f, missions[f], data_of[f].samples, sheet[f],
                                   mission_values, flat, series[f], before, during)
        records[f]['plan_signed'] = row[4]
        for name, got in list(before.items()) + list(during.items()):
            records[f][name] = got[0]
    lines.append(f'fold {k}: {min(sheet[f].date for f in held)} to '
                 f'{max(sheet[f].date for f in held)}, {len(held)} flights scored, fitted '
                 f'on {len(training)} (lead {fitted.chosen["model.power_lead_s"]:g} s, '
                 f'window {fitted.chosen["model.acceleration_window_s"]:g} s, '
                 f'thrust {fitted.values["model.thrust_exponent"]:g}, '
                 f'learning {learning or "given"}, '
                 f'evidence_fraction {mission_values["mission.evidence_fraction"]:g}, '
                 f'plan p95 {mission_values["mission.energy_error_p95"]:+.3f})')
    return list(records.values()), lines


def _value(record: Record, name: str) -> float:
    """Return a record's measure, NaN when it has none (or null, read back from JSON)."""
    value = record.get(name)
    return math.nan if value is None else float(value)  # type: ignore[arg-type]


def three_ways(records: List[Record], name: str, worst_high: bool, *,
               draws: int = 2000) -> Tuple[float, float, float, float, str, int]:
    """Return the mean over flights, the 95 % interval over days, the worst day, its date."""
    scored = [(str(r['day']), _value(r, name)) for r in records
              if math.isfinite(_value(r, name))]
    if not scored:
        return (math.nan,) * 4 + ('', 0)  # type: ignore[return-value]
    days = sorted({day for day, _ in scored})
    by_day = [np.array([v for d, v in scored if d == day]) for day in days]
    mean = float(np.mean([v for _, v in scored]))
    generator = np.random.default_rng(0)
    means = []
    for _ in range(draws):
        pick = generator.integers(0, len(days), len(days))
        means.append(float(np.mean(np.concatenate([by_day[i] for i in pick]))))
    day_means = np.array([values.mean() for values in by_day])
    worst = int(np.argmax(day_means) if worst_high else np.argmin(day_means))
    low, high = np.percentile(means, [2.5, 97.5])
    return mean, float(low), float(high), float(day_means[worst]), days[worst], len(scored)


def report(records: List[Record], folds: int, overrides_given: Sequence[str],
           elapsed_s: float) -> None:
    """Print the tables of the module's docstring."""
    overrides = f', with {", ".join(overrides_given)}' if overrides_given else ''
    print(f'\n{len(records)} flights in {folds} folds by date{overrides}; '
          f'{elapsed_s:.0f} s\n')
    header = (f'{"measure":58s} {"flights":>7s} {"mean":>7s} {"95 % over days":>16s} '
              f'{"worst day":>20s}')
    print(header)
    print('-' * len(header))
    unseen = [r for r in records if r['unseen']]
    for subset, label in ((records, ''), (unseen, ' (unseen routes)')):
        for name, text, worse_high in MEASURES:
            if subset is unseen and name not in ('adapted', 'predicted', 'adapted_energy'):
                continue
            mean, low, high, worst, day, count = three_ways(subset, name, worse_high)
            scale = 100.0 if name == 'covered' else 1.0
            print(f'{text + label:58s} {count:7d} {mean * scale:7.2f} '
                  f'{low * scale:7.2f}..{high * scale:<7.2f} {worst * scale:9.2f} {day:>10s}')
    print('\nthe bound per fold: flights covered / scored')
    sizes = []
    for k in range(folds):
        got = [_value(r, 'covered') for r in records
               if r['fold'] == k and math.isfinite(_value(r, 'covered'))]
        if got:
            print(f'  fold {k}: {sum(got):.0f} / {len(got)} ({100 * np.mean(got):.1f} %)')
            sizes.append(len(got))
    chances = ', '.join(f'{miss:g}: {100 * every_fold_chance(sizes, miss):.1f} %'
                        for miss in (0.05, 0.02, 0.01, 0.005))
    print('  the chance that every fold has 95 % covered, each flight missed with probability '
          f'p, independently: {chances}')
    print('\nper day: flights, the mean signed energy error % of power/adapted in the air '
          "and of the plan (the day's shared error)")
    for day in sorted({str(r['day']) for r in records}):
        own = [r for r in records if r['day'] == day]
        adapted = [v for v in (_value(r, 'adapted_signed') for r in own) if math.isfinite(v)]
        plans = [v for v in (_value(r, 'plan_signed') for r in own) if math.isfinite(v)]
        print(f'  {day}: {len(own):3d} flights, power/adapted energy '
              f'{np.mean(adapted) if adapted else math.nan:+6.2f} %, plan '
              f'{np.mean(plans) if plans else math.nan:+6.2f} %')


def main() -> int:
    """Run the folds and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    parser.add_argument('--folds', type=int, default=8, help='folds by date (default 8)')
    parser.add_argument('--jobs', type=int, default=2, help='folds run at once (default 2)')
    parser.add_argument('--param', action='append', default=[], metavar='NAME=VALUE',
                        help="override a parameter of each fold's file")
    parser.add_argument('--records', help="folder of the folds' records (kept, reused)")
    args = parser.parse_args()
    started = time.perf_counter()
    work = args.work or tempfile.mkdtemp(prefix='days_')
    sheet, bags, _context = converted_flights(Path(args.data), work)
    mission_bags(Path(args.data), sheet, bags)  # the plans, once, before the folds
    print(f'{len(bags)} flights on {len({sheet[f].date for f in bags})} days, '
          f'{args.folds} folds by date; {time.perf_counter() - started:.0f} s', flush=True)
    records: List[Record] = []
    kept = Path(args.records) if args.records else None
    if kept is not None:
        kept.mkdir(parents=True, exist_ok=True)
    to_run = []
    for k in range(args.folds):
        saved = kept / f'fold_{k}.json' if kept is not None else None
        if saved is not None and saved.exists():
            records.extend(json.loads(saved.read_text(encoding='utf-8')))
            print(f'fold {k}: read from {saved}')
        else:
            to_run.append(k)
    context = multiprocessing.get_context('fork')
    with ProcessPoolExecutor(max_workers=max(1, args.jobs), mp_context=context) as pool:
        futures = {k: pool.submit(fold_records, k, args.data, work, args.folds, args.param)
                   for k in to_run}
        for k, future in futures.items():
            got, lines = future.result()
            records.extend(got)
            print('\n'.join(lines), flush=True)
            if kept is not None:
                with atomic_output(kept / f'fold_{k}.json') as stream:
                    json.dump(json_safe(got), stream)
    report(records, args.folds, args.param, time.perf_counter() - started)
    return 0


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'days.py'))
