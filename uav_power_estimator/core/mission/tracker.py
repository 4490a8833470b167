"""
In flight, the energy to finish the mission from where the vehicle is.

:class:`MissionTracker` follows the segment the vehicle flies (the progress rule of
docs/missions.md) and gives the energy from there to the end from tables built once per
mission, so that a battery message costs a few microseconds.
"""

import bisect
import math
from typing import List, Sequence, Tuple

import numpy as np

from .energy import (
    _power_at, FloatArray, GAUSS_NODES, GAUSS_WEIGHTS, MissionEnergy, Physics,
    segment_energies, Wind)
from .simulate import AIRBORNE_HEIGHT_M, Segment, Vector
from .wind_ahead import WindAhead


class SegmentTable:
    """A function of one variable tabulated on a grid, linear in between and beyond."""

    def __init__(self, x: FloatArray, y: FloatArray) -> None:
        self.x = [float(v) for v in x]
        self.y = [float(v) for v in y]
        self.slope_end = (self.y[-1] - self.y[-2]) / (self.x[-1] - self.x[-2]) \
            if len(self.x) > 1 else 0.0

    def __call__(self, value: float) -> float:
        x, y = self.x, self.y
        if value <= x[0]:
            return y[0]
        if value >= x[-1]:
            return y[-1] + self.slope_end * (value - x[-1])
        hi = bisect.bisect_right(x, value)
        lo = hi - 1
        f = (value - x[lo]) / (x[hi] - x[lo])
        return y[lo] + f * (y[hi] - y[lo])


#: Segments tabulated at once (bounds the arrays: 17 x 3 x 6 values a segment).
_CHUNK = 1024


def energy_to_end_tables(segments: Sequence[Segment], physics: Physics, points: int = 17
                         ) -> List[Tuple[FloatArray, FloatArray]]:
    """
    Return, per segment, distances along it and the energy from each to its end.

    A motion is tabulated at ``points`` distances, each energy by Gauss-Legendre
    quadrature on each phase (ramp up, cruise, ramp down) from that point's time on; a
    hold, or a motion of no length, by its whole energy at 0 and 1 m. Vectorised over the
    segments, ``_CHUNK`` at a time.
    """
    tables: List[Tuple[FloatArray, FloatArray]] = [(np.zeros(0), np.zeros(0))] * len(segments)
    still = [i for i, seg in enumerate(segments) if seg.length_m <= 0.0]
    for i, energy in zip(still, segment_energies([segments[i] for i in still], physics)):
        tables[i] = (np.array([0.0, 1.0]), np.array([float(energy)] * 2))
    moving = [i for i, seg in enumerate(segments) if seg.length_m > 0.0]
    fraction = np.linspace(0.0, 1.0, points)
    for first in range(0, len(moving), _CHUNK):
        chunk = [segments[i] for i in moving[first:first + _CHUNK]]
        fields = np.array([(seg.v0, seg.peak, seg.accel, seg.t_up, seg.t_cruise,
                            seg.duration_s, *seg.direction) for seg in chunk])
        v0, peak, accel, t_up, t_cruise, total, d_e, d_n, d_u = (
            column[:, None, None] for column in fields.T)
        distances = np.array([seg.length_m for seg in chunk])[:, None] * fraction
        start_s = np.array([[seg.time_at(float(d)) for d in row]
                            for seg, row in zip(chunk, distances)])[:, :, None]
        cruise_end = t_up + t_cruise
        rest = np.zeros(start_s.shape[:2])
        for phase_start, phase_end in ((0.0, t_up), (t_up, cruise_end), (cruise_end, total)):
            lo = np.maximum(phase_start, start_s)
            span = np.maximum(np.minimum(phase_end, total) - lo, 0.0)
            t = lo + GAUSS_NODES * span
            speed = np.where(t < t_up, v0 + accel * t,
                             np.where(t < cruise_end, peak, peak - accel * (t - cruise_end)))
            rate = np.where(t < t_up, accel, np.where(t < cruise_end, 0.0, -accel))
            power = _power_at(speed, rate, d_e, d_n, d_u, physics)
            rest += np.sum(power * GAUSS_WEIGHTS, axis=-1) * span[:, :, 0]
        for k, i in enumerate(moving[first:first + _CHUNK]):
            tables[i] = (distances[k], rest[k])
    return tables


