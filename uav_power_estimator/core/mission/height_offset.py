"""
The pose's height read in the plan's frame: how far the pose has drifted from the plan.

A vehicle flies its plan's heights by its own altitude estimate, and lands by it; the
pose's height (GPS and barometric altitude) drifts from it by metres over a flight
(docs/evaluation.md, "The landing: what the flights say"). On the level legs of a plan,
flown level, the pose's height less the leg's says how far: its mean over that flight,
once it rests on :data:`MIN_LEVEL_S` of it, is the offset that the plan's frame takes off
the pose's height (:class:`HeightOffset` in flight, :func:`level_offset_m` over a
recorded flight, the same rule). With ``mission.plan_frame_height`` on, the energy left and
the return read their heights so, and ``uav-power fit`` times each final descent from its
height in that frame.
"""

import math
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from .settings import MissionSettings
from .simulate import Segment, simulate
from .steps import Mission
from .touchdown import touchdown_span
from ..dataset import AlignedFlight

#: Level flight: slower than this vertically, m/s ...
LEVEL_VERTICAL_MPS = 0.3
#: ... and faster than this horizontally, m/s.
LEVEL_HORIZONTAL_MPS = 2.0
#: The offset is taken once this much level flight is behind it, s.
MIN_LEVEL_S = 10.0
#: A sample further than this from every level leg's height is no level leg's, m.
MAX_OFFSET_M = 15.0


def level_height_m(segment: Segment) -> float:
    """Return the height above home of a level motion of a plan, NaN for any other."""
    return segment.start[2] if segment.length_m > 0.0 and segment.direction[2] == 0.0 \
        else math.nan


def is_level(vertical_mps: float, horizontal_mps: float) -> bool:
    """Return whether a vehicle at these speeds flies level (see the constants)."""
    return abs(vertical_mps) < LEVEL_VERTICAL_MPS and horizontal_mps > LEVEL_HORIZONTAL_MPS


class HeightOffset:
    """The mean of the pose's height less the level leg's, over the level flight so far."""

    def __init__(self) -> None:
        """Start with no level flight seen."""
        self._sum = 0.0
        self._count = 0
        self._first_s = math.nan
        self._last_s = math.nan

    def update(self, stamp_s: float, up_m: float, leg_height_m: float,
               vertical_mps: float, horizontal_mps: float) -> None:
        """
        Take one sample: the pose's height, the height of the plan's leg being flown.

        :param leg_height_m: the leg's height above home, NaN when the leg is not level.
        """
        difference = up_m - leg_height_m
        if not (math.isfinite(stamp_s) and math.isfinite(difference)
                and abs(difference) <= MAX_OFFSET_M and is_level(vertical_mps, horizontal_mps)):
            return
        if not math.isfinite(self._first_s):
            self._first_s = stamp_s
        self._last_s = stamp_s
        self._sum += difference
        self._count += 1

    @property
    def offset_m(self) -> float:
        """Return the pose's height less the plan's, m: 0 before :data:`MIN_LEVEL_S`."""
        if not self._count or self._last_s - self._first_s < MIN_LEVEL_S:
            return 0.0
        return self._sum / self._count


def level_offset_m(stamp_s: NDArray[np.float64], height_m: NDArray[np.float64],
                   vertical_mps: NDArray[np.float64], horizontal_mps: NDArray[np.float64],
                   level_heights_m: Sequence[float]) -> float:
    """
    Return a recorded flight's offset over the samples given, :class:`HeightOffset`'s rule.

    Each level sample is set against the plan's level leg nearest it in height (the plan's
    legs without a tracker; one height in most plans).

    :param level_heights_m: the heights above home of the plan's level legs.
    """
    legs = np.asarray([h for h in level_heights_m if math.isfinite(h)], dtype=np.float64)
    if not legs.size:
        return 0.0
    offset = HeightOffset()
    for t, z, v, h in zip(stamp_s, height_m, vertical_mps, horizontal_mps):
        if math.isfinite(z):
            offset.update(float(t), float(z), float(legs[np.argmin(np.abs(legs - z))]),
                          float(v), float(h))
    return offset.offset_m


def flight_offset_m(samples: AlignedFlight, mission: Mission) -> float:
    """
    Return a recorded flight's offset from its plan, over its take-off-to-touchdown span.

    The plan's level legs are its simulated level motions (their heights do not depend
    on how fast they are flown).
    """
    span = samples.select(touchdown_span(samples))
    heights = [level_height_m(s) for s in simulate(mission, MissionSettings()).segments]
    return level_offset_m(span.stamp_s, span.height_m, span.vertical_speed_mps,
                          span.horizontal_speed_mps, heights)
