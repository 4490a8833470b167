"""
Time integrals of sampled series: trapezoids over irregular stamps, gaps left out.

A ground-level module: the fleet report, the evaluation, the learner and the mission code
all integrate power over time with these.
"""

import math
from typing import Optional, Tuple

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: Samples further apart than this are not one interval of flight, s.
MAX_GAP_S = 2.0


def counted_intervals(stamp_s: FloatArray) -> Tuple[FloatArray, NDArray[np.bool_]]:
    """Return the intervals between consecutive samples and which of them count."""
    dt = np.diff(stamp_s)
    return dt, (dt > 0.0) & (dt <= MAX_GAP_S)


def gap_integral(stamp_s: FloatArray, values: FloatArray,
                 mask: Optional[NDArray[np.bool_]] = None) -> float:
    """Return the trapezoid integral over the counted intervals (both ends in ``mask``)."""
    if stamp_s.size < 2:
        return 0.0
    dt, counted = counted_intervals(stamp_s)
    if mask is not None:
        counted = counted & mask[1:] & mask[:-1]
    middle = 0.5 * (values[1:] + values[:-1])
    return float(np.sum(np.where(counted, middle * dt, 0.0)))


def energy_bias(stamp_s: FloatArray, measured_w: FloatArray, predicted_w: FloatArray,
                mask: Optional[NDArray[np.bool_]] = None) -> float:
    """
    Return measured over predicted energy, less 1, over the samples in ``mask``.

    Both energies are trapezoid integrals over the intervals whose two ends are in the
    mask and no longer than :data:`MAX_GAP_S`, so that irregular sampling weighs each
    second alike. NaN without a predicted energy.
    """
    expected = gap_integral(stamp_s, predicted_w, mask)
    measured = gap_integral(stamp_s, measured_w, mask)
    return measured / expected - 1.0 if expected > 0.0 else math.nan


def cumulative_integral(stamp_s: NDArray[np.float64],
                        value: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the trapezoid integral of ``value`` from the first sample to each sample."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (value[1:] + value[:-1])
                                            * np.diff(stamp_s))])
