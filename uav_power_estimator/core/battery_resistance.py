"""
A battery pack's internal resistance from its voltage and current in flight.

Under load a pack's terminal voltage is its open-circuit voltage less the current times
its internal resistance, V = E - R I. Over a few seconds the charge drawn, and so E,
barely moves, while the current swings with every manoeuvre. So within each window of
:data:`WINDOW_S` the voltage's deviations from the window's mean follow the current's,
with slope -R: a least squares with one intercept per window, and one rate of fall of E
in time for the flight, which take out E as the pack empties. An aging or damaged pack
has a higher R, and so has a cold one: it sags more under the same load. The power at
its terminals, which the models predict, barely changes.
"""

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: The window within which the open-circuit voltage counts as constant, s.
WINDOW_S = 10.0
#: A window counts with at least this many samples.
MIN_WINDOW_SAMPLES = 5
#: A resistance is told only when its standard error is at most this fraction of it: a
#: current that hardly varies, or a voltage that does not follow it, tells nothing.
MAX_RELATIVE_ERROR = 0.2


def internal_resistance_ohm(stamp_s: FloatArray, voltage_v: FloatArray,
                            current_a: FloatArray, *, window_s: float = WINDOW_S) -> float:
    """
    Return the pack's internal resistance over a flight's samples, ohm, or NaN.

    :param stamp_s: the samples' times, in order.
    :param voltage_v: the terminal voltage.
    :param current_a: the discharge current (positive when discharging).
    :returns: NaN when too few windows hold samples, or when the estimate is not positive
        or its standard error more than :data:`MAX_RELATIVE_ERROR` of it.
    """
    t = np.asarray(stamp_s, dtype=np.float64)
    v = np.asarray(voltage_v, dtype=np.float64)
    i = np.asarray(current_a, dtype=np.float64)
    keep = np.isfinite(t) & np.isfinite(v) & np.isfinite(i)
    t, v, i = t[keep], v[keep], i[keep]
    if t.size < MIN_WINDOW_SAMPLES:
        return math.nan
    window = np.floor((t - t[0]) / window_s).astype(np.int64)
    _, which, counts = np.unique(window, return_inverse=True, return_counts=True)
    used = counts[which] >= MIN_WINDOW_SAMPLES
    if not np.any(used):
        return math.nan
    which, t, v, i = which[used], t[used], v[used], i[used]
    size = int(which.max()) + 1
    count = np.maximum(np.bincount(which, minlength=size).astype(np.float64), 1.0)

    def deviation(x: FloatArray) -> FloatArray:
        return x - (np.bincount(which, x, size) / count)[which]

    di, dt, dv = deviation(i), deviation(t - t[0]), deviation(v)
    design = np.column_stack((di, dt))
    normal = design.T @ design
    freedom = di.size - np.count_nonzero(np.bincount(which, minlength=size)) - 2
    if freedom < 1 or not np.linalg.det(normal) > 0.0:
        return math.nan
    slope = np.linalg.solve(normal, design.T @ dv)
    resistance = -float(slope[0])
    residual = dv - design @ slope
    variance = float(residual @ residual) / freedom
    error = math.sqrt(variance * float(np.linalg.inv(normal)[0, 0]))
    if not (resistance > 0.0 and error <= MAX_RELATIVE_ERROR * resistance):
        return math.nan
    return resistance


__all__ = ['internal_resistance_ohm', 'MAX_RELATIVE_ERROR', 'MIN_WINDOW_SAMPLES', 'WINDOW_S']
