#!/usr/bin/env python3
"""
The final landing on the CMU flights: where the pose's height ends, and how they descend.

What the in-flight return and the energy left of a mission must foretell last: the final
descent from the leg home to touchdown. Per converted flight that flies a mission
(``uav-power import-cmu``'s bags, as ``mission_energy.py`` converts them), over its span
from take-off to touchdown (``core.mission.touchdown.touchdown_span``), heights relative
to the take-off point (the span's first sample, :data:`.simulate.AIRBORNE_HEIGHT_M`
above it):

- **the touchdown height**: where the pose stands at the span's end, less that 0.5 m. The
  pose (GPS and barometric altitude) drifts over a flight;
- **the level offset**: the median, over the level flight (the rule of
  ``core.mission.height_offset.is_level``, which ``mission.plan_frame_height`` takes its
  mean over), of the pose's height less the flight sheet's cruise altitude, the height
  the vehicle flies its plan at by its own altitude estimate. How well it foretells the
  touchdown height: the correlation, and the spread of the touchdown height less it;
- **the final descent** (``calibrate._final_descending``, as the fit's slow height takes
  it): its height above touchdown where it starts and its duration, by cruise altitude;
- **its pace**: for the flights whose whole final descent is slow (it starts below the
  fitted ``mission.land_slow_height_m``), the median descent speed in each quarter of
  its time: the spread of the quarters within a flight against that of the flights'
  means (a vehicle landing at a steady pace of its own would show the first small);
- **the landing from its slowing** (the fit's ``mission.land_slow_time_s``,
  ``calibrate.flight_kinematics``): for the flights whose final descent slows from a fast
  one, the time from the slowing to touchdown, against what the height at that moment
  foretells of it at the shipped ``mission.land_speed_mps``, the pose's and the plan's
  frame's (``mission.plan_frame_height``, the flight's ``height_offset.flight_offset_m``):
  the spread of each over the flights (the clock's spread against the heights',
  docs/missions.md), and what the fit's blend of the clock and the plan's frame
  (``landing_clock.clock_weight``, weighed on the same flights) would give.

Usage: python evaluation/landing_check.py --data ../shared/data/cmu_m100 [--work DIR]
"""

import argparse
from pathlib import Path
import sys
from typing import Any, Dict, List

import numpy as np

from cmu_m100 import add_data_arguments, converted_flights, run_reporting_errors  # noqa: I100
from uav_power_estimator.core.config import config_from_mapping, read_parameter_file
from uav_power_estimator.core.mission.calibrate import _final_descending, flight_kinematics
from uav_power_estimator.core.mission.height_offset import (
    flight_offset_m, LEVEL_HORIZONTAL_MPS, LEVEL_VERTICAL_MPS)
from uav_power_estimator.core.mission.landing_clock import clock_weight
from uav_power_estimator.core.mission.plan import read_mission
from uav_power_estimator.core.mission.simulate import AIRBORNE_HEIGHT_M
from uav_power_estimator.core.mission.touchdown import touchdown_span
from uav_power_estimator.jobs.fit import plan_of
from uav_power_estimator.sources.flights import config_for_bag, read_flight

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / 'config' / 'dji_matrice100.yaml'


def flight_landing(samples, cruise_altitude_m: float, *, offset_m: float = 0.0,
                   land_mps: float = 1.0) -> Dict[str, Any]:
    """Return one flight's touchdown height, level offset and final descent (see above)."""
    span = samples.select(touchdown_span(samples))
    if len(span) < 10:
        return {}
    z = span.height_m - (span.height_m[0] - AIRBORNE_HEIGHT_M)
    v, h, t = span.vertical_speed_mps, span.horizontal_speed_mps, span.stamp_s
    level = (np.abs(v) < LEVEL_VERTICAL_MPS) & (h > LEVEL_HORIZONTAL_MPS)
    descending = _final_descending(span.height_m, h, v)
    if np.count_nonzero(level) < 10 or np.count_nonzero(descending) < 10:
        return {}
    touchdown = float(z[-1] - AIRBORNE_HEIGHT_M)
    start = int(np.flatnonzero(descending)[0])
    rest = np.arange(len(span)) >= start
    since, down = t[rest] - t[start], -v[rest]
    quarters = [float(np.median(down[(since >= k * since[-1] / 4)
                                     & (since <= (k + 1) * since[-1] / 4)]))
                for k in range(4)]
    slowed_s = flight_kinematics(samples, height_offset_m=offset_m).slow_time_s
    # What the height foretells from the slowing: its height there, down at the landing speed.
    slowed_m = float(np.interp(t[-1] - slowed_s, t, z)) - AIRBORNE_HEIGHT_M
    return {'touchdown_m': touchdown,
            'offset_m': float(np.median(z[level])) - cruise_altitude_m,
            'descent_from_m': float(z[start] - touchdown),
            'descent_s': float(t[-1] - t[start]), 'quarters_mps': quarters,
            'slowed_s': slowed_s, 'by_pose_s': slowed_m / land_mps,
            'by_plan_s': (slowed_m - offset_m) / land_mps, 'slowed_plan_m': slowed_m - offset_m}


