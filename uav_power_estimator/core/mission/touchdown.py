"""
A recorded flight's span from take-off to touchdown, and the energy and time over it.

Every figure of a flight's plan, its final descent and its energy to come is measured
over this span: ``uav-power fit`` (the mission's kinematics and error models), ``plan
--flown`` and the evaluation scripts.
"""

import math

import numpy as np
from numpy.typing import NDArray

from .simulate import AIRBORNE_HEIGHT_M
from ..dataset import AlignedFlight
from ..integrals import cumulative_integral

FloatArray = NDArray[np.float64]

#: The ground's height is measured over this long beside the take-off and the touchdown, s.
GROUND_WINDOW_S = 2.0


def _ground_height(height: FloatArray, rows: NDArray[np.intp]) -> float:
    values = height[rows]
    values = values[np.isfinite(values)]
    return float(np.median(values)) if values.size else math.nan


def touchdown_span(samples: AlignedFlight) -> NDArray[np.bool_]:
    """
    Return the samples from take-off to touchdown.

    From the first sample more than :data:`.simulate.AIRBORNE_HEIGHT_M` above the
    take-off point to the last such sample. The height of the take-off point is taken
    where the vehicle stands: over the :data:`GROUND_WINDOW_S` before the climb starts (the
    first sample of 1 s climbing faster than 0.5 m/s), and again, for the end of the span,
    over the :data:`GROUND_WINDOW_S` after the last descent, and the span ends with that
    descent. GPS and barometric altitude drift by metres over a flight, and on the ground
    for minutes: the ground is measured beside the moment it is needed at, never over the
    minutes the recording runs on after the landing (a pose that drifted 9 m down in a
    landing and climbed back on the ground over the next minute read the ground metres
    above where the vehicle touched down, and the span ended 11 s early, while it was
    still descending at 1 m/s). Without a climb, the first sample is the take-off point.
    """
    z = np.nan_to_num(samples.height_m, nan=-np.inf)
    mask = np.zeros(len(samples), dtype=bool)
    if not len(samples):
        return mask
    t, v = samples.stamp_s, samples.vertical_speed_mps
    climbing = np.flatnonzero(v > 0.5)
    start_floor = end_floor = float(np.nan_to_num(samples.height_m[0], nan=0.0))
    first = 0
    for i in climbing:
        window = (t >= t[i]) & (t <= t[i] + 1.0)
        if np.all(v[window] > 0.5) and t[window][-1] - t[i] >= 0.5:
            before = np.flatnonzero((t >= t[i] - GROUND_WINDOW_S) & (t < t[i]))
            start_floor = _ground_height(samples.height_m, before) \
                if before.size else float(samples.height_m[i])
            first = int(before[0]) if before.size else int(i)
            break
    descending = np.flatnonzero(v < -0.2)
    last = len(samples)
    if descending.size and descending[-1] + 1 < len(samples):
        last = int(descending[-1]) + 1
        ground = _ground_height(samples.height_m, np.flatnonzero(
            (t >= t[last]) & (t <= t[last] + GROUND_WINDOW_S)))
        if math.isfinite(ground):
            end_floor = ground
    elif math.isfinite(start_floor):
        end_floor = start_floor
    high_start = np.flatnonzero(z[first:] > start_floor + AIRBORNE_HEIGHT_M)
    high_end = np.flatnonzero(z[:last] > end_floor + AIRBORNE_HEIGHT_M)
    if high_start.size and high_end.size and high_end[-1] >= first + high_start[0]:
        mask[first + high_start[0]:high_end[-1] + 1] = True
    return mask


def measured_energy_j(samples: AlignedFlight) -> float:
    """Return the measured energy from take-off to touchdown (trapezoid rule), J."""
    span = samples.select(touchdown_span(samples))
    if len(span) < 2:
        return math.nan
    return float(cumulative_integral(span.stamp_s, span.measured_power_w)[-1])


def touchdown_duration_s(samples: AlignedFlight) -> float:
    """Return the time from take-off to touchdown (:func:`touchdown_span`), s."""
    span = samples.select(touchdown_span(samples))
    return float(span.stamp_s[-1] - span.stamp_s[0]) if len(span) >= 2 else math.nan
