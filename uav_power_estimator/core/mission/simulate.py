"""
A mission to a flight: the straight segments and speed profiles a multirotor autopilot flies.

The rules, after PX4's and ArduPilot's multicopter mission modes, each limit an airframe
parameter (``mission.*``, :class:`.settings.MissionSettings`):

- **take-off**: a vertical climb at home to the take-off altitude at the climb speed;
- **legs**: a straight line to each waypoint. The vehicle **stops at every waypoint**
  (no smoothed turn: both autopilots stop at a waypoint without an acceptance radius to
  spare, and the CMU flights do). Along a leg it accelerates, cruises and decelerates at
  the acceleration limits: the horizontal speed is the commanded speed times
  ``mission.speed_fraction``, within ``mission.cruise_speed_limit_mps``, a climbing or
  descending leg is slowed so that its vertical speed stays within the climb or descent
  speed, and a leg too short to reach its speed peaks lower (a triangular profile);
- **stops**: a horizontal leg starts with ``mission.stop_time_s`` at rest, the time a real
  leg takes beyond its trapezoid (the autopilot turns towards the leg, eases into and out
  of its ramps, and settles; fitted from flights, 0 by default);
- **holds**: at rest, for their time;
- **return home**: a climb to ``mission.return_altitude_m`` when below it, a level leg
  home, then a landing;
- **landing**: a vertical descent at the descent speed down to
  ``mission.land_slow_height_m``, where it slows to the landing speed, down to the ground.

The simulation spans take-off to touchdown as the benchmark measures it: from the moment
the vehicle passes :data:`AIRBORNE_HEIGHT_M` above home to the moment it comes down
through it again. Each segment's speed along its path is a trapezoid: from ``v0`` at
``accel`` up to ``peak``, a cruise, and down to ``v1``.
"""

from array import array
from dataclasses import dataclass, field
import math
from typing import Callable, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .plan import Mission, Step
from .settings import MissionSettings
from .straight_legs import (
    air_limited_mps, CHUNK, FloatArray, rest_to_rest_fields, StraightLegs, WindVector)

#: The take-off-to-touchdown span: above this height over home.
AIRBORNE_HEIGHT_M = 0.5

Vector = Tuple[float, float, float]


class Segment(NamedTuple):
    """
    One straight motion at a trapezoid speed profile, or a hold (``length_m`` 0).

    A named tuple: a plan of 100,000 waypoints makes 100,000 of them, and a tuple is made
    several times faster than a frozen dataclass.

    :ivar start: (east, north, up) where it starts, m.
    :ivar direction: unit vector of the motion (zeros for a hold).
    :ivar length_m: the path length.
    :ivar v0: speed along the path at the start, m/s.
    :ivar peak: the highest speed reached, m/s.
    :ivar v1: speed at the end, m/s.
    :ivar accel: acceleration and deceleration along the path, m/s^2.
    :ivar t_up: time accelerating from ``v0`` to ``peak``.
    :ivar t_cruise: time at ``peak``.
    :ivar t_down: time decelerating from ``peak`` to ``v1``.
    :ivar hold_s: time at rest (holds only).
    :ivar leg: index of the leg (the row of the per-leg table) it belongs to.
    """

    start: Vector
    direction: Vector
    length_m: float
    v0: float
    peak: float
    v1: float
    accel: float
    t_up: float
    t_cruise: float
    t_down: float
    hold_s: float
    leg: int

    @property
    def duration_s(self) -> float:
        """Return how long the segment takes."""
        return self.t_up + self.t_cruise + self.t_down + self.hold_s

    @property
    def end(self) -> Vector:
        """Return where the segment ends."""
        return _along(self.start, self.direction, self.length_m)

    def distance_at(self, t: float) -> float:
        """Return the distance along the path ``t`` seconds into the segment."""
        if self.hold_s > 0.0 or self.length_m <= 0.0:
            return 0.0
        t = min(max(t, 0.0), self.t_up + self.t_cruise + self.t_down)
        up = min(t, self.t_up)
        s = self.v0 * up + 0.5 * self.accel * up * up
        if t <= self.t_up:
            return s
        cruise = min(t - self.t_up, self.t_cruise)
        s += self.peak * cruise
        if t <= self.t_up + self.t_cruise:
            return s
        down = t - self.t_up - self.t_cruise
        return min(s + self.peak * down - 0.5 * self.accel * down * down, self.length_m)

    def time_at(self, s: float) -> float:
        """Return the time at which the segment has covered ``s`` m (the inverse)."""
        if self.hold_s > 0.0 or self.length_m <= 0.0:
            return 0.0
        s = min(max(s, 0.0), self.length_m)
        a = self.accel
        s_up = self.v0 * self.t_up + 0.5 * a * self.t_up ** 2
        if s <= s_up:
            return _ramp_time(self.v0, a, s)
        s_cruise = self.peak * self.t_cruise
        if s <= s_up + s_cruise:
            return self.t_up + (s - s_up) / self.peak
        rest = s - s_up - s_cruise
        return self.t_up + self.t_cruise + _ramp_time(self.peak, -a, rest, self.t_down)