def _spread(values: List[float]) -> str:
    a = np.asarray(values, dtype=np.float64)
    return f'mean {a.mean():+.2f}, sd {a.std(ddof=1):.2f}, from {a.min():+.2f} to {a.max():+.2f}'


def main() -> int:
    """Print the landing's figures (see the module's docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    args = parser.parse_args()
    sheet, bags, _context = converted_flights(Path(args.data), args.work)
    base = read_parameter_file(PARAMS)
    mission = config_from_mapping(base).mission
    slow_height, land_mps = mission.land_slow_height_m, mission.land_speed_mps
    rows: Dict[int, Dict[str, Any]] = {}
    for f, bag in sorted(bags.items()):
        if sheet[f].commanded_speed_mps <= 0.0:
            continue
        samples = read_flight(bag, config_for_bag(base, bag)).samples
        row = flight_landing(samples, sheet[f].cruise_altitude_m,
                             offset_m=flight_offset_m(samples, read_mission(plan_of(bag))),
                             land_mps=land_mps)
        if row:
            rows[f] = dict(row, altitude=sheet[f].cruise_altitude_m)
    touchdown = np.array([r['touchdown_m'] for r in rows.values()], dtype=np.float64)
    offset = np.array([r['offset_m'] for r in rows.values()], dtype=np.float64)
    print(f'{len(rows)} mission flights')
    print(f'touchdown height, m: {_spread(list(touchdown))}')
    print(f'level offset, m: {_spread(list(offset))}; correlation with the touchdown height '
          f'{np.corrcoef(offset, touchdown)[0, 1]:.2f}; touchdown height less it: '
          f'{_spread(list(touchdown - offset))}')
    print('final descent by cruise altitude: flights, from (m above touchdown), duration (s)')
    for altitude in sorted({float(r['altitude']) for r in rows.values()}):
        of = [r for r in rows.values() if r['altitude'] == altitude]
        start = np.array([r['descent_from_m'] for r in of], dtype=np.float64)
        seconds = np.array([r['descent_s'] for r in of], dtype=np.float64)
        print(f'  {altitude:5.0f} m: {len(of):3d}, {start.mean():5.1f} sd {start.std():.1f}, '
              f'{seconds.mean():5.1f} sd {seconds.std():.1f}')
    slow = [np.asarray(r['quarters_mps']) for r in rows.values()
            if r['descent_from_m'] < slow_height]
    slow = [q for q in slow if np.all(q > 0.5)]  # not a hover over home
    within = float(np.median([q.std(ddof=1) for q in slow]))
    between = float(np.std([q.mean() for q in slow], ddof=1))
    print(f'slow final descents (from below {slow_height:.1f} m, descending in every quarter): '
          f'{len(slow)}; speed by quarter of its time: within a flight sd {within:.3f} m/s '
          f'(median), between the means of the flights sd {between:.3f} m/s')
    timed = [r for r in rows.values() if np.isfinite(r['slowed_s'])]
    clock = np.array([r['slowed_s'] for r in timed], dtype=np.float64)
    print(f'landings slowed from a fast descent: {len(timed)}; from the slowing to touchdown, '
          f's: {_spread(list(clock))} (median {np.median(clock):.2f}); foretold by the height '
          f'there at {land_mps:.3f} m/s, its error:')
    for frame in ('pose', 'plan'):
        by_height = np.array([r[f'by_{frame}_s'] for r in timed], dtype=np.float64)
        print(f"  the {frame}'s frame: {_spread(list(by_height - clock))}")
    # The fit's blend of the clock (at the median time) and the plan's frame, on these flights.
    median = float(np.median(clock))
    weight, _ = clock_weight(list(clock), [r['slowed_plan_m'] + AIRBORNE_HEIGHT_M for r in timed],
                             slow_time_s=median, land_speed_mps=land_mps)
    by_plan = np.array([r['by_plan_s'] for r in timed], dtype=np.float64)
    blend = weight * median + (1.0 - weight) * by_plan - clock
    print(f'  the clock at {np.sqrt(np.mean((median - clock) ** 2)):.2f} s RMS; blended with '
          f"the plan's frame at weight {weight:.2f} on the clock, "
          f'{np.sqrt(np.mean(blend ** 2)):.2f} s RMS (in sample)')
    return 0


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'landing_check.py'))
