"""A flown track to the turn points a planner would have placed (Ramer-Douglas-Peucker)."""

from typing import List

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def turn_points(east_m: FloatArray, north_m: FloatArray, *, tolerance_m: float
                ) -> List[int]:
    """
    Return the indices of the points that keep a track within ``tolerance_m`` of itself.

    The Ramer-Douglas-Peucker simplification: the first and last points stay; a point
    between stays when it lies more than ``tolerance_m`` from the chord of the points
    kept around it. Iterative, so a long track cannot exhaust the stack.
    """
    x = np.asarray(east_m, dtype=np.float64)
    y = np.asarray(north_m, dtype=np.float64)
    n = x.size
    if n <= 2:
        return list(range(n))
    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    while stack:
        first, last = stack.pop()
        if last - first < 2:
            continue
        dx, dy = x[last] - x[first], y[last] - y[first]
        norm = float(np.hypot(dx, dy))
        px, py = x[first + 1:last] - x[first], y[first + 1:last] - y[first]
        if norm > 0.0:
            distance = np.abs(px * dy - py * dx) / norm
        else:
            distance = np.hypot(px, py)
        k = int(np.argmax(distance))
        if distance[k] > tolerance_m:
            middle = first + 1 + k
            keep[middle] = True
            stack.append((first, middle))
            stack.append((middle, last))
    return [int(i) for i in np.flatnonzero(keep)]
