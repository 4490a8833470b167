"""The mission tracker steps over holds: at the cost of the look-ahead, and in time."""

import math
from pathlib import Path

import pytest

from uav_power_estimator.core.config import (
    config_from_mapping, load_config, read_parameter_file)
from uav_power_estimator.core.mission.energy import mission_energy, Physics
from uav_power_estimator.core.mission.plan import parse_waypoint_csv
from uav_power_estimator.core.mission.tracker import MissionTracker

ROOT = Path(__file__).resolve().parents[2]


def test_a_run_of_holds_is_stepped_over_in_one_step_as_one_by_one():
    """
    The tracker's jump over holds gives what visiting each hold gives (the loop before it).

    "More than one motion ahead" counts motions, not segments; the holds just before the
    motion reached count in full while the vehicle is near its start (no time given).
    """
    from uav_power_estimator.core.mission import tracker as tracking
    config = load_config(ROOT / 'config' / 'paper_table1.yaml')
    rows = ['east_m,north_m,up_m,speed_mps,hold_s', '0,0,20,5,0', '100,0,20,5,0']
    rows += ['100,0,20,5,1'] * 2000 + ['200,0,20,5,0', '200,100,20,5,3']
    mission = parse_waypoint_csv('\n'.join(rows) + '\n')
    energy = mission_energy(mission, config)
    assert sum(1 for s in energy.flight.segments if s.length_m <= 0.0) >= 2000

    class OneByOne(MissionTracker):
        def update(self, position, stamp_s=math.nan):  # the loop before the jump
            segments, candidates, considered, i = self.segments, [], 0, self.index
            while i < len(segments) and considered <= self.LOOK_AHEAD:
                segment = segments[i]
                if segment.length_m > 0.0 or i == self.index:
                    s, gap = tracking._nearest_on(segment, position,
                                                  self.along_m if i == self.index else 0.0)
                    candidates.append((i, s, gap))
                    considered += 1
                i += 1
            nearest = min(candidates, key=lambda c: c[2])
            best, best_s, best_gap = nearest
            if candidates.index(nearest) > 1:  # more than one motion ahead
                best, best_s, _gap = next(c for c in candidates
                                          if c[2] <= best_gap + self.TOLERANCE_M)
            if best != self.index or best_s >= self.along_m or \
                    segments[best].length_m <= 0.0:
                self.index, self.along_m = best, best_s
            current = segments[self.index]
            if current.length_m <= 0.0:
                return self._after[self.index]
            held, i = 0.0, self.index - 1  # the holds just before, in full (no stamps)
            while i >= 0 and segments[i].length_m <= 0.0:
                held, i = held + self._tables[i](0.0), i - 1
            return self._tables[self.index](self.along_m) + self._after[self.index + 1] \
                + (held if self.along_m <= self.TOLERANCE_M else 0.0)

    physics = Physics.of(config)
    jump, walk = MissionTracker(energy, physics), OneByOne(energy, physics)
    path = ([(0.0, 0.0, z) for z in range(0, 21, 2)]
            + [(x, 0.0, 20.0) for x in range(0, 201, 5)]
            + [(200.0, y, 20.0) for y in range(0, 101, 5)]
            + [(200.0, 100.0, z) for z in range(20, -1, -2)])
    for position in path:
        assert jump.update(position) == walk.update(position)
        assert (jump.index, jump.along_m) == (walk.index, walk.along_m)
    assert jump.index > 2000


def _stopping_mission(stop_s, home_hold_s=0.0):
    """Return a there-and-back mission's energy (a stop before each leg), and physics."""
    mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps,hold_s\n0,0,20,5,0\n'
                                 f'100,0,20,5,0\n0,0,20,5,{home_hold_s}\n')
    values = dict(read_parameter_file(ROOT / 'config' / 'paper_table1.yaml'),
                  **{'mission.stop_time_s': stop_s})
    config = config_from_mapping(values)
    return mission_energy(mission, config), Physics.of(config)


def test_a_vehicle_descending_past_a_hold_is_on_the_landing():
    """With a hold between the leg home and the landing, a few metres down is landing."""
    energy, physics = _stopping_mission(2.0, home_hold_s=3.0)
    tracker = MissionTracker(energy, physics)
    path = ([(0.0, 0.0, z) for z in range(0, 21, 2)]
            + [(x, 0.0, 20.0) for x in range(0, 101, 5)]
            + [(x, 0.0, 20.0) for x in range(100, -1, -5)])
    for position in path:
        tracker.update(position)
    home_leg = tracker.segments[tracker.index].leg
    left = tracker.update((0.0, 0.0, 17.0))  # 3 m down: within TOLERANCE_M of the leg's end
    landing = tracker.segments[tracker.index]
    assert landing.leg > home_leg and landing.direction[2] < 0.0
    assert left < energy.segment_energy_j[-1] + energy.segment_energy_j[-2]


def test_a_hold_runs_out_over_its_time_after_the_vehicle_gets_there():
    """Arriving at a waypoint does not spend the stop: it runs out over its time."""
    energy, physics = _stopping_mission(4.0)
    stop = [s for s in energy.flight.segments if s.length_m <= 0.0][-1]  # the way back's
    stop_j = float(energy.segment_energy_j[energy.flight.segments.index(stop)])
    assert stop.hold_s == 4.0 and stop_j > 0.0

    def tracked(last, stamp):
        tracker = MissionTracker(energy, physics)
        path = [(0.0, 0.0, z) for z in range(0, 21, 2)] + \
            [(x, 0.0, 20.0) for x in range(0, 101, 5)]
        for k, position in enumerate(path):
            tracker.update(position, float(k))
        reached = float(len(path))
        tracker.update((99.0, 0.0, 20.0), reached)  # on the way back already, at its start
        return tracker, tracker.update(last, reached + stamp)

    at_once, left_now = tracked((99.0, 0.0, 20.0), 0.0)
    _, half = tracked((99.0, 0.0, 20.0), 2.0)
    _, spent = tracked((99.0, 0.0, 20.0), 5.0)
    _, gone = tracked((90.0, 0.0, 20.0), 1.0)  # 10 m along the way back: moved on
    assert at_once.index == energy.flight.segments.index(stop) + 1  # the motion after it
    assert left_now - half == pytest.approx(stop_j / 2.0, rel=1e-6)
    assert left_now - spent == pytest.approx(stop_j, rel=1e-6)
    assert gone < spent
