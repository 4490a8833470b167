#!/usr/bin/env python3
"""
The wind learned in flight against the CMU anemometer, and what the wind explains.

**The anemometer's wind.** The anemometer's direction (``wind_angle``) agrees with the
flight under no convention (docs/evaluation.md), but its magnitude does. So each flight's
wind is solved from the magnitude alone (datasets.cmu_anemometer, core.airspeed_wind:
a^2 = |v - w|^2 + k^2, least squares over the level flight's headings; level flight:
more than 10 m above take-off, slower than 0.5 m/s vertically, faster than 2 m/s
horizontally). It is steady over the flight, and taken where both components are known
within ``REFERENCE_SD_MPS``.

**The wind learned in flight** (``learning.wind_sd_mps`` 5, the shipped file otherwise)
is read from ``uav-power replay``'s ``wind_east_mps,wind_north_mps``, twice: as the
filter holds it (``learning.wind_publish_sd_mps`` at its top, so that every row is
written) and as published (that threshold as shipped, or ``--publish-sd``). The held
wind's error is the mean, over the replay's rows after the first 60 s of level flight and
up to the last level sample, of the distance between it and the anemometer's wind, and
that distance at the last level sample; beside them, the error of saying "calm" (the
wind's own speed). The published wind is scored over the rows it is published on, from
the first level sample to the last, beside saying calm on the same rows.

**What the wind explains** (``--records DIR``, the per-flight records of
``days.py --records``): each measure's held-out signed error is regressed on the flight's
wind speed, the line fitted on the other folds' flights (the days.py folds) and scored on
the fold's own. It reports the share of the variance of the errors, per flight and of the
days' means, that the line removes out of fold; for the plans, also per class (plans
above ``mission.cruise_speed_limit_mps`` and the others).

**What the wind gives the model** (``--power``): each flight is replayed twice with the
shipped file, as it is and with its anemometer's wind as the measured wind (written into a
copy of its bag as a ``wind`` topic, ``use_wind`` on), and the power MAPE of
``power/adapted`` on the samples that count is set side by side, per commanded speed. A
steady wind known exactly: the most a measured wind could give this model.

``--plot PNG`` draws the learned wind's error against the wind's speed, per commanded
speed, and one fast flight's learned wind over time against the anemometer's.

**The plan in the wind** (``--plans``): each flight's plan is priced with the shipped file
in calm air and in the flight's anemometer wind (``uav-power plan --wind``), against the
energy and the time flown from take-off to touchdown, with ``--air-speed-limit`` as
``mission.air_speed_limit_mps``. A steady wind known before flight:
what a forecast as good as the anemometer would give the plan.

Usage: python evaluation/wind_check.py --data ../shared/data/cmu_m100 [--work DIR]
       [--records DIR] [--power] [--plans] [--plot PNG] [--jobs N] [--flights N...]
"""

import argparse
from concurrent.futures import ProcessPoolExecutor
import json
import math
from pathlib import Path
import sys
import tempfile
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from cmu_m100 import add_data_arguments, converted_flights, run_reporting_errors  # noqa: I100
from mission_energy import read_replay
from uav_power_estimator.core.airspeed_wind import AirspeedWind
from uav_power_estimator.core.config import apply_overrides, load_config, read_parameter_file
from uav_power_estimator.core.evaluation import flight_errors, metric_mask
from uav_power_estimator.core.mission.energy import mission_energy, Wind
from uav_power_estimator.core.mission.plan import read_mission
from uav_power_estimator.core.mission.touchdown import measured_energy_j, touchdown_duration_s
from uav_power_estimator.core.parameters import PARAMETERS_BY_NAME
from uav_power_estimator.datasets.cmu_anemometer import (
    anemometer_wind, flight_series, level_rows)
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.bags.metadata import bag_custom_data
from uav_power_estimator.sources.bags.reader import open_bag, WIND_TYPE
from uav_power_estimator.sources.bags.writer import open_bag_writer, vector3_stamped
from uav_power_estimator.sources.flights import config_for_bag, read_flight
from uav_power_estimator.sources.topics import TopicNames

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / 'config' / 'dji_matrice100.yaml'
#: The anemometer's wind is taken where both components are known within this, m/s.
REFERENCE_SD_MPS = 0.3
#: The learned wind is scored after this much level flight, s.
SETTLE_S = 60.0
#: The prior of the wind learned (``learning.wind_sd_mps``), m/s.
PRIOR_SD_MPS = 5.0
#: The measures of days.py's records regressed on the wind: (key, name).
MEASURES = (('plan_signed', 'plan energy'), ('adapted_signed', 'power/adapted energy'))


