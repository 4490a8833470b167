"""
The flight regimes of the fits: their samples, their speed axis and their direction.

One home for the rules that the fits, the binned metrics, the figures and the benchmark
share: forward flight is binned on the horizontal speed (1 m/s bins), climbs and descents
on the magnitude of the vertical speed (0.5 m/s bins, as the paper's Table 2), and each
regime's samples include the hover samples, the zero of its speed axis.
"""

from typing import Dict, Tuple

import numpy as np
from numpy.typing import NDArray

from .dataset import AlignedFlight

FloatArray = NDArray[np.float64]

#: The regimes the paper fits one by one, eqs. (Q), (R), (S).
FIT_REGIMES = ('forward', 'ascent', 'descent')
#: Bin widths of the binned metrics, as in the paper: 1 m/s horizontal, 0.5 m/s vertical.
BIN_WIDTH = {'forward': 1.0, 'ascent': 0.5, 'descent': 0.5}
#: The unit (horizontal, vertical) direction of flight of each fitted regime.
UNIT_DIRECTION = {'forward': (1.0, 0.0), 'ascent': (0.0, 1.0), 'descent': (0.0, -1.0)}


def regime_mask(regimes: NDArray[np.str_], regime: str) -> NDArray[np.bool_]:
    """Return which classified samples a fitted regime's set holds: its own and hover."""
    return np.asarray((regimes == regime) | (regimes == 'hover'), dtype=np.bool_)


def regime_samples(samples: AlignedFlight, regimes: NDArray[np.str_]
                   ) -> Dict[str, AlignedFlight]:
    """
    Split classified samples into the sets each fit uses, hover included in each.

    :param samples: the airborne samples.
    :param regimes: each sample's regime name, from :func:`.dataset.classify`.
    :returns: ``forward``, ``ascent`` and ``descent`` (each with the hover samples), and
        ``generic`` (all samples).
    """
    parts = {name: samples.select(regime_mask(regimes, name)) for name in FIT_REGIMES}
    parts['generic'] = samples
    return parts


def speed_axis(regime: str, samples: AlignedFlight) -> FloatArray:
    """Return each sample's speed along a fitted regime's axis (m/s, never negative)."""
    if regime == 'forward':
        return np.asarray(samples.horizontal_speed_mps, dtype=np.float64)
    return np.abs(np.asarray(samples.vertical_speed_mps, dtype=np.float64))


def regime_velocity(regime: str, speed: FloatArray) -> Tuple[FloatArray, FloatArray]:
    """Return the (horizontal, vertical) velocity of flying ``speed`` along a regime's axis."""
    horizontal, vertical = UNIT_DIRECTION[regime]
    speed = np.asarray(speed, dtype=np.float64)
    return horizontal * speed, vertical * speed
