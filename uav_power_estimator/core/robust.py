"""Robust statistics: the median absolute deviation as a standard deviation, robust z."""

import math
from typing import Sequence, Union

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def robust_z(values: Union[Sequence[float], FloatArray], *, floor: float = 0.0
             ) -> FloatArray:
    """
    Return each value's distance from the median in robust standard deviations.

    :param floor: the least standard deviation used (a fleet of near-identical flights
        would otherwise call a tenth of a percent an anomaly).
    """
    x = np.asarray(values, dtype=np.float64)
    finite = x[np.isfinite(x)]
    if finite.size < 3:
        return np.full(x.shape, math.nan)
    median = float(np.median(finite))
    scale = max(robust_sd(finite), floor)
    if not scale > 0.0:
        return np.full(x.shape, math.nan)
    return (x - median) / scale


def robust_sd(values: Union[Sequence[float], FloatArray]) -> float:
    """Return 1.4826 times the median absolute deviation of the finite values (NaN if none)."""
    x = np.asarray(values, dtype=np.float64)
    finite = x[np.isfinite(x)]
    if finite.size == 0:
        return math.nan
    return 1.4826 * float(np.median(np.abs(finite - np.median(finite))))
