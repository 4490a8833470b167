"""
The generic model (B5) compiled for one configuration, fast on single samples.

The node and the replay evaluate one velocity at a time; numpy costs tens of microseconds
per call on scalars, so :class:`PowerModel` precomputes the combined coefficients C1..C9
of (Q), (R), (S) once and evaluates (B5) with :mod:`math` in about a microsecond. Its
array path is the same formula with numpy; the tests hold both to :func:`.gong.total_power`.

In the combined coefficients (B5) reads

    P = C1 + C3 + C2 h^2 + C3 ((sqrt(1 + h^4 / C4^2) - h^2 / C4)^(1/2) - 1) + C5 h^3
        + C7 a + s C8 a^3 + (C7 + s C8 a^2) sqrt((1 + s 4 C8 / C9) a^2 + 4 C7 / C9) - J

with h the horizontal speed, a = |V_perp|, s = sgn(V_perp), and J = C7 sqrt(4 C7 / C9)
subtracted for every V_perp != 0 in the ``continuous`` and ``momentum`` variants, never
in ``paper``; ``momentum`` also gives C7 a the sign s in descent (momentum theory's); at
V_perp = 0 the vertical part is 0 in both (A3). C1 + C3 is P_mh (= C6 for physical
coefficients). Fitted coefficients may differ per regime: C1..C5 come from the forward
fit (Q), C7..C9 from the ascent fit (R) for climbs and the descent fit (S) for descents.
"""

import math
from typing import Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .coefficients import Coefficients
from .gong import check_variant

FloatArray = NDArray[np.float64]


