"""The mission tracker steps over a run of holds at the cost of the look-ahead."""

import math
from pathlib import Path

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.mission.energy import mission_energy, Physics
from uav_power_estimator.core.mission.plan import parse_waypoint_csv
from uav_power_estimator.core.mission.tracker import MissionTracker

ROOT = Path(__file__).resolve().parents[2]


def test_a_run_of_holds_is_stepped_over_in_one_step_as_one_by_one():
    """The tracker's jump over holds gives what visiting each hold gave (the old loop)."""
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
            best, best_s, best_gap = min(candidates, key=lambda c: c[2])
            if best > self.index + 1:
                best, best_s, _gap = next(c for c in candidates
                                          if c[2] <= best_gap + self.TOLERANCE_M)
            if best != self.index or best_s >= self.along_m or \
                    segments[best].length_m <= 0.0:
                self.index, self.along_m = best, best_s
            current = segments[self.index]
            return self._tables[self.index](self.along_m) + self._after[self.index + 1] \
                if current.length_m > 0.0 else self._after[self.index]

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
