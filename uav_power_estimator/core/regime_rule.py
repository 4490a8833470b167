"""
The regime rule: the speed thresholds that tell hover, forward flight, climb and descent.

A ground-level module: the fits (:func:`.dataset.classify`, a whole flight at once), the
learner (:func:`regime_of`, one velocity at a time) and the fleet report share it.
"""

from dataclasses import dataclass

#: The regimes a sample can be in; 'mixed' is between them.
REGIME_NAMES = ('hover', 'forward', 'ascent', 'descent', 'mixed')
#: A flight's bias in one regime is told only from at least this many samples.
MIN_REGIME_SAMPLES = 20


@dataclass(frozen=True)
class Thresholds:
    """
    Speed thresholds of the regime classification, m/s.

    :ivar hover_speed_mps: below this horizontal speed and below ``level_speed_mps`` of
        vertical speed, a sample is hover.
    :ivar level_speed_mps: vertical speeds within +-this count as level flight.
    :ivar vertical_only_speed_mps: ascent and descent allow at most this horizontal speed.
    """

    hover_speed_mps: float = 0.5
    level_speed_mps: float = 0.3
    vertical_only_speed_mps: float = 1.0


def regime_of(horizontal_mps: float, vertical_mps: float,
              thresholds: Thresholds = Thresholds()) -> str:
    """Return the regime of one sample (:func:`classify`'s rule, for one velocity at once)."""
    t, h, v = thresholds, horizontal_mps, vertical_mps
    if abs(v) < t.level_speed_mps:
        if h < t.hover_speed_mps:
            return 'hover'
        if h >= t.hover_speed_mps:
            return 'forward'
    elif h < t.vertical_only_speed_mps:
        if v >= t.level_speed_mps:
            return 'ascent'
        if v <= -t.level_speed_mps:
            return 'descent'
    return 'mixed'  # between the regimes, or not a number
