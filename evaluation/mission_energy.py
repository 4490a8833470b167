#!/usr/bin/env python3
"""
Mission energy on real flights: the plan before take-off, and the energy left in flight.

Flights: the CMU Matrice 100 data set, split by the rule of every benchmark
(``datasets.cmu_m100.is_evaluation``: flight numbers that are multiples of 5, and routes
the fit never sees, are for evaluation; the hover and ground tests fly no mission). Each
flight's QGroundControl plan is reconstructed by ``reconstruct_plan`` (home, the turn
points of the cruise track, the flight sheet's cruise altitude and commanded speed;
never the flight's timing or power) and written beside its bag.

Fitting: the power model is the shipped ``config/dji_matrice100.yaml`` (fitted on the same
fitting flights by ``evaluation/cmu_m100.py``); the mission kinematics and the plans' error
model come from the fitting flights through ``fit_job.fit_mission``, the code of
``uav-power fit``. The evaluation flights are scored once, after.

Before flight (per evaluation flight, plan against the energy measured from take-off to
touchdown, ``core.mission.calibrate.touchdown_span``): the expected energy's absolute
error (mean and worst), the duration's, the bound's coverage (the share of flights whose
measured energy is at most the bound) and its mean over-estimate.

In flight (``uav-power replay --mission``'s code path: the node's estimator fed the bag
with the plan): ``mission/energy_remaining`` at every sample more than 7 m above take-off
while at least 10 % of the flight's energy is still to come, against the energy measured
from there to touchdown, as MAPE per flight averaged over flights; and
``endurance/return_energy`` on the same samples of the leg home: the last leg, from the
closest approach to the plan's last turn point, until the final descent starts (the first
sample :data:`DESCENT_START_M` below the highest the leg has flown so far). That is the
issue's "last leg, where the flight flies home": the CMU missions fly "the way back to
above home, a descent and a landing". The return energy is also scored over the leg home
and the final descent together (``return_landing``), as this benchmark did before; over
home it is the landing's energy alone, whose time near the ground varies from flight to
flight (docs/missions.md), and over the final descent alone (``return_descent``, printed
only: docs/evaluation.md, where the landing's corrections tried are measured with it).

Baselines on the same flights:

- PX4's way: its RTL time estimate (``rtl_time_estimator.cpp``: horizontal distance over
  the cruise speed, climbs at MPC_Z_V_AUTO_UP 3 m/s, descents at MPC_Z_V_AUTO_DN 1.5 m/s,
  times RTL_TIME_FACTOR 1.2, plus RTL_TIME_MARGIN 60 s) over the plan's path, turned into
  energy with PX4's averaged current (BAT_AVRG_CURRENT, 15 A, before flight; its 50 s
  filter in flight) and the voltage; the cruise speed is the flight's commanded speed;
- a flat rule: Wh per km of path, the fitting flights' mean, times the path left.

Usage: python evaluation/mission_energy.py --data ../shared/data/cmu_m100 [--work DIR]
       [--write-config FILE]
"""

import argparse
import csv
import json
import math
from pathlib import Path
import sys
import tempfile
import time
from typing import Callable, Dict, List, Tuple

import numpy as np

from cmu_m100 import add_data_arguments, converted_flights, run_reporting_errors  # noqa: I100
from uav_power_estimator.core.atomic import atomic_output
from uav_power_estimator.core.config import (
    config_from_mapping, read_parameter_file)
from uav_power_estimator.core.evaluation import (
    armed_from_power, cumulative_integral, MIN_HEIGHT_M, px4_average_current,
    PX4_DEFAULT_AVERAGE_CURRENT_A)
from uav_power_estimator.core.mission.energy import mission_energy, Physics
from uav_power_estimator.core.mission.plan import Mission, read_mission
from uav_power_estimator.core.mission.touchdown import measured_energy_j, touchdown_span
from uav_power_estimator.core.mission.tracker import MissionTracker, remaining_path_m
from uav_power_estimator.core.yamlfile import (
    read_parameter_header, read_parameter_notes, write_parameter_file)