def learned_wind(bag: Path, values: Dict[str, object], publish_sd_mps: Optional[float]
                 ) -> Dict[str, np.ndarray]:
    """Replay with the wind learned; return the stamps and the wind's two columns."""
    overrides = [f'learning.wind_sd_mps={PRIOR_SD_MPS}']
    if publish_sd_mps is not None:
        overrides.append(f'learning.wind_publish_sd_mps={publish_sd_mps}')
    config = config_for_bag(apply_overrides(values, overrides), bag)
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / 'replay.csv'
        replay_bag(bag, config, out)
        table = read_replay(out)
    return {name: table[name] for name in ('stamp_s', 'wind_east_mps', 'wind_north_mps')}


def score_flight(job: Tuple[int, Path, Optional[float]]) -> Dict[str, Any]:
    """Return one flight's anemometer wind and the learned wind's errors against it."""
    flight, bag, publish_sd_mps = job
    values = read_parameter_file(PARAMS)
    series = flight_series(bag)
    level = level_rows(series)
    reference = anemometer_wind(series)
    row: Dict[str, Any] = {'flight': flight, 'wind': _wind_dict(reference)}
    if not max(reference.sd_mps) < REFERENCE_SD_MPS:
        return row
    stamp = series['stamp_s']
    elapsed = np.cumsum(np.diff(stamp, prepend=stamp[0]) * level)
    row['level_s'] = float(elapsed[-1])
    # Scored as held: after SETTLE_S of level flight (none for a shorter flight), and at
    # the last level sample (every flight); as published: from the first level sample on.
    after = float(stamp[np.argmax(elapsed >= SETTLE_S)]) if elapsed[-1] >= SETTLE_S \
        else math.inf
    first, last = float(stamp[level][0]), float(stamp[level][-1])
    # The parameter's maximum: every row is written.
    publish_top = PARAMETERS_BY_NAME['learning.wind_publish_sd_mps'].maximum
    for label, publish, start in (('published', publish_sd_mps, first),
                                  ('held', publish_top, after)):
        table = learned_wind(bag, values, publish)
        east, north = table['wind_east_mps'], table['wind_north_mps']
        error = np.hypot(east - reference.x_mps, north - reference.y_mps)
        rows = (table['stamp_s'] >= start) & (table['stamp_s'] <= last)
        known = rows & np.isfinite(error)
        end = np.flatnonzero(table['stamp_s'] <= last)
        row[label] = {'rows': int(np.count_nonzero(rows)), 'known': int(np.count_nonzero(known)),
                      'mae_mps': float(np.mean(error[known])) if known.any() else math.nan,
                      'end_mps': float(error[end[-1]]) if end.size else math.nan}
        if label == 'held':
            row['trace'] = {'stamp_s': (table['stamp_s'] - stamp[0]).tolist(),
                            'east': east.tolist(), 'north': north.tolist(),
                            'after_s': after - float(stamp[0]), 'last_s': last - float(stamp[0])}
    return row


#: The wind topic written into the copies of the bags, and its rate.
WIND_TOPIC, WIND_PERIOD_NS = '/wind', 500_000_000


def power_with_wind(job: Tuple[int, Path, float, float]) -> Dict[str, float]:
    """Return one flight's power/adapted MAPE, as it is and with its wind measured."""
    flight, bag, east, north = job
    values = read_parameter_file(PARAMS)
    config = config_for_bag(values, bag)
    samples = read_flight(bag, config).samples
    counted = metric_mask(samples)
    out: Dict[str, float] = {'flight': flight}
    with tempfile.TemporaryDirectory() as folder:
        windy = Path(folder) / 'bag'
        with open_bag(bag) as reader, open_bag_writer(
                windy, custom_data=bag_custom_data(bag)) as writer:
            messages = list(reader.messages())
            start, end = messages[0][1], messages[-1][1]
            ticks = iter(range(start, end + 1, WIND_PERIOD_NS))
            tick = next(ticks, None)
            for connection, log_ns, raw in messages:
                while tick is not None and tick <= log_ns:
                    writer.write(WIND_TOPIC, WIND_TYPE, tick,
                                 vector3_stamped(tick * 1e-9, east, north, 0.0))
                    tick = next(ticks, None)
                writer.write_raw(connection.topic, connection.msgtype, log_ns, raw,
                                 msgdef=connection.msgdef.data, rihs01=connection.digest)
        for label, path, settings, topic in (
                ('ground', bag, config, None),
                ('air', windy, config_for_bag(apply_overrides(values, ['use_wind=true']), windy),
                 WIND_TOPIC)):
            table = Path(folder) / f'{label}.csv'
            replay_bag(path, settings, table, topics=TopicNames(wind=topic))
            rows = read_replay(table)
            adapted = dict(zip(rows['stamp_s'], rows['adapted_power_w']))
            predicted = np.array([adapted.get(t, math.nan) for t in samples.stamp_s])
            mask = counted & np.isfinite(predicted)
            out[label] = flight_errors(samples.stamp_s[mask], samples.measured_power_w[mask],
                                       predicted[mask])[0]
    return out


