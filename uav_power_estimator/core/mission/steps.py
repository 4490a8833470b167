"""
The Mission a plan is read to: the steps a multirotor autopilot flies.

A :class:`Mission` is what a multirotor autopilot flies, in the local east-north-up
frame of home (:mod:`..geodesy`): a vertical take-off, then a sequence of flights to
points, holds, and an ending (a landing where it is, or a return home and a landing).

Each step's values are checked against plausible limits, and one beyond them is
refused in one line (it would make the flight endless).
"""

from dataclasses import dataclass, field, replace
import math
from typing import Any, NamedTuple, Optional, Sequence, Tuple

from ..errors import InputError
from ..geodesy import Geodetic


#: Plausible limits: a speed in m/s, a hold in s, a height above home and a distance from
#: home in m. A value beyond them is refused in one line (it would make the flight endless).
SPEED_LIMITS_MPS = (0.01, 1000.0)


MAX_HOLD_S = 1.0e6


HEIGHT_LIMITS_M = (-1.0e4, 1.0e5)


MAX_DISTANCE_M = 1.0e7


#: The most steps a mission may have (its take-offs, waypoints, holds and landings):
#: ``plan`` costs 100,000 waypoints in a few seconds and under 200 MB, and about twice
#: that at this limit (docs/missions.md); a longer one is refused in one line.
MAX_MISSION_STEPS = 250_000


def check_step_count(count: int, source: str, what: str = 'steps') -> None:
    """Refuse, in one line, a mission of more than :data:`MAX_MISSION_STEPS` steps."""
    if count > MAX_MISSION_STEPS:
        raise InputError(f'{source}: {count} {what}, more than a mission may have '
                         f'({MAX_MISSION_STEPS} steps)')


def check_speed(speed: float, what: str) -> None:
    low, high = SPEED_LIMITS_MPS
    if not (math.isfinite(speed) and speed > 0.0):
        raise InputError(f'{what} {speed!r}: a speed must be a number above 0')
    if not low <= speed <= high:
        raise InputError(f'{what} {speed:g} m/s: outside {low:g} to {high:g} m/s')


def check_point(east: float, north: float, up: float, what: str) -> None:
    if not (math.isfinite(east) and math.isfinite(north)
            and math.hypot(east, north) <= MAX_DISTANCE_M):
        raise InputError(f'{what}: more than {MAX_DISTANCE_M:g} m from home')
    low, high = HEIGHT_LIMITS_M
    if not (math.isfinite(up) and low <= up <= high):
        raise InputError(f'{what}: a height of {up:g} m above home, outside {low:g} to '
                         f'{high:g} m')


def check_hold(hold: float, what: str) -> None:
    if not (math.isfinite(hold) and 0.0 <= hold <= MAX_HOLD_S):
        raise InputError(f'{what}: a hold of {hold:g} s (0 to {MAX_HOLD_S:g} s)')


class Step(NamedTuple):
    """
    One action of a mission, in the local frame of home (east, north, up in m).

    A named tuple: a plan of 100,000 waypoints makes 100,000 of them, and a tuple is made
    several times faster than a frozen dataclass.

    :ivar kind: ``takeoff`` (climb at home to ``up_m``), ``fly`` (a straight leg to the
        point), ``hold`` (stay ``hold_s`` seconds), ``land`` (descend where the vehicle
        is, to the ground) or ``home`` (fly home at the height it has, then land).
    :ivar east_m: the point's east, for ``fly``.
    :ivar north_m: the point's north, for ``fly``.
    :ivar up_m: the point's height above home, for ``takeoff`` and ``fly``.
    :ivar speed_mps: commanded horizontal speed of a ``fly`` leg (0 for the default).
    :ivar climb_mps: commanded climb speed for this step (0 for the airframe's).
    :ivar descent_mps: commanded descent speed for this step (0 for the airframe's).
    :ivar hold_s: the duration of a ``hold``.
    :ivar item: the plan item (or file row) it comes from, for messages and per-leg tables.
    """

    kind: str
    east_m: float = 0.0
    north_m: float = 0.0
    up_m: float = 0.0
    speed_mps: float = 0.0
    climb_mps: float = 0.0
    descent_mps: float = 0.0
    hold_s: float = 0.0
    item: int = -1


@dataclass(frozen=True)
class Mission:
    """
    A mission: the steps a multirotor flies from take-off to touchdown.

    :ivar steps: the steps, a ``takeoff`` first and a ``land`` or ``home`` last.
    :ivar home: home's geodetic position, when the plan gives one.
    :ivar default_speed_mps: the plan's default horizontal speed (0: the airframe's).
    :ivar notes: items passed over, and assumptions, one line each.
    :ivar source: the file it was read from.
    :ivar home_east_m: where home is in the frame of the steps (0 but for a plan moved to
        another origin), east.
    :ivar home_north_m: the same, north.
    """

    steps: Tuple[Step, ...]
    home: Optional[Geodetic] = None
    default_speed_mps: float = 0.0
    notes: Tuple[str, ...] = field(default_factory=tuple)
    source: str = ''
    home_east_m: float = 0.0
    home_north_m: float = 0.0

    def shifted(self, east_m: float, north_m: float) -> 'Mission':
        """Return the mission with its horizontal positions (home too) moved."""
        steps = tuple(step._replace(east_m=step.east_m + east_m,
                                    north_m=step.north_m + north_m) if step.kind == 'fly'
                      else step for step in self.steps)
        return replace(self, steps=steps, home_east_m=self.home_east_m + east_m,
                       home_north_m=self.home_north_m + north_m)


def path_mission(points: Sequence[Tuple[float, float, float]], *, source: str = 'path'
                 ) -> Mission:
    """
    Return the mission of a mission manager's remaining path: fly to each point, land.

    The points are local (east, north, up) positions of home; the vehicle flies them at
    the default speed from where it is and lands below the last one.
    """
    if not points:
        raise InputError(f'{source}: an empty path')
    for i, (e, n, u) in enumerate(points):  # the limits of a plan's waypoints
        check_point(e, n, u, f'{source}: pose {i}')
    steps = [Step('fly', float(e), float(n), float(u), item=i)
             for i, (e, n, u) in enumerate(points)]
    steps.append(Step('land', item=len(points)))
    return Mission(tuple(steps), None, 0.0, (), source)


def fail(where: str, what: str) -> InputError:
    return InputError(f'{where}: {what}')


def json_number(value: Any) -> float:
    """Return a JSON value as float; null and non-numbers as NaN."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return math.nan
    return float(value)