def _nearest_on(segment: Segment, position: Vector, from_m: float = 0.0
                ) -> Tuple[float, float]:
    """
    Return (distance along, distance from the path) of the point nearest ``position``.

    Only the part of the path from ``from_m`` on counts (progress never goes back).
    """
    d = segment.direction
    rel = (position[0] - segment.start[0], position[1] - segment.start[1],
           position[2] - segment.start[2])
    s = min(max(rel[0] * d[0] + rel[1] * d[1] + rel[2] * d[2], from_m), segment.length_m)
    gap = math.sqrt((rel[0] - d[0] * s) ** 2 + (rel[1] - d[1] * s) ** 2
                    + (rel[2] - d[2] * s) ** 2)
    return s, gap


class MissionTracker:
    """
    The energy to finish a mission from where the vehicle is, as it flies it.

    **Progress rule.** The tracker holds the segment the vehicle flies. At each position
    it looks at that segment and the next :attr:`LOOK_AHEAD` motions (holds in between
    included) and takes the one whose path passes nearest the position, or, when that one
    lies more than one motion ahead, the earliest within :attr:`TOLERANCE_M` of it (so
    that a route coming back home is not taken for its end while it starts);
    it never goes back, and never runs ahead of the plan by more than what the time since
    the first position allows (its simulated time from take-off at most :attr:`PACE`
    times the time flown plus :attr:`PACE_SLACK_S`): a wobble near home during the climb
    must not be taken for the final approach. The vehicle is then at the point of that
    path nearest to it, and the energy to finish is the simulated energy from that point
    to the segment's end plus every later segment's. The holds just before the motion the
    vehicle has reached (a plan's hold, a stop at a waypoint) count in full until it gets
    there, then run out over their simulated time from that moment, or at once when the
    vehicle is :attr:`TOLERANCE_M` along that motion: arriving at a waypoint does not
    spend the time the vehicle rests there.
    The position is the local ENU of home (the pose), so the plan and the pose must share
    that frame; ``finished`` turns true when the last segment is reached within
    :data:`.simulate.AIRBORNE_HEIGHT_M` of its end.
    """

    #: How many motions ahead of the current one the tracker considers.
    LOOK_AHEAD = 3
    #: A later motion is taken only when it passes this much nearer than an earlier one, m.
    TOLERANCE_M = 5.0
    #: Progress never runs ahead of this many times the time flown, plus the slack.
    PACE = 1.5
    PACE_SLACK_S = 30.0

    def __init__(self, energy: MissionEnergy, physics: Physics, *,
                 air_speed_limit_mps: float = 0.0) -> None:
        """
        Tabulate each segment's energy to its end and the suffix sums (once).

        :param air_speed_limit_mps: ``mission.air_speed_limit_mps``, for the wind ahead.
        """
        self.segments = energy.flight.segments
        self.error_mean = energy.energy_error_mean
        self.error_p95 = energy.energy_error_p95
        self._tables = [SegmentTable(distances, rest) for distances, rest
                        in energy_to_end_tables(self.segments, physics)]
        energies = [float(e) for e in energy.segment_energy_j]
        self._after = [0.0] * (len(energies) + 1)
        for i in range(len(energies) - 1, -1, -1):
            self._after[i] = self._after[i + 1] + energies[i]
        # The final landing's segments (the last leg, when it lands), for its own error.
        legs = energy.flight.legs
        last = len(legs) - 1 if legs and legs[-1].kind == 'land' else -1
        self._landing = [s.leg == last for s in self.segments]
        self._after_landing = [0.0] * (len(energies) + 1)
        for i in range(len(energies) - 1, -1, -1):
            self._after_landing[i] = self._after_landing[i + 1] + (
                energies[i] if self._landing[i] else 0.0)
        self._starts = [0.0] * len(self.segments)
        for i in range(1, len(self.segments)):
            self._starts[i] = self._starts[i - 1] + self.segments[i - 1].duration_s
        # The first motion (a segment with a length) at or after each index: a run of
        # holds is stepped over in one step, not one by one.
        count = len(self.segments)
        self._next_motion = [count] * (count + 1)
        for i in range(count - 1, -1, -1):
            self._next_motion[i] = i if self.segments[i].length_m > 0.0 \
                else self._next_motion[i + 1]
        # The run of holds just before each segment: their energy and time.
        self._holds_before = [(0.0, 0.0)] * (count + 1)
        for i in range(1, count + 1):
            previous = self.segments[i - 1]
            if previous.length_m <= 0.0:
                held_j, held_s = self._holds_before[i - 1]
                self._holds_before[i] = (held_j + energies[i - 1],
                                         held_s + previous.duration_s)
        self._first_s = math.nan
        self._reached_s = math.nan  # when the current segment was reached
        self.index = 0
        self.along_m = 0.0
        # Made here, with the tables (on the node's worker thread), not in a callback.
        self._wind_ahead = WindAhead(self.segments, self._landing, physics,
                                     air_speed_limit_mps=air_speed_limit_mps)

    def wind_extra_j(self, wind: Wind) -> float:
        """Return what ``wind`` adds to the simulated energy left (:mod:`.wind_ahead`), J."""
        if not (wind.east_mps or wind.north_mps) or not self.segments:
            return 0.0
        segment = self.segments[self.index]
        left = (1.0 - self.along_m / segment.length_m if segment.length_m > 0.0 else 1.0)
        return self._wind_ahead.extra_j(self.index, min(max(left, 0.0), 1.0), wind)

    def update(self, position: Vector, stamp_s: float = math.nan) -> float:
        """
        Advance with a position; return the simulated energy left to touchdown, J.

        :param position: the local (east, north, up) position.
        :param stamp_s: its time; with it, progress stays within what could have been
            flown (see the class's rule).
        """
        segments = self.segments
        if not segments:
            return 0.0
        if math.isfinite(stamp_s) and not math.isfinite(self._first_s):
            self._first_s = stamp_s
        horizon = (self.PACE * (stamp_s - self._first_s) + self.PACE_SLACK_S
                   if math.isfinite(stamp_s) else math.inf)
        candidates = []
        considered = 0
        i = self.index
        while i < len(segments) and considered <= self.LOOK_AHEAD:
            # The current segment, then the motions after it (the holds between skipped).
            segment = segments[i]
            s, gap = _nearest_on(segment, position, self.along_m if i == self.index else 0.0)
            if i == self.index or self._starts[i] + segment.time_at(s) <= horizon:
                candidates.append((i, s, gap))
            considered += 1
            i = self._next_motion[i + 1]
        best, best_s, best_gap = min(candidates, key=lambda c: c[2])
        if best > self._next_motion[self.index + 1]:
            # More than one motion ahead (the holds between not counted): the earliest
            # candidate about as near instead. A route that comes back home passes its
            # first leg's start again, and must not be taken for its end.
            best, best_s, _gap = next(c for c in candidates
                                      if c[2] <= best_gap + self.TOLERANCE_M)
        if best != self.index:
            self._reached_s = stamp_s
        if best != self.index or best_s >= self.along_m or \
                segments[best].length_m <= 0.0:
            self.index, self.along_m = best, best_s
        current = segments[self.index]
        if current.length_m <= 0.0:
            return self._after[self.index]
        return self._tables[self.index](self.along_m) + self._after[self.index + 1] \
            + self._holds_left(stamp_s)

    def _holds_left(self, stamp_s: float) -> float:
        """Return what is left of the holds just before the current motion, J."""
        energy, seconds = self._holds_before[self.index]
        if energy == 0.0 or self.along_m > self.TOLERANCE_M:
            return 0.0
        if not (math.isfinite(stamp_s) and math.isfinite(self._reached_s)):
            return energy
        return energy * min(max(1.0 - (stamp_s - self._reached_s) / seconds, 0.0), 1.0) \
            if seconds > 0.0 else 0.0

    def landing_left(self) -> float:
        """Return how much of the simulated energy left is the final landing's, J."""
        if not self.segments:
            return 0.0
        i = self.index
        if self._landing[i] and self.segments[i].length_m > 0.0:
            return self._tables[i](self.along_m) + self._after_landing[i + 1]
        return self._after_landing[i + 1] + (
            self._after_landing[i] - self._after_landing[i + 1]
            if self.segments[i].length_m <= 0.0 else 0.0)

    @property
    def in_landing(self) -> bool:
        """Return whether the vehicle flies the final landing now."""
        i = self.index
        return bool(self.segments) and self._landing[i] and self.segments[i].length_m > 0.0

    @property
    def finished(self) -> bool:
        """Return whether the vehicle has reached the end of the last segment."""
        last = len(self.segments) - 1
        return self.index == last and \
            self.segments[last].length_m - self.along_m <= AIRBORNE_HEIGHT_M


def remaining_path_m(tracker: MissionTracker) -> float:
    """Return the path length left to fly from the tracker's point to touchdown, m."""
    segments = tracker.segments
    if not segments:
        return 0.0
    rest = sum(s.length_m for s in segments[tracker.index + 1:])
    return rest + max(segments[tracker.index].length_m - tracker.along_m, 0.0)