def plan_with_wind(job: Tuple[int, Path, float, float, float, float]) -> Dict[str, float]:
    """Return one flight's plan errors (energy, duration; %), in calm air and in its wind."""
    flight, bag, east, north, commanded, air_limit = job
    config = config_for_bag(dict(read_parameter_file(PARAMS), **{
        'mission.return_speed_mps': commanded, 'mission.air_speed_limit_mps': air_limit}),
        bag)
    mission = read_mission(Path(str(bag) + '.plan'))
    samples = read_flight(bag, config).samples
    measured, flown = measured_energy_j(samples), touchdown_duration_s(samples)
    out: Dict[str, float] = {'flight': flight}
    for label, wind in (('calm', Wind()), ('wind', Wind(east, north))):
        planned = mission_energy(mission, config, wind=wind)
        out[f'{label}_energy'] = (planned.expected_j - measured) / measured * 100.0
        out[f'{label}_duration'] = (planned.duration_s - flown) / flown * 100.0
    return out


def _mean(values: Sequence[float]) -> str:
    return f'{np.mean(values):.2f}' if len(values) else '-'


def _wind_dict(wind: AirspeedWind) -> Dict[str, float]:
    return {'east_mps': wind.x_mps, 'north_mps': wind.y_mps, 'speed_mps': wind.speed_mps,
            'sd_mps': max(wind.sd_mps), 'r2': wind.r2, 'samples': wind.samples}


def explained(records: Sequence[Dict[str, Any]], wind: Dict[int, float], key: str,
              keep: Optional[Sequence[bool]] = None) -> Tuple[float, float, int]:
    """
    Return the out-of-fold share of variance a line in the wind speed removes.

    :returns: per flight, of the days' means, and the flights it rests on.
    """
    rows = [r for i, r in enumerate(records) if (keep is None or keep[i])
            and int(r['flight']) in wind and math.isfinite(float(r[key]))]
    if len(rows) < 10:
        return math.nan, math.nan, len(rows)
    error = np.array([float(r[key]) for r in rows])
    speed = np.array([wind[int(r['flight'])] for r in rows])
    fold = np.array([int(r['fold']) for r in rows])
    left = error.copy()
    for k in set(fold.tolist()):
        train = fold != k
        slope, intercept = np.polyfit(speed[train], error[train], 1)
        left[~train] = error[~train] - (intercept + slope * speed[~train])
    base = error.copy()
    for k in set(fold.tolist()):  # the same out of fold, without the wind: a mean
        train = fold != k
        base[~train] = error[~train] - np.mean(error[train])
    days = sorted({str(r['day']) for r in rows})
    day = np.array([str(r['day']) for r in rows])

    def day_means(values: np.ndarray) -> np.ndarray:
        return np.array([np.mean(values[day == d]) for d in days])

    flights = 1.0 - float(np.mean(left ** 2)) / float(np.mean(base ** 2))
    by_day = 1.0 - float(np.mean(day_means(left) ** 2)) / float(np.mean(day_means(base) ** 2))
    return flights, by_day, len(rows)


