"""
The wind told by an airspeed's magnitude alone: the wind triangle over many headings.

An anemometer in the rotor wash gives a speed through the air whose direction cannot be
trusted (the CMU Matrice 100's ``wind_angle`` agrees with the flight under no convention,
docs/evaluation.md) but whose magnitude can. With v the ground velocity and w the wind
(the air mass's velocity), both horizontal,

    a^2 = |v - w|^2 + k^2 = |v|^2 - 2 v.w + c,    c = |w|^2 + k^2,

k the steady speed the sensor reads across the flight (the wash). So a^2 - |v|^2 is linear
in (w_x, w_y, c), and least squares over samples flown at several headings gives the wind
(the way a pitot's wind is found from GPS legs). At one heading the wind across the track
and c cannot be told apart: :attr:`AirspeedWind.sd_mps` says how well each component is
known, from the residuals' spread.
"""

from dataclasses import dataclass
import math
from typing import Tuple

import numpy as np
from numpy.typing import NDArray

#: Fewer samples than this give no wind.
MIN_SAMPLES = 30


@dataclass(frozen=True)
class AirspeedWind:
    """
    A steady wind solved from an airspeed's magnitude.

    :ivar x_mps: the wind along the velocity's first axis (east in ENU), m/s.
    :ivar y_mps: along its second axis (north in ENU), m/s.
    :ivar steady_mps2: c = |w|^2 + k^2, m^2/s^2.
    :ivar sd_mps: the standard deviations of the two components (NaN: not solved).
    :ivar r2: the share of the variance of a^2 - |v|^2 the fit explains.
    :ivar samples: the samples it rests on.
    """

    x_mps: float
    y_mps: float
    steady_mps2: float
    sd_mps: Tuple[float, float]
    r2: float
    samples: int

    @property
    def speed_mps(self) -> float:
        """Return the wind's speed."""
        return math.hypot(self.x_mps, self.y_mps)


#: What :func:`airspeed_wind` returns without enough samples or headings.
UNSOLVED = AirspeedWind(math.nan, math.nan, math.nan, (math.nan, math.nan), math.nan, 0)


def airspeed_wind(ground_x_mps: NDArray[np.float64], ground_y_mps: NDArray[np.float64],
                  airspeed_mps: NDArray[np.float64]) -> AirspeedWind:
    """
    Return the steady wind that best explains the airspeeds at the ground velocities.

    The caller chooses the samples (steady, level flight); non-finite ones are left out.

    :param ground_x_mps: the ground velocity's first component per sample.
    :param ground_y_mps: its second component.
    :param airspeed_mps: the measured speed through the air (its magnitude).
    :returns: the wind, or :data:`UNSOLVED` with fewer than :data:`MIN_SAMPLES` samples
        or headings too alike to tell it.
    """
    vx = np.asarray(ground_x_mps, dtype=np.float64)
    vy = np.asarray(ground_y_mps, dtype=np.float64)
    air = np.asarray(airspeed_mps, dtype=np.float64)
    keep = np.isfinite(vx) & np.isfinite(vy) & np.isfinite(air)
    vx, vy, air = vx[keep], vy[keep], air[keep]
    if vx.size < MIN_SAMPLES:
        return UNSOLVED
    design = np.column_stack([-2.0 * vx, -2.0 * vy, np.ones_like(vx)])
    target = air * air - vx * vx - vy * vy
    normal = design.T @ design
    if np.linalg.cond(normal) > 1e12:
        return UNSOLVED
    solution = np.linalg.solve(normal, design.T @ target)
    residual = target - design @ solution
    spread = float(np.var(target))
    variance = float(residual @ residual) / max(vx.size - 3, 1)
    covariance = np.linalg.inv(normal) * variance
    r2 = 1.0 - float(np.var(residual)) / spread if spread > 0.0 else math.nan
    return AirspeedWind(float(solution[0]), float(solution[1]), float(solution[2]),
                        (math.sqrt(covariance[0, 0]), math.sqrt(covariance[1, 1])), r2,
                        int(vx.size))


__all__ = ['AirspeedWind', 'MIN_SAMPLES', 'UNSOLVED', 'airspeed_wind']