class Leg(NamedTuple):
    """
    One row of the per-leg table: a step of the mission.

    :ivar kind: ``takeoff``, ``fly``, ``hold``, ``home`` or ``land``.
    :ivar item: the plan item (or file row) of the step.
    :ivar end: where the leg ends, (east, north, up) m.
    """

    kind: str
    item: int
    end: Vector


@dataclass(frozen=True)
class Flight:
    """
    A simulated mission: its segments in order and its legs.

    :ivar segments: the motions, take-off first.
    :ivar legs: the rows of the per-leg table; each segment names its leg.
    :ivar straight: its straight legs as arrays (:func:`simulate` sets them; the
        energy-optimal speed search reads them).
    """

    segments: Tuple[Segment, ...]
    legs: Tuple[Leg, ...]
    straight: Optional[StraightLegs] = field(default=None, compare=False, repr=False)

    @property
    def duration_s(self) -> float:
        """Return the flight's duration, take-off to touchdown."""
        return sum(s.duration_s for s in self.segments)

    @property
    def distance_m(self) -> float:
        """Return the path length flown, take-off to touchdown (3-D)."""
        return sum(s.length_m for s in self.segments)


def _along(start: Vector, direction: Vector, s: float) -> Vector:
    return (start[0] + direction[0] * s, start[1] + direction[1] * s,
            start[2] + direction[2] * s)


def _ramp_time(v0: float, a: float, s: float, limit: float = math.inf) -> float:
    """Return the time to cover ``s`` from speed ``v0`` at constant acceleration ``a``."""
    if abs(a) < 1e-12:
        return s / v0 if v0 > 0.0 else 0.0
    disc = max(v0 * v0 + 2.0 * a * s, 0.0)
    return min((math.sqrt(disc) - v0) / a, limit)


def trapezoid(start: Vector, end: Vector, *, peak: float, accel: float, v0: float = 0.0,
              v1: float = 0.0, leg: int = 0) -> Segment:
    """
    Return the segment from ``start`` to ``end`` at a trapezoid speed profile.

    A segment too short to reach ``peak`` peaks at the speed where accelerating from ``v0``
    and decelerating to ``v1`` meet. ``peak`` must be positive.
    """
    d = (end[0] - start[0], end[1] - start[1], end[2] - start[2])
    length = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    if length <= 1e-9:
        return Segment(start, (0.0, 0.0, 0.0), 0.0, v0, v0, v0, accel, 0.0, 0.0, 0.0, 0.0,
                       leg)
    direction = (d[0] / length, d[1] / length, d[2] / length)
    top = peak
    needed = ((top * top - v0 * v0) + (top * top - v1 * v1)) / (2.0 * accel)
    if needed > length:
        top = math.sqrt(max((2.0 * accel * length + v0 * v0 + v1 * v1) / 2.0, 0.0))
        top = max(top, v0, v1, 1e-6)
    t_up = max(top - v0, 0.0) / accel
    t_down = max(top - v1, 0.0) / accel
    ramps = (v0 * t_up + 0.5 * accel * t_up ** 2) + (top * t_down - 0.5 * accel * t_down ** 2)
    t_cruise = max(length - ramps, 0.0) / top
    return Segment(start, direction, length, v0, top, v1, accel, t_up, t_cruise, t_down,
                   0.0, leg)