def plot(rows: Sequence[Dict[str, Any]], speeds: Dict[int, float], path: str,
         trace_flight: int) -> None:
    """Draw the learned wind's error against the wind, and one flight's trace."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from uav_power_estimator.core.atomic import atomic_output
    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    scored = [r for r in rows if 'held' in r]
    for speed in sorted({speeds[int(r['flight'])] for r in scored}):
        own = [r for r in scored if speeds[int(r['flight'])] == speed]
        left.scatter([r['wind']['speed_mps'] for r in own],
                     [r['held']['end_mps'] for r in own], s=14, label=f'{speed:g} m/s')
    top = max(r['wind']['speed_mps'] for r in scored)
    left.plot([0.0, top], [0.0, top], 'k--', linewidth=0.8, label='saying calm')
    left.set_xlabel('wind from the anemometer, m/s')
    left.set_ylabel('learned wind: error at the end of level flight, m/s')
    left.legend(title='commanded', fontsize=8)
    chosen = next(r for r in scored if int(r['flight']) == trace_flight)
    trace = chosen['trace']
    t = np.asarray(trace['stamp_s'])
    for name, colour in (('east', 'tab:blue'), ('north', 'tab:orange')):
        right.plot(t, trace[name], color=colour, label=f'learned, {name}')
        right.axhline(chosen['wind'][f'{name}_mps'], color=colour, linestyle='--',
                      label=f'anemometer, {name}')
    if math.isfinite(trace['after_s']):
        right.axvspan(trace['after_s'], trace['last_s'], color='0.9', zorder=0,
                      label='scored (after 60 s of level flight)')
    right.set_xlabel(f'flight {trace_flight}, s since the first sample')
    right.set_ylabel('wind, m/s (ENU, towards)')
    right.legend(fontsize=8)
    figure.tight_layout()
    with atomic_output(path, mode='wb', option='--plot') as out:
        figure.savefig(out, format='png', dpi=90)
    plt.close(figure)


def main() -> int:
    """Run the check and print its tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    parser.add_argument('--records', help="days.py's per-flight records (fold_K.json)")
    parser.add_argument('--publish-sd', type=float,
                        help='learning.wind_publish_sd_mps of the published wind (default: '
                        'as shipped)')
    parser.add_argument('--power', action='store_true',
                        help='replay with the wind of the anemometer as the measured wind')
    parser.add_argument('--plans', action='store_true',
                        help="price each flight's plan in its anemometer's wind (plan --wind)")
    parser.add_argument('--air-speed-limit', type=float, default=0.0, metavar='MPS',
                        help='mission.air_speed_limit_mps of those plans (default 0: none)')
    parser.add_argument('--plot', help='write the figure here (PNG)')
    parser.add_argument('--trace-flight', type=int, default=86,
                        help='the flight whose learned wind is drawn over time')
    parser.add_argument('--jobs', type=int, default=1, help='processes')
    parser.add_argument('--json', help='write the per-flight results here')
    parser.add_argument('--flights', type=int, nargs='*', help='only these flights')
    args = parser.parse_args()
    started = time.perf_counter()
    sheet, bags, _context = converted_flights(Path(args.data), args.work)
    flying = {f: bag for f, bag in bags.items()
              if math.isfinite(sheet[f].commanded_speed_mps)}
    jobs = sorted((f, bag, args.publish_sd) for f, bag in flying.items()
                  if not args.flights or f in args.flights)
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        rows = list(pool.map(score_flight, jobs))
    speeds = {f: sheet[f].commanded_speed_mps for f in flying}
    solved = [r for r in rows if 'held' in r]
    print(f'{len(rows)} flights, {len(solved)} with the wind of the anemometer known within '
          f'{REFERENCE_SD_MPS:g} m/s ({time.perf_counter() - started:.0f} s)')
    print('\n| commanded | flights | level flight, s | wind | learned, after 60 s (flights) '
          '| learned, end of level flight | saying calm | published: rows (flights) '
          '| published: error, calm |')
    print('| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |')
    groups: List[Tuple[str, List[Dict[str, Any]]]] = [
        (f'{s:g} m/s', [r for r in solved if speeds[int(r['flight'])] == s])
        for s in sorted({speeds[int(r['flight'])] for r in solved})]
    groups.append(('all', solved))
    for label, own in groups:
        settled = [r['held']['mae_mps'] for r in own if math.isfinite(r['held']['mae_mps'])]
        told = [r for r in own if r['published']['known']]
        count = sum(r['published']['known'] for r in told)
        error = sum(r['published']['mae_mps'] * r['published']['known'] for r in told)
        calm = sum(r['wind']['speed_mps'] * r['published']['known'] for r in told)
        print(f'| {label} | {len(own)} | {np.mean([r["level_s"] for r in own]):.0f} | '
              f'{np.mean([r["wind"]["speed_mps"] for r in own]):.2f} | '
              f'{_mean(settled)} ({len(settled)}) | '
              f'{_mean([r["held"]["end_mps"] for r in own])} | '
              f'{np.mean([r["wind"]["speed_mps"] for r in own]):.2f} | '
              f'{count} of {sum(r["published"]["rows"] for r in own)} ({len(told)}) | '
              + (f'{error / count:.2f}, {calm / count:.2f} |' if count else '- |'))
    if args.records:
        records = []
        for path in sorted(Path(args.records).glob('fold_*.json')):
            records.extend(json.loads(path.read_text(encoding='utf-8')))
        wind = {int(r['flight']): float(r['wind']['speed_mps']) for r in solved}
        mission = load_config(PARAMS).mission
        fast = [mission.above_limit(speeds.get(int(r['flight']), 0.0) * mission.speed_fraction)
                for r in records]
        print('\nout-of-fold share of variance the wind speed explains '
              '(per flight / of the means of the days, flights):')
        for key, name in MEASURES:
            parts: List[Tuple[str, Optional[Sequence[bool]]]] = [('all', None)]
            if key == 'plan_signed':
                parts += [('above the limit', fast), ('the others', [not f for f in fast])]
            for label, keep in parts:
                flights, by_day, count = explained(records, wind, key, keep)
                print(f'  {name}, {label}: {100 * flights:.1f} % / {100 * by_day:.1f} % '
                      f'({count} flights)')
    if args.power:
        jobs_wind = [(int(r['flight']), flying[int(r['flight'])], r['wind']['east_mps'],
                      r['wind']['north_mps']) for r in solved]
        with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            power = list(pool.map(power_with_wind, jobs_wind))
        print('\npower/adapted MAPE %, shipped file, as it is / with the steady wind measured:')
        for speed in sorted({speeds[int(p['flight'])] for p in power}) + [math.nan]:
            own = [p for p in power if math.isnan(speed) or speeds[int(p['flight'])] == speed]
            label = 'all' if math.isnan(speed) else f'{speed:g} m/s'
            print(f'  {label}: {np.mean([p["ground"] for p in own]):.2f} / '
                  f'{np.mean([p["air"] for p in own]):.2f} ({len(own)} flights)')
    if args.plans:
        planned = [r for r in solved if Path(str(flying[int(r['flight'])]) + '.plan').is_file()]
        jobs_plan = [(int(r['flight']), flying[int(r['flight'])], r['wind']['east_mps'],
                      r['wind']['north_mps'], speeds[int(r['flight'])], args.air_speed_limit)
                     for r in planned]
        with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            plans = list(pool.map(plan_with_wind, jobs_plan))
        mission = load_config(PARAMS).mission
        print("\nthe plan in calm air / in the anemometer's steady wind (plan --wind), shipped "
              f'file, mission.air_speed_limit_mps {args.air_speed_limit:g}: mean absolute '
              'error % of the energy and of the duration, worst energy')
        for label, keep in (('above the limit', True), ('the others', False), ('all', None)):
            own = [p for p in plans if keep is None or mission.above_limit(
                speeds[int(p['flight'])] * mission.speed_fraction) == keep]
            worst = {k: max(own, key=lambda p: abs(p[k])) for k in ('calm_energy', 'wind_energy')}
            print(f'  {label} ({len(own)} flights): energy '
                  f'{np.mean([abs(p["calm_energy"]) for p in own]):.2f} / '
                  f'{np.mean([abs(p["wind_energy"]) for p in own]):.2f}, duration '
                  f'{np.mean([abs(p["calm_duration"]) for p in own]):.2f} / '
                  f'{np.mean([abs(p["wind_duration"]) for p in own]):.2f}, worst '
                  f'{worst["calm_energy"]["calm_energy"]:+.1f} (flight '
                  f'{worst["calm_energy"]["flight"]:.0f}) / '
                  f'{worst["wind_energy"]["wind_energy"]:+.1f} (flight '
                  f'{worst["wind_energy"]["flight"]:.0f})')
    if args.plot:
        plot(rows, speeds, args.plot, args.trace_flight)
    if args.json:
        Path(args.json).write_text(json.dumps([{k: v for k, v in r.items() if k != 'trace'}
                                               for r in rows], indent=1), encoding='utf-8')
    return 0


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'wind_check.py'))
