"""A loiter's orbit as the straight legs a plan's steps fly (QGroundControl's item 18)."""

import math
from typing import List, Tuple

#: An orbit is flown as a polygon of this many legs a turn (0.16 % short of the circle),
#: and it may have at most this many legs.
ORBIT_LEGS_PER_TURN = 32
MAX_ORBIT_LEGS = 32_000

Point = Tuple[float, float, float]


def orbit_points(center: Point, at: Tuple[float, float], *, turns: float, radius_m: float
                 ) -> List[Point]:
    """
    Return the points flown for ``turns`` turns of radius |``radius_m``| round ``center``.

    The orbit is entered at the circle's point nearest ``at`` (east, north: where the
    vehicle is; due east of the center when it is there) and flown at the center's height,
    :data:`ORBIT_LEGS_PER_TURN` legs a turn; the vehicle flies on from where the turns
    end. A radius of 0 is the center alone. The sign of the radius (the direction) does
    not change the energy.

    :raises ValueError: for turns or a radius that are not numbers, negative turns, or more
        than :data:`MAX_ORBIT_LEGS` legs.
    """
    radius = abs(radius_m)
    if not (math.isfinite(turns) and turns >= 0.0 and math.isfinite(radius)):
        raise ValueError(f'loiter turns {turns!r} of radius {radius_m!r} m')
    legs = int(math.ceil(turns * ORBIT_LEGS_PER_TURN))
    if legs > MAX_ORBIT_LEGS:
        raise ValueError(f'{turns:g} loiter turns: more than '
                         f'{MAX_ORBIT_LEGS // ORBIT_LEGS_PER_TURN} turns')
    x, y, up = center
    if radius == 0.0:
        return [center]
    start = math.atan2(at[1] - y, at[0] - x) if (at[0], at[1]) != (x, y) else 0.0
    sweep = 2.0 * math.pi * turns / max(legs, 1)
    return [(x + radius * math.cos(start + k * sweep), y + radius * math.sin(start + k * sweep),
             up) for k in range(legs + 1)]