def hold(at: Vector, seconds: float, *, leg: int = 0) -> Segment:
    """Return a hold of ``seconds`` at rest at ``at``."""
    return Segment(at, (0.0, 0.0, 0.0), 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, seconds, leg)


def leg_limits(start: Vector, end: Vector, *, horizontal_mps: float, climb_mps: float,
               descent_mps: float, settings: MissionSettings,
               wind: WindVector = (0.0, 0.0)) -> Tuple[float, float]:
    """
    Return the (speed, acceleration) along a straight leg within every limit.

    The horizontal part stays within ``horizontal_mps``, ``mission.cruise_speed_limit_mps``
    and, in ``wind``, ``mission.air_speed_limit_mps`` through the air
    (:func:`.straight_legs.ground_speed_limit`) and the horizontal acceleration, the
    vertical part within the climb or descent speed and the vertical acceleration.
    """
    horizontal_mps = air_limited_mps(settings.horizontal_limit_mps(horizontal_mps),
                                     end[0] - start[0], end[1] - start[1], settings, wind)
    dh = math.hypot(end[0] - start[0], end[1] - start[1])
    dz = end[2] - start[2]
    length = math.hypot(dh, dz)
    if length <= 1e-9:
        return max(horizontal_mps, 1e-6), settings.horizontal_acceleration_mps2
    c, s = dh / length, abs(dz) / length
    vertical_limit = climb_mps if dz > 0.0 else descent_mps
    speed = min(horizontal_mps / c if c > 1e-9 else math.inf,
                vertical_limit / s if s > 1e-9 else math.inf)
    accel = min(settings.horizontal_acceleration_mps2 / c if c > 1e-9 else math.inf,
                settings.vertical_acceleration_mps2 / s if s > 1e-9 else math.inf)
    return speed, accel


def landing(at: Vector, *, settings: MissionSettings, descent_mps: float = 0.0,
            leg: int = 0) -> List[Segment]:
    """
    Return the segments of a landing from ``at`` down to touchdown.

    Fast at the descent speed to ``mission.land_slow_height_m``, then at the landing speed
    down to :data:`AIRBORNE_HEIGHT_M`, where the span of the flight ends.
    """
    fast = descent_mps or settings.descent_speed_mps
    slow = min(settings.land_speed_mps, fast)
    accel = settings.vertical_acceleration_mps2
    bottom = AIRBORNE_HEIGHT_M
    corner = max(settings.land_slow_height_m, bottom)
    segments = []
    x, y, z = at
    if z > corner:
        segments.append(trapezoid((x, y, z), (x, y, corner), peak=fast, accel=accel,
                                  v1=slow, leg=leg))
        v0 = slow
        z = corner
    else:
        v0 = 0.0
    if z > bottom:
        segments.append(trapezoid((x, y, z), (x, y, bottom), peak=slow, accel=accel, v0=v0,
                                  v1=slow, leg=leg))
    return segments


