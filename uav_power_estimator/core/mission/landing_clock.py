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

from .settings import MissionSettings

#: A descent slows from the fast phase after at least this long that fast, s.
FAST_RUN_S = 3.0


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