from uav_power_estimator.datasets.cmu_m100 import (
    flight_path, is_evaluation, read_rows, reconstruct_plan)
from uav_power_estimator.jobs.fit import fit_mission, mission_facts
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.flights import config_for_bag, read_flight

ROOT = Path(__file__).resolve().parents[1]

PARAMS = ROOT / 'config' / 'dji_matrice100.yaml'
#: PX4's defaults of the RTL time estimate and of the averaged current.
PX4_CLIMB_MPS, PX4_DESCENT_MPS = 3.0, 1.5
PX4_TIME_FACTOR, PX4_TIME_MARGIN_S = 1.2, 60.0
#: In flight, samples count while at least this share of the flight's energy is to come.
MIN_ENERGY_TO_COME = 0.10
#: The final descent starts this far below the highest the last leg has flown, m.
DESCENT_START_M = 2.0
#: The values of mission.evidence_fraction tried on the fitting flights (0: off, the error
#: model alone).
EVIDENCE_GRID = (0.0, 0.3, 1.0, 3.0, 10.0)


def px4_time_s(horizontal_m: float, climb_m: float, descent_m: float,
               cruise_mps: float) -> float:
    """Return PX4's safe RTL-style time estimate of a path."""
    estimate = (horizontal_m / cruise_mps + climb_m / PX4_CLIMB_MPS
                + descent_m / PX4_DESCENT_MPS)
    return PX4_TIME_FACTOR * estimate + PX4_TIME_MARGIN_S


def path_parts(mission_energy_result, start: int = 0) -> Tuple[float, float, float]:
    """Return the (horizontal, climb, descent) lengths of a flight's segments from one on."""
    horizontal = climb = descent = 0.0
    for segment in mission_energy_result.flight.segments[start:]:
        d = segment.direction
        horizontal += math.hypot(d[0], d[1]) * segment.length_m
        vertical = d[2] * segment.length_m
        climb += max(vertical, 0.0)
        descent += max(-vertical, 0.0)
    return horizontal, climb, descent


def last_turn_point(mission: Mission) -> Tuple[float, float]:
    """Return the last waypoint of a plan that is not home (its east, north)."""
    last = (0.0, 0.0)
    for step in mission.steps:
        if step.kind == 'fly' and math.hypot(step.east_m, step.north_m) > 1.0:
            last = (step.east_m, step.north_m)
    return last


def read_replay(path: Path) -> Dict[str, np.ndarray]:
    """Return the columns of a replay CSV as float arrays (NaN for empty cells)."""
    with open(path, newline='', encoding='utf-8') as stream:
        rows = list(csv.reader(stream))
    header, body = rows[0], rows[1:]
    data = np.array([[float(cell) if cell else math.nan for cell in row] for row in body])
    return {name: data[:, i] for i, name in enumerate(header)}