class PowerModel:
    """Predicted power of generic 3-D flight (B5) for fixed coefficients and variant."""

    def __init__(self, coefficients: Coefficients, *, variant: str,
                 descent: Optional[Coefficients] = None) -> None:
        """
        Precompute the constants of (B5).

        :param coefficients: C1..C5 for horizontal flight and C7..C9 for climbs.
        :param variant: ``paper``, ``continuous`` or ``momentum``, as for
            :func:`.gong.total_power`.
        :param descent: C7..C9 for descents, when they differ (fitted per regime).
        """
        check_variant(variant)
        c = coefficients
        d = descent if descent is not None else coefficients
        self.coefficients = c
        self.variant = variant
        self._hover = c.c1 + c.c3
        self._c2, self._c3, self._c4, self._c5 = c.c2, c.c3, c.c4, c.c5
        self._inv_c4 = 1.0 / c.c4
        self._inv_c4_squared = self._inv_c4 * self._inv_c4
        less_jump = variant != 'paper'  # continuous and momentum
        # (C7, C8, 4 C8 / C9, 4 C7 / C9, jump, the sign of C7 a) for climbs (+1) and
        # descents (-1): momentum theory's descent gives the weight's work back.
        self._up = (c.c7, c.c8, 4.0 * c.c8 / c.c9, 4.0 * c.c7 / c.c9,
                    c.vertical_jump_w() if less_jump else 0.0, 1.0)
        self._down = (d.c7, d.c8, 4.0 * d.c8 / d.c9, 4.0 * d.c7 / d.c9,
                      d.vertical_jump_w() if less_jump else 0.0,
                      -1.0 if variant == 'momentum' else 1.0)
        self.max_valid_descent_speed_mps = (math.sqrt(d.c7 / d.c8) if d.c8 > 0.0
                                            else math.inf)

    @property
    def c5(self) -> float:
        """C5 of (Q), the parasite power's coefficient (W s^3 / m^3)."""
        return self._c5

    @property
    def hover_power_w(self) -> float:
        """Hover power P_mh (F), C1 + C3."""
        return self._hover

    def power(self, horizontal_speed_mps: float, vertical_speed_mps: float
              ) -> Tuple[float, bool]:
        """
        Evaluate (B5) for one sample.

        A descent beyond :attr:`max_valid_descent_speed_mps`, where (L) gives no positive
        thrust, is evaluated at that bound instead.

        :returns: the power in W, and whether the sample was inside the model's domain.
        """
        h = abs(horizontal_speed_mps)
        h2 = h * h
        power = (self._hover + self._c2 * h2
                 + self._c3 * (math.sqrt(math.sqrt(1.0 + h2 * h2 * self._inv_c4_squared)
                                         - h2 * self._inv_c4) - 1.0)
                 + self._c5 * h2 * h)
        v = vertical_speed_mps
        if v == 0.0:
            return power, True
        inside = True
        a = abs(v)
        if v > 0.0:
            sign = 1.0
            c7, c8, area_ratio, induced, jump, weight = self._up
        else:
            sign = -1.0
            c7, c8, area_ratio, induced, jump, weight = self._down
            if a >= self.max_valid_descent_speed_mps:
                a = self.max_valid_descent_speed_mps
                inside = False
        a2 = a * a
        radicand = max((1.0 + sign * area_ratio) * a2 + induced, 0.0)
        power += (weight * c7 * a + sign * c8 * a2 * a
                  + (c7 + sign * c8 * a2) * math.sqrt(radicand) - jump)
        return power, inside

    def parts(self, horizontal_speed_mps: float, vertical_speed_mps: float
              ) -> Tuple[float, float, float]:
        """
        Split (B5) at one sample into the rotor, parasite and vertical powers.

        The rotor power is C1 + C2 h^2 + C3 (...)^(1/2) of (Q), the parasite power C5 h^3,
        and the vertical power what (B5) adds to level flight at the vertical speed (0 at
        0); the three sum to :meth:`power` at the sample's speeds taken apart.
        """
        level = self.power(horizontal_speed_mps, 0.0)[0]
        h = abs(horizontal_speed_mps)
        parasite = self._c5 * h * h * h
        vertical = (self.power(0.0, vertical_speed_mps)[0] - self._hover
                    if vertical_speed_mps != 0.0 else 0.0)
        return level - parasite, parasite, vertical

    def power_array(self, horizontal_speed_mps: ArrayLike, vertical_speed_mps: ArrayLike
                    ) -> Tuple[FloatArray, NDArray[np.bool_]]:
        """
        Evaluate (B5) on arrays: the same floats as :meth:`power`, sample by sample.

        The vertical terms are evaluated only where the vertical speed is not 0 (level
        flight, most of a survey's samples, adds nothing to them).
        """
        h = np.abs(np.asarray(horizontal_speed_mps, dtype=np.float64))
        v = np.asarray(vertical_speed_mps, dtype=np.float64)
        h2 = h * h
        # The same operations as :meth:`power`'s, in the same order: the same floats.
        power = (self._hover + self._c2 * h2
                 + self._c3 * (np.sqrt(np.sqrt(1.0 + h2 * h2 * self._inv_c4_squared)
                                       - h2 * self._inv_c4) - 1.0)
                 + self._c5 * h2 * h)
        shape = np.broadcast(h, v).shape
        moving = v != 0.0
        if not moving.any():
            return np.broadcast_to(power, shape).copy(), np.ones(shape, dtype=bool)
        if not moving.all():
            power = np.broadcast_to(power, shape).copy()
            v = np.broadcast_to(v, shape)
            vertical, inside = self._vertical_array(v[moving])
            power[moving] += vertical
            valid = np.ones(shape, dtype=bool)
            valid[moving] = inside
            return power, valid
        vertical, inside = self._vertical_array(v)
        return np.broadcast_to(power + vertical, shape).copy(), np.broadcast_to(
            inside, shape).copy()

    def _vertical_array(self, v: FloatArray) -> Tuple[FloatArray, NDArray[np.bool_]]:
        """Return what (R)/(S) add to level flight at vertical speeds that are not 0."""
        sign = np.sign(v)
        a = np.abs(v)
        inside = (sign >= 0.0) | (a < self.max_valid_descent_speed_mps)
        a = np.where(inside, a, self.max_valid_descent_speed_mps)
        a2 = a * a
        up = sign > 0.0
        c7, c8, area_ratio, induced, jump, weight = [np.where(up, u, d)
                                                     for u, d in zip(self._up, self._down)]
        radicand = np.maximum((1.0 + sign * area_ratio) * a2 + induced, 0.0)
        vertical = (weight * c7 * a + sign * c8 * a2 * a
                    + (c7 + sign * c8 * a2) * np.sqrt(radicand) - jump)
        return np.asarray(vertical, dtype=np.float64), inside
