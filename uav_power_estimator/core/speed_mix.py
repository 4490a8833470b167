"""
The speeds a flight has flown lately, for the endurance's power estimate.

The time remaining divides the usable energy by a power. The power of level flight at the
latest horizontal speed swings with every turn and stop, while what the battery gives next
is the mean over the speeds to come. So the estimate takes the model's level power
averaged over the horizontal speeds of the last ``estimator.endurance_speed_time_constant_s``
or so: each speed's share decays exponentially with its age. The speeds are kept in bins of
:data:`BIN_MPS`, so the mean costs one vectorised evaluation of the model, and the current
model (the learned one, as it learns) weighs them.
"""

import math
from typing import Callable

import numpy as np
from numpy.typing import NDArray

#: The width of a speed bin, m/s.
BIN_MPS = 0.5

LevelPower = Callable[[NDArray[np.float64]], NDArray[np.float64]]


class SpeedMix:
    """
    Exponentially weighted shares of the horizontal speeds flown.

    :ivar time_constant_s: how fast a speed's share decays, s (positive; the estimator
        keeps no mix for the latest speed alone).
    :ivar top_mps: the fastest speed kept apart.
    """

    def __init__(self, time_constant_s: float, top_mps: float) -> None:
        """
        Start empty.

        :param time_constant_s: the decay's time constant, s (positive).
        :param top_mps: the fastest speed kept apart; faster speeds share the last bin.
        """
        self.time_constant_s, self.top_mps = time_constant_s, top_mps
        count = int(math.ceil(max(top_mps, BIN_MPS) / BIN_MPS)) + 1
        self.speeds_mps = np.arange(count, dtype=np.float64) * BIN_MPS
        self._weights = np.zeros(count)
        self._stamp_s = math.nan

    def add(self, stamp_s: float, speed_mps: float) -> None:
        """Count one accepted velocity sample's horizontal speed at its stamp."""
        index = min(int(speed_mps / BIN_MPS + 0.5), self._weights.size - 1)
        if not math.isfinite(self._stamp_s):
            self._weights[:] = 0.0
            self._weights[index] = 1.0
        else:
            keep = math.exp(-max(stamp_s - self._stamp_s, 0.0) / self.time_constant_s)
            self._weights *= keep
            self._weights[index] += 1.0 - keep
        self._stamp_s = stamp_s

    def mean_of(self, values: NDArray[np.float64]) -> float:
        """Return the mean of values given at every bin, by the shares (NaN before any)."""
        used = self._weights > 0.0
        total = float(self._weights[used].sum())
        if total <= 0.0:
            return math.nan
        return float(np.dot(self._weights[used], values[used]) / total)

    def mean_power(self, level_power: LevelPower) -> float:
        """Return the level power averaged over the speeds' shares (NaN before any)."""
        used = self._weights > 0.0
        total = float(self._weights[used].sum())
        if total <= 0.0:
            return math.nan
        return float(np.dot(self._weights[used], level_power(self.speeds_mps[used])) / total)
