"""
The speeds a flight has flown lately, for the endurance's power estimate.

The time remaining divides the usable energy by a power. The power of level flight at the
latest horizontal speed swings with every turn and stop, while what the battery gives next
is the mean over the speeds to come. So the estimate takes the model's level power
averaged over the horizontal speeds of the last ``estimator.endurance_speed_time_constant_s``
or so: each speed's share decays exponentially with its age. The speeds are kept in bins of
:data:`BIN_MPS`, and the current model (the learned one, as it learns) weighs them.
"""

import math
from typing import Callable, List, Tuple

import numpy as np
from numpy.typing import NDArray

#: The width of a speed bin, m/s.
BIN_MPS = 0.5
#: The exponent of the growth at which the bins are brought back to scale (exp(300) is
#: about 2e130, well inside a float).
_RESCALE_EXPONENT = 300.0

LevelPower = Callable[[NDArray[np.float64]], NDArray[np.float64]]


class SpeedMix:
    """
    Exponentially weighted shares of the horizontal speeds flown.

    A share decays by exp(-dt / tau) as time passes; the newest speed gains what the others
    lost. Rather than decaying every bin at every sample, the bins keep their shares times
    the growth G(t) = exp((t - t0) / tau) since a reference time t0: a sample adds
    G(t) - G(t_previous) to its bin, and the shares are the bins over their sum, so an add
    costs one exponential (the bins are brought back to scale every few hundred tau). The
    mix also keeps the weighted sums of three values given per bin (:meth:`set_columns`:
    the learned model's parts of level power), so their means cost a division, not a pass
    over the bins.

    :ivar time_constant_s: how fast a speed's share decays, s (positive; the estimator
        keeps no mix for the latest speed alone).
    :ivar top_mps: the fastest speed kept apart.
    :ivar speeds_mps: the speed of each bin.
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
        self._grown: List[float] = [0.0] * count
        self._last = count - 1
        self._per_bin = 1.0 / BIN_MPS
        self._rate = 1.0 / time_constant_s
        self._reference_s = math.nan
        self._growth = 1.0
        self._stamp_s = math.nan
        self.columns_owner: object = None
        self._rows: List[Tuple[float, float, float]] = [(0.0, 0.0, 0.0)] * count
        self._sums = [0.0, 0.0, 0.0, 0.0]  # the three columns' and the bins' (the total)

    def set_columns(self, owner: object, columns: NDArray[np.float64]) -> None:
        """
        Keep the weighted sums of three values given at every bin (columns: 3 x bins).

        :param owner: what the columns belong to (:attr:`columns_owner`), so that its
            user sets them again when it changes.
        """
        self.columns_owner = owner
        self._rows = [(float(a), float(b), float(c)) for a, b, c in columns.T]
        self._resum()

    def _resum(self) -> None:
        grown = self._grown
        self._sums = [sum(g * row[k] for g, row in zip(grown, self._rows)) for k in range(3)]
        self._sums.append(sum(grown))

    def means(self) -> Tuple[float, float, float]:
        """Return the means of the three columns by the shares (NaN before any speed)."""
        s0, s1, s2, total = self._sums
        if not total > 0.0:
            return math.nan, math.nan, math.nan
        return s0 / total, s1 / total, s2 / total

    def add(self, stamp_s: float, speed_mps: float) -> None:
        """Count one accepted velocity sample's horizontal speed at its stamp."""
        index = int(speed_mps * self._per_bin + 0.5)
        if index > self._last:
            index = self._last
        if stamp_s > self._stamp_s:
            exponent = (stamp_s - self._reference_s) * self._rate
            if exponent > _RESCALE_EXPONENT:
                self._rescale()
                exponent = (stamp_s - self._reference_s) * self._rate
            if exponent <= _RESCALE_EXPONENT:
                growth = math.exp(exponent)
                delta = growth - self._growth
                self._grown[index] += delta
                row, sums = self._rows[index], self._sums
                sums[0] += delta * row[0]
                sums[1] += delta * row[1]
                sums[2] += delta * row[2]
                sums[3] += delta
                self._growth = growth
                self._stamp_s = stamp_s
                return
        elif stamp_s == stamp_s and self._stamp_s == self._stamp_s:
            return  # no time has passed (or it went back): the shares stay
        # The first sample, or one so long after the last that the others' shares are 0.
        grown = self._grown
        for i in range(len(grown)):
            grown[i] = 0.0
        grown[index] = 1.0
        self._reference_s = self._stamp_s = stamp_s
        self._growth = 1.0
        self._sums = [*self._rows[index], 1.0]

    def _rescale(self) -> None:
        """Divide the bins by the growth so far and start it again from the last stamp."""
        scale = 1.0 / self._growth
        self._grown = [g * scale for g in self._grown]
        self._reference_s, self._growth = self._stamp_s, 1.0
        self._resum()

    def grown(self) -> NDArray[np.float64]:
        """Return each bin's share times a common positive scale (all 0 before any)."""
        return np.array(self._grown)

    def weights(self) -> NDArray[np.float64]:
        """Return each bin's share (all 0 before any speed)."""
        grown = self.grown()
        total = grown.sum()
        return grown / total if total > 0.0 else grown

    def mean_power(self, level_power: LevelPower) -> float:
        """Return the level power averaged over the speeds' shares (NaN before any)."""
        grown = self.grown()
        total = float(grown.sum())
        if total <= 0.0:
            return math.nan
        return float(np.dot(grown, level_power(self.speeds_mps)) / total)
