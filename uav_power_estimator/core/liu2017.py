"""
The baseline of Liu, Sengupta and Kurzhanskiy (ICUAS 2017) that the paper compares with.

"A power consumption model for multi-rotor small unmanned aircraft systems":

* thrust T = sqrt((W - c5 (V cos a)^2)^2 + (c4 V^2)^2),
  with the angle of attack tan a = c4 V^2 / (W - c5 (V cos a)^2), solved by iteration;
* induced power k1 T (v_vert / 2 + sqrt((v_vert / 2)^2 + T / k2^2));
* profile power c2 T^1.5 + c3 (V cos a)^2 T^0.5;
* parasite power c4 V^3.

V is the horizontal airspeed and v_vert the signed vertical speed (up > 0). The default
coefficients are those Liu et al. identified for a 3DR Solo.
"""

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .parameters import default_of

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Liu2017Coefficients:
    """Coefficients of the Liu 2017 model (defaults: the paper's 3DR Solo values)."""

    k1: float = default_of('liu2017.k1')
    k2: float = default_of('liu2017.k2')
    c2: float = default_of('liu2017.c2')
    c3: float = default_of('liu2017.c3')
    c4: float = default_of('liu2017.c4')
    c5: float = default_of('liu2017.c5')


def angle_of_attack(coefficients: Liu2017Coefficients, weight_n: ArrayLike,
                    horizontal_speed_mps: ArrayLike, *, iterations: int = 60,
                    tolerance: float = 1e-12,
                    initial_angle_rad: Optional[ArrayLike] = None) -> FloatArray:
    """
    Solve tan a = c4 V^2 / (W - c5 (V cos a)^2) for a by fixed-point iteration, in rad.

    :param initial_angle_rad: where to start (same shape as the result), for example the
        solution for nearby coefficients; by default atan2(c4 V^2, W). A fit evaluating
        many nearby coefficient sets converges in a few iterations instead of a dozen.
    """
    c = coefficients
    v2 = np.asarray(horizontal_speed_mps, dtype=np.float64) ** 2
    w = np.asarray(weight_n, dtype=np.float64)
    alpha = np.arctan2(c.c4 * v2, w)
    if initial_angle_rad is not None:
        start = np.asarray(initial_angle_rad, dtype=np.float64)
        if start.shape == alpha.shape:
            alpha = start
    for _ in range(iterations):
        updated = np.arctan2(c.c4 * v2, w - c.c5 * v2 * np.cos(alpha) ** 2)
        done = np.max(np.abs(updated - alpha), initial=0.0) < tolerance
        alpha = updated
        if done:
            break
    return alpha


def liu2017_power(coefficients: Liu2017Coefficients, weight_n: ArrayLike,
                  horizontal_speed_mps: ArrayLike, vertical_speed_mps: ArrayLike
                  ) -> FloatArray:
    """Total power of the Liu 2017 model: induced + profile + parasite, in W."""
    return liu2017_power_and_angle(coefficients, weight_n, horizontal_speed_mps,
                                   vertical_speed_mps)[0]


def liu2017_power_and_angle(coefficients: Liu2017Coefficients, weight_n: ArrayLike,
                            horizontal_speed_mps: ArrayLike, vertical_speed_mps: ArrayLike,
                            *, initial_angle_rad: Optional[ArrayLike] = None
                            ) -> Tuple[FloatArray, FloatArray]:
    """
    Return the Liu 2017 power and the angle of attack it used.

    :param initial_angle_rad: the start of the angle iteration (see
        :func:`angle_of_attack`).
    """
    c = coefficients
    v = np.abs(np.asarray(horizontal_speed_mps, dtype=np.float64))
    v_vert = np.asarray(vertical_speed_mps, dtype=np.float64)
    alpha = angle_of_attack(c, weight_n, v, initial_angle_rad=initial_angle_rad)
    v_cos = v * np.cos(alpha)
    thrust = np.sqrt((np.asarray(weight_n, dtype=np.float64) - c.c5 * v_cos ** 2) ** 2
                     + (c.c4 * v ** 2) ** 2)
    induced = c.k1 * thrust * (v_vert / 2.0 + np.sqrt((v_vert / 2.0) ** 2
                                                      + thrust / c.k2 ** 2))
    profile = c.c2 * thrust ** 1.5 + c.c3 * v_cos ** 2 * np.sqrt(thrust)
    parasite = c.c4 * v ** 3
    return induced + profile + parasite, alpha
