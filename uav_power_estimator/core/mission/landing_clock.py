"""
In flight, the final landing timed from the moment its descent slowed.

A multirotor lands at its descent speed down to a height of its own estimate, slows there
to its landing speed, and goes on down until it touches the ground. The pose's height
drifts by metres over a flight, so the height it gives to touchdown is off by as much;
the time the vehicle takes from the moment it slowed varies less (on the CMU Matrice 100
flights, by half as much: docs/missions.md, "The landing timed from its slowing").
:class:`LandingClock` watches the vertical speed. Once the descent has slowed from above
halfway between ``mission.descent_speed_mps`` and ``mission.land_speed_mps``, after
:data:`FAST_RUN_S` or more that fast (a burst in a slow descent from below the slow
height is no slowing), the landing left is ``mission.land_slow_time_s`` less the time
since (:meth:`LandingClock.seconds_left`), flown at the landing speed.
"""

import math
from typing import Sequence, Tuple

import numpy as np

from .settings import MissionSettings
from .simulate import AIRBORNE_HEIGHT_M

#: A descent slows from the fast phase after at least this long that fast, s.
FAST_RUN_S = 3.0
#: Fewer flights than this with a slowing leave the clock alone (weight 1).
MIN_WEIGHT_FLIGHTS = 3


def slowing_threshold_mps(fast_mps: float, slow_mps: float) -> float:
    """
    Return the descent speed a landing slows below: halfway between its two speeds, m/s.

    Infinite without a distinct slow phase (a descent no more than half again as fast as the
    landing): there is no moment to time from.
    """
    return 0.5 * (fast_mps + slow_mps) if fast_mps > 1.5 * slow_mps > 0.0 else math.inf


class LandingClock:
    """The time since the final descent slowed, and the landing's time it leaves."""

    def __init__(self, settings: MissionSettings) -> None:
        """Watch for a slowing descent with these settings' speeds and time."""
        self.settings = settings
        self._threshold = slowing_threshold_mps(settings.descent_speed_mps,
                                                settings.land_speed_mps)
        self._fast_s = self._run_s = math.nan
        self._slowed = False

    def update(self, stamp_s: float, vertical_mps: float) -> None:
        """
        Take the vertical ground speed (up positive) at ``stamp_s``.

        Faster down than the threshold, the clock waits at that moment; slower, but still
        descending at half the landing speed or more, it runs from there if the fast run
        lasted :data:`FAST_RUN_S`; a hover or a climb stops it.
        """
        down = -vertical_mps
        if not (math.isfinite(stamp_s) and math.isfinite(down)):
            return
        if down > self._threshold:
            if not math.isfinite(self._fast_s):
                self._run_s = stamp_s
            self._fast_s, self._slowed = stamp_s, False
        elif down >= 0.5 * self.settings.land_speed_mps and math.isfinite(self._fast_s):
            self._slowed = self._fast_s - self._run_s >= FAST_RUN_S
            if not self._slowed:  # a burst: no slowing from it
                self._fast_s = math.nan
        else:
            self._fast_s, self._slowed = math.nan, False

    def seconds_left(self, stamp_s: float) -> float:
        """
        Return the landing's time left at ``stamp_s``, s.

        NaN when the clock does not run (``mission.land_slow_time_s`` 0, no slowed descent
        seen, or one that stopped).
        """
        total = self.settings.land_slow_time_s
        if not (total > 0.0 and self._slowed and math.isfinite(stamp_s)):
            return math.nan
        return max(total - (stamp_s - self._fast_s), 0.0)


def clock_weight(slow_times_s: Sequence[float], slowed_heights_m: Sequence[float], *,
                 slow_time_s: float, land_speed_mps: float) -> Tuple[float, int]:
    """
    Return ``mission.land_clock_weight`` from flights' landings, and the flights behind it.

    Once a landing has slowed, the clock foretells its time left as ``slow_time_s``, the
    height as the height there over the landing speed, down to
    :data:`.simulate.AIRBORNE_HEIGHT_M`. Their errors against each flight's own time (its
    ``slow_times_s``, from its ``slowed_heights_m``, NaN where it did not slow) are not
    the same, and a blend of the two errs less than either: the weight on the clock is the
    one whose blend has the least mean square error over the flights (bias and spread),
    within 0 and 1. Without :data:`MIN_WEIGHT_FLIGHTS` flights, a time or a speed: 1.
    """
    own = np.asarray(slow_times_s, dtype=np.float64)
    height = np.asarray(slowed_heights_m, dtype=np.float64)
    ok = np.isfinite(own) & np.isfinite(height)
    count = int(np.count_nonzero(ok))
    if count < MIN_WEIGHT_FLIGHTS or not (slow_time_s > 0.0 and land_speed_mps > 0.0):
        return 1.0, count
    clock = slow_time_s - own[ok]
    pose = (height[ok] - AIRBORNE_HEIGHT_M) / land_speed_mps - own[ok]
    apart = float(np.sum((pose - clock) ** 2))
    weight = float(np.sum(pose * (pose - clock))) / apart if apart > 0.0 else 1.0
    return min(max(weight, 0.0), 1.0), count