def take_off(up_m: float, *, settings: MissionSettings, climb_mps: float = 0.0,
             leg: int = 0, at: Tuple[float, float] = (0.0, 0.0)) -> Segment:
    """Return the take-off: from :data:`AIRBORNE_HEIGHT_M` at ``at`` to ``up_m``, to rest."""
    climb = climb_mps or settings.climb_speed_mps
    accel = settings.vertical_acceleration_mps2
    bottom = AIRBORNE_HEIGHT_M
    # Passing the bottom of the span, the vehicle has accelerated from rest over it.
    v0 = min(math.sqrt(2.0 * accel * bottom), climb)
    return trapezoid((at[0], at[1], bottom), (at[0], at[1], max(up_m, bottom)), peak=climb,
                     accel=accel, v0=v0, leg=leg)


#: A leg travelling less than this horizontally starts without a stop (mission.stop_time_s), m.
STOP_MIN_HORIZONTAL_M = 1.0

#: Flies a straight leg from a position to a target (the step, its leg's index, the
#: horizontal speed, and whether that is the step's commanded speed rather than a return's);
#: returns whether there was a leg (False when already there).
FlyTo = Callable[[Vector, Vector, Step, int, float, bool], bool]


def walk(mission: Mission, settings: MissionSettings, segments: List[Segment],
         fly_to: FlyTo, *, speed_mps: float = 0.0, return_speed_mps: float = 0.0,
         start: Optional[Vector] = None) -> List[Leg]:
    """
    Walk a mission's steps; return the legs.

    The take-offs, holds and landings are appended to ``segments``, and each straight leg
    is handed to ``fly_to``.

    :func:`simulate` builds each straight leg's segment as it comes; the energy-optimal
    speed search tabulates them all at once (:func:`.energy.uniform_speed_energy`).
    """
    legs: List[Leg] = []
    home = (mission.home_east_m, mission.home_north_m)
    position: Vector = start if start is not None else (home[0], home[1], 0.0)
    default = mission.default_speed_mps or settings.default_speed_mps

    def stop(start: Vector, end: Vector, leg: int) -> None:
        # A horizontal leg's stop: its time beyond the trapezoid, at rest where it starts.
        if settings.stop_time_s > 0.0 and \
                math.hypot(end[0] - start[0], end[1] - start[1]) > STOP_MIN_HORIZONTAL_M:
            segments.append(hold(start, settings.stop_time_s, leg=leg))

    def horizontal(step: Step) -> float:
        commanded = speed_mps or step.speed_mps or default
        return commanded * settings.speed_fraction

    for step in mission.steps:
        leg = len(legs)
        if step.kind == 'takeoff':
            # At home, or where the vehicle landed last (a delivery takes off again there).
            segment = take_off(step.up_m, settings=settings, climb_mps=step.climb_mps,
                               leg=leg, at=(position[0], position[1]))
            segments.append(segment)
            position = segment.end
        elif step.kind == 'fly':
            target = (step.east_m, step.north_m, step.up_m)
            stop(position, target, leg)
            flown = fly_to(position, target, step, leg, horizontal(step), True)
            position = target
            if not flown:
                continue  # already there: no leg
        elif step.kind == 'hold':
            segments.append(hold(position, step.hold_s, leg=leg))
        elif step.kind in ('home', 'land'):
            if step.kind == 'home':
                floor = settings.return_altitude_m
                if position[2] < floor:
                    target = (position[0], position[1], floor)
                    fly_to(position, target, step, leg, horizontal(step), True)
                    position = target
                speed = (return_speed_mps or settings.return_speed_mps or horizontal(step))
                target = (home[0], home[1], position[2])
                stop(position, target, leg)
                fly_to(position, target, step, leg, speed, False)
                position = target
                legs.append(Leg(step.kind, step.item, position))
                leg = len(legs)
            segments.extend(landing(position, settings=settings,
                                    descent_mps=step.descent_mps, leg=leg))
            position = (position[0], position[1], AIRBORNE_HEIGHT_M)
            legs.append(Leg('land', step.item, position))
            if step.kind == 'home':
                break  # nothing is flown after a return to launch
            continue
        legs.append(Leg(step.kind, step.item, position))
    return legs