def main() -> int:
    """Run the evaluation and print its tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    parser.add_argument('--write-config', help='write the airframe file with the fitted '
                        'mission.* values here')
    args = parser.parse_args()
    started = time.perf_counter()
    data = Path(args.data)
    sheet, converted, _context = converted_flights(data, args.work)
    bags = mission_bags(data, sheet, converted)
    base = read_parameter_file(PARAMS)
    fit_set = [f for f in bags if not is_evaluation(f, sheet[f].route)]
    eval_set = [f for f in bags if is_evaluation(f, sheet[f].route)]
    flights = {f: read_flight(bags[f], config_for_bag(base, bags[f])) for f in bags}
    print(f'{len(bags)} mission flights ({len(fit_set)} fitting, {len(eval_set)} '
          f'evaluation) read in {time.perf_counter() - started:.0f} s')
    # Each bag's pose and battery series, read once (the grid replays every fitting flight
    # once per value).
    series = {f: _bag_series(bag) for f, bag in bags.items()}
    values, flat_j_per_m = fit_mission_values(base, flights, bags, sheet, fit_set, series)

    before: Dict[str, List[float]] = {k: [] for k in BEFORE}
    during: Dict[str, List[float]] = {k: [] for k in DURING}
    rows = []
    for f in sorted(eval_set):
        rows.append(score_mission_flight(f, bags[f], flights[f].samples, sheet[f], values,
                                         flat_j_per_m, series[f], before, during))

    print(f'\nbefore flight, {len(eval_set)} evaluation flights:')
    print(f'  energy error, ours: mean |e| {np.mean(before["ours"]):.2f} %, worst '
          f'{np.max(before["ours"]):.2f} %; duration mean |e| '
          f'{np.mean(before["duration"]):.2f} %')
    print(f'  bound (95 %): covers {100 * np.mean(before["covered"]):.1f} % of flights, '
          f'over-estimates by {np.mean(before["over"]):.2f} % on average')
    print(f'  PX4 way: mean |e| {np.mean(before["px4"]):.2f} %, worst '
          f'{np.max(before["px4"]):.2f} %; flat {flat_j_per_m * 1000 / 3600:.2f} Wh/km: '
          f'mean |e| {np.mean(before["flat"]):.2f} %, worst {np.max(before["flat"]):.2f} %')
    print('\nin flight (MAPE per flight, averaged):')
    for key in ('remaining', 'px4_remaining', 'flat_remaining', 'return', 'px4_return',
                'flat_return', 'return_landing', 'px4_return_landing',
                'flat_return_landing', 'return_descent'):
        values_ = [v for v in during[key] if math.isfinite(v)]
        print(f'  {key:>19}: {np.mean(values_):6.2f} % over {len(values_)} flights')
    signed = np.array([v for v in during['return_descent_signed'] if math.isfinite(v)])
    print(f'  return_descent, signed: mean {np.mean(signed):+.2f} %, sd '
          f'{np.std(signed, ddof=1):.2f} % over {signed.size} flights')
    print('  (return: the leg home; return_landing: the leg home and the final descent; '
          'return_descent: the final descent alone)')
    print('\nper flight: flight, route, expected Wh, measured Wh, error %, bound Wh; in flight, '
          'MAPE % of the remaining energy, of the return energy on the leg home and with '
          'the final descent')
    for (f, route, expected, actual, error, upper), left, back, landing in zip(
            rows, during['remaining'], during['return'], during['return_landing']):
        print(f'  {f:3d} {route:>3} {expected:6.2f} {actual:6.2f} {error:+6.2f} {upper:6.2f}'
              f'   {left:6.2f} {back:6.2f} {landing:6.2f}')
    if args.write_config:
        shipped = read_parameter_file(PARAMS)
        shipped.update({name: values[name] for name in values
                        if name.startswith('mission.') and name != 'mission.plan_file'})
        write_parameter_file(args.write_config, shipped, notes=read_parameter_notes(PARAMS),
                             header=read_parameter_header(PARAMS))
        print(f'wrote {args.write_config}')
    print(f'\n{time.perf_counter() - started:.0f} s in all')
    return 0


#: The measures scored before flight and in flight, per flight.
BEFORE = ('ours', 'duration', 'covered', 'over', 'px4', 'flat')
DURING = ('remaining', 'return', 'px4_remaining', 'px4_return', 'flat_remaining',
          'flat_return', 'return_landing', 'px4_return_landing', 'flat_return_landing')


def mission_bags(data: Path, sheet, converted: Dict[int, Path]) -> Dict[int, Path]:
    """Return the flights that fly a mission, each with its reconstructed plan beside it."""
    bags = {f: b for f, b in converted.items() if sheet[f].commanded_speed_mps > 0.0}
    for flight, bag in bags.items():
        plan = Path(str(bag) + '.plan')
        if not plan.exists():
            with atomic_output(plan) as stream:
                json.dump(reconstruct_plan(read_rows(flight_path(data, flight)),
                                           sheet[flight]), stream, indent=4)
    return bags


def fit_mission_values(base: Dict[str, object], flights, bags: Dict[int, Path], sheet,
                       fit_set: List[int], series, *, log: Callable[[str], None] = print
                       ) -> Tuple[Dict[str, object], float]:
    """
    Fit ``mission.*`` on ``fit_set`` alone (``uav-power fit``'s code), and the flat rule.

    ``mission.evidence_fraction`` is chosen on the same flights: the value of the grid
    with the lowest mean of the two in-flight MAPEs.

    :returns: ``base`` with the fitted ``mission.*`` values, and the flat rule's J/m.
    """
    fitted = fit_mission([mission_facts(flights[f]) for f in fit_set], base)
    values = dict(base, **{name: e['value'] for name, e in fitted['parameters'].items()})
    model = fitted['error_model']
    values['mission.energy_error_mean'] = model['mean']
    values['mission.energy_error_p95'] = model['p95']
    limited = fitted['limited_error_model']
    values['mission.limited_error_mean'] = limited['mean']
    values['mission.limited_error_p95'] = limited['p95']
    descent = fitted['return_error_model']
    values['mission.return_error_mean'] = descent['mean']
    values['mission.return_error_p95'] = descent['p95']
    log('fitted on the fitting flights: ' + ', '.join(
        f'{name.split(".", 1)[1]} {e["value"]:.3f} ({e["flights"]} flights)'
        for name, e in fitted['parameters'].items()))
    log(f'error model (fitting flights, measured / planned - 1): mean {model["mean"]:+.4f}, '
        f'95th percentile {model["p95"]:+.4f} ({model["flights"]} flights); final '
        f'descents: mean {descent["mean"]:+.4f}, 95th percentile {descent["p95"]:+.4f} '
        f'({descent["flights"]} flights); plans above the speed limit: mean '
        f'{limited["mean"]:+.4f}, 95th percentile {limited["p95"]:+.4f} '
        f'({limited["flights"]} flights)')
    config_from_mapping(values)  # loads

    # Flat rule: Wh per km of the plan's path, the fitting flights' mean.
    per_km = []
    for f in fit_set:
        config = config_for_bag(values, bags[f])
        planned = mission_energy(read_mission(Path(str(bags[f]) + '.plan')), config)
        per_km.append(measured_energy_j(flights[f].samples) / planned.distance_m)
    flat_j_per_m = float(np.nanmean(per_km))

    scores = {}
    for fraction in EVIDENCE_GRID:
        trial: Dict[str, List[float]] = {'remaining': [], 'return': [],
                                         'return_landing': []}
        for f in fit_set:
            bag, samples = bags[f], flights[f].samples
            config = config_for_bag(dict(values, **{
                'mission.return_speed_mps': sheet[f].commanded_speed_mps,
                'mission.evidence_fraction': fraction}), bag)
            mission = read_mission(Path(str(bag) + '.plan'))
            _in_flight(bag, config, mission, mission_energy(mission, config),
                       samples.select(touchdown_span(samples)), trial, flat_j_per_m,
                       sheet[f].commanded_speed_mps, series[f], baselines=False)
        scores[fraction] = 0.5 * (np.nanmean(trial['remaining'])
                                  + np.nanmean(trial['return']))
        log(f'  evidence_fraction {fraction:g}: fitting flights, mean in-flight MAPE '
            f'{scores[fraction]:.2f} % (remaining {np.nanmean(trial["remaining"]):.2f}, '
            f'return {np.nanmean(trial["return"]):.2f})')
    values['mission.evidence_fraction'] = min(scores, key=lambda k: scores[k])
    log(f'  chosen: mission.evidence_fraction {values["mission.evidence_fraction"]:g}')
    return values, flat_j_per_m


def score_mission_flight(f: int, bag: Path, samples, info, values: Dict[str, object],
                         flat_j_per_m: float, series: Dict[str, np.ndarray],
                         before: Dict[str, List[float]], during: Dict[str, List[float]]
                         ) -> Tuple[int, str, float, float, float, float]:
    """
    Score one flight before flight and in flight; append to ``before`` and ``during``.

    :returns: the flight, its route, the expected and the measured Wh, the error % and
        the bound in Wh.
    """
    # The flights fly home at their commanded speed, as PX4's RTL at its cruise speed.
    config = config_for_bag(dict(values, **{
        'mission.return_speed_mps': info.commanded_speed_mps}), bag)
    mission = read_mission(Path(str(bag) + '.plan'))
    planned = mission_energy(mission, config)
    measured = measured_energy_j(samples)
    span = samples.select(touchdown_span(samples))
    duration = span.stamp_s[-1] - span.stamp_s[0]
    error = (planned.expected_j - measured) / measured * 100.0
    before['ours'].append(abs(error))
    before['duration'].append(abs(planned.duration_s - duration) / duration * 100.0)
    before['covered'].append(float(measured <= planned.upper_j))
    before['over'].append((planned.upper_j - measured) / measured * 100.0)
    cruise = info.commanded_speed_mps
    horizontal, climb, descent = path_parts(planned)
    first_voltage = float(np.median(series['voltage'][:10]))
    px4_before = (px4_time_s(horizontal, climb, descent, cruise)
                  * PX4_DEFAULT_AVERAGE_CURRENT_A * first_voltage)
    before['px4'].append(abs(px4_before - measured) / measured * 100.0)
    flat = flat_j_per_m * planned.distance_m
    before['flat'].append(abs(flat - measured) / measured * 100.0)
    _in_flight(bag, config, mission, planned, span, during, flat_j_per_m, cruise, series)
    return (f, info.route, planned.expected_j / 3600, measured / 3600, error,
            planned.upper_j / 3600)


def _in_flight(bag: Path, config, mission: Mission, planned, span,
               during: Dict[str, List[float]], flat_j_per_m: float, cruise: float,
               series: Dict[str, np.ndarray], *, baselines: bool = True) -> None:
    """Score the in-flight outputs of one evaluation flight (see the module's rules)."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / 'replay.csv'
        replay_bag(bag, config, out, mission=mission)
        table = read_replay(out)
    stamp = table['stamp_s']
    rows = (stamp >= span.stamp_s[0]) & (stamp <= span.stamp_s[-1])
    stamp = stamp[rows]
    power = np.nan_to_num(table['measured_power_w'][rows])
    height = np.interp(stamp, span.stamp_s, span.height_m)
    cumulative = cumulative_integral(stamp, power)
    to_come = cumulative[-1] - cumulative
    counted = (height > MIN_HEIGHT_M) & (to_come >= MIN_ENERGY_TO_COME * cumulative[-1])
    remaining = table['mission_energy_remaining_wh'][rows] * 3600.0
    back = table['return_energy_wh'][rows] * 3600.0
    # The last leg: after the closest approach to the plan's last turn point; the leg home
    # ends where the final descent starts.
    east = np.interp(stamp, series['pose_t'], series['east'])
    north = np.interp(stamp, series['pose_t'], series['north'])
    turn = last_turn_point(mission)
    last_leg = np.arange(stamp.size) >= int(np.argmin(np.hypot(east - turn[0],
                                                               north - turn[1])))
    highest = np.maximum.accumulate(np.where(last_leg, height, -np.inf))
    descended = np.flatnonzero(last_leg & (height < highest - DESCENT_START_M))
    descent_start = descended[0] if descended.size else stamp.size
    leg_home = last_leg & (np.arange(stamp.size) < descent_start)

    def mape(estimate: np.ndarray, mask: np.ndarray) -> float:
        ok = mask & np.isfinite(estimate) & (to_come > 0.0)
        if not np.any(ok):
            return math.nan
        return float(np.mean(np.abs(estimate[ok] - to_come[ok]) / to_come[ok]) * 100.0)

    during['remaining'].append(mape(remaining, counted))
    during['return'].append(mape(back, counted & leg_home))
    during['return_landing'].append(mape(back, counted & last_leg))
    descent = counted & last_leg & ~leg_home
    during.setdefault('return_descent', []).append(mape(back, descent))
    ok = descent & np.isfinite(back) & (to_come > 0.0)
    during.setdefault('return_descent_signed', []).append(
        float(np.mean((back[ok] - to_come[ok]) / to_come[ok]) * 100.0) if np.any(ok)
        else math.nan)
    if not baselines:
        return
    # Baselines: PX4's averaged current and the flat rule, on the same progress.
    voltage = np.interp(stamp, series['battery_t'], series['voltage'])
    current = np.interp(stamp, series['battery_t'], series['current'])
    # PX4's filter runs from arming, over the whole recording.
    all_average = px4_average_current(series['battery_t'], series['current'],
                                      armed_from_power(series['voltage'] * series['current']),
                                      PX4_DEFAULT_AVERAGE_CURRENT_A)
    average = np.interp(stamp, series['battery_t'], all_average)
    del current
    physics = Physics.of(config)
    tracker = MissionTracker(planned, physics)
    px4_remaining, flat_remaining, px4_return, flat_return = (np.full(stamp.size, math.nan)
                                                              for _ in range(4))
    for i in range(stamp.size):
        tracker.update((east[i], north[i], height[i]))
        left = remaining_path_m(tracker)
        h, c, d = path_parts(planned, tracker.index)
        share = left / max(sum(s.length_m for s in planned.flight.segments[tracker.index:]),
                           1e-9)
        px4_remaining[i] = (px4_time_s(h * share, c * share, d * share, cruise)
                            * average[i] * voltage[i])
        flat_remaining[i] = flat_j_per_m * left
        home = math.hypot(east[i], north[i])
        px4_return[i] = px4_time_s(home, 0.0, height[i], cruise) * average[i] * voltage[i]
        flat_return[i] = flat_j_per_m * (home + height[i])
    during['px4_remaining'].append(mape(px4_remaining, counted))
    during['flat_remaining'].append(mape(flat_remaining, counted))
    during['px4_return'].append(mape(px4_return, counted & leg_home))
    during['flat_return'].append(mape(flat_return, counted & leg_home))
    during['px4_return_landing'].append(mape(px4_return, counted & last_leg))
    during['flat_return_landing'].append(mape(flat_return, counted & last_leg))


def _bag_series(bag: Path) -> Dict[str, np.ndarray]:
    """Return the bag's pose (east, north) and battery (voltage, discharge current) series."""
    from uav_power_estimator.sources.bags.reader import find_topics, iter_samples, open_bag
    from uav_power_estimator.core.samples import BatterySample, PoseSample
    pose_t, east, north, battery_t, voltage, current = [], [], [], [], [], []
    with open_bag(bag) as reader:
        topics = find_topics(reader, bag)
        for _kind, sample in iter_samples(reader, topics, bag):
            if isinstance(sample, PoseSample):
                pose_t.append(sample.stamp_s)
                east.append(sample.x)
                north.append(sample.y)
            elif isinstance(sample, BatterySample):
                battery_t.append(sample.stamp_s)
                voltage.append(sample.voltage_v)
                current.append(-sample.current_a)  # the ROS convention: negative discharging
    return {name: np.asarray(values, dtype=np.float64) for name, values in (
        ('pose_t', pose_t), ('east', east), ('north', north), ('battery_t', battery_t),
        ('voltage', voltage), ('current', current))}


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'mission_energy.py'))