def simulate(mission: Mission, settings: MissionSettings, *, speed_mps: float = 0.0,
             return_speed_mps: float = 0.0, start: Optional[Vector] = None,
             wind: WindVector = (0.0, 0.0)) -> Flight:
    """
    Return the flight of a mission: its segments and legs.

    :param mission: the mission.
    :param settings: how the airframe flies it.
    :param speed_mps: when positive, the horizontal speed of every leg (the energy-optimal
        speed search flies one speed everywhere); else each leg's commanded speed.
    :param return_speed_mps: the horizontal speed of a return home (0 = as commanded, or
        the default); the energy module passes the best-range speed.
    :param start: where the vehicle is, in the air, when the mission starts without a
        take-off (a mission manager's remaining path); None: on the ground at home.
    :param wind: a steady wind (east, north, m/s): the straight legs' horizontal speed
        stays within ``mission.air_speed_limit_mps`` through the air.
    """
    segments: List[Optional[Segment]] = []
    rows = array('d')  # six numbers a leg, with no tuple kept for each
    commanded_legs = array('b')
    slots = array('q')
    starts: List[Vector] = []
    owners = array('q')

    def fly_to(position: Vector, target: Vector, step: Step, leg: int,
               horizontal_mps: float, commanded: bool) -> bool:
        # Taken down here and made all at once after the walk (straight_segments).
        d = (target[0] - position[0], target[1] - position[1], target[2] - position[2])
        if math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) <= 1e-9:
            return False  # as trapezoid(): no segment
        rows.extend((*d, horizontal_mps, step.climb_mps or settings.climb_speed_mps,
                     step.descent_mps or settings.descent_speed_mps))
        commanded_legs.append(commanded)
        slots.append(len(segments))
        starts.append(position)
        owners.append(leg)
        segments.append(None)
        return True

    legs = walk(mission, settings, segments, fly_to,  # type: ignore[arg-type]
                speed_mps=speed_mps, return_speed_mps=return_speed_mps, start=start)
    table = np.frombuffer(rows, dtype=np.float64).reshape(-1, 6).T.copy()
    for slot, segment in zip(slots, straight_segments(table, starts, owners, settings,
                                                      wind=wind)):
        segments[slot] = segment
    straight = StraightLegs(table, np.frombuffer(commanded_legs, dtype=np.int8).astype(bool),
                            np.frombuffer(slots, dtype=np.int64).copy())
    return Flight(tuple(segments), tuple(legs), straight)  # type: ignore[arg-type]


def straight_segments(rows: FloatArray, starts: Sequence[Vector], owners: Sequence[int],
                      settings: MissionSettings, *,
                      wind: WindVector = (0.0, 0.0)) -> List[Segment]:
    """
    Return the segments of straight legs from rest to rest, in order, made at once.

    Each is :func:`trapezoid` at :func:`leg_limits` from its start by its row's offset, in
    array arithmetic (:func:`.straight_legs.rest_to_rest_fields`).

    :param rows: one column per leg: dx, dy, dz, the horizontal, climb and descent speeds
        (none of the legs 0 long).
    :param starts: where each starts.
    :param owners: each one's leg index (the row of the per-leg table).
    """
    segments: List[Segment] = []
    for i in range(0, rows.shape[1], CHUNK):
        fields = rest_to_rest_fields(rows[:, i:i + CHUNK], settings, wind)
        _, top, accel, t_up, t_cruise, t_down, _, east, north, up, path = fields.tolist()
        segments.extend(
            Segment(begin, (e, n, u), length, 0.0, peak, 0.0, a, ramp_up, cruise, ramp_down,
                    0.0, leg)
            for begin, e, n, u, length, peak, a, ramp_up, cruise, ramp_down, leg in zip(
                starts[i:i + CHUNK], east, north, up, path, top, accel, t_up, t_cruise,
                t_down, owners[i:i + CHUNK]))
    return segments
