"""
What a wind changes in the energy of the mission left to fly.

The tracker's tables are in still air. In a wind, each segment's cruise draws the power
at its speed through the air, |peak x direction - wind|, instead of at its ground speed,
and a hold hovers in the moving air: so a segment's energy changes by

    (P(|v d - w|) - P(v d)) x its cruise time + (P(|w|) - P(0)) x its hold,

as the return home counts it (:meth:`.return_home.ReturnEstimator.energy_parts`: the wind
changes the cruise, not the ramps). With ``mission.air_speed_limit_mps`` set, a cruise
faster over the ground than that limit allows in the wind
(:func:`.straight_legs.ground_speed_limit`) is flown at the speed it allows, over the same
distance, so for longer: its term is then P(|v' d - w|) x t v / v' - P(v d) x t. The final
landing is left in still air, as the return's landing is. The changes are priced on
arrays for a wind and kept as suffix sums until the wind moves by more than
:data:`WIND_STEP_MPS`.
"""

import dataclasses
import math
from typing import Optional, Sequence

import numpy as np
from numpy.typing import NDArray

from .energy import _power_at, Physics, Wind
from .simulate import Segment
from .straight_legs import ground_speed_limit

#: The wind the suffix sums were priced for is kept until the wind moves this far, m/s.
WIND_STEP_MPS = 0.1


class WindAhead:
    """The energy a wind adds to (or takes from) the rest of a mission, by segment."""

    def __init__(self, segments: Sequence[Segment], landing: Sequence[bool],
                 physics: Physics, *, air_speed_limit_mps: float = 0.0) -> None:
        """
        Tabulate each segment's cruise and hold (``landing``: the final landing's).

        :param air_speed_limit_mps: ``mission.air_speed_limit_mps`` (0 = none).
        """
        self._air_limit = air_speed_limit_mps
        still = dataclasses.replace(physics, wind=Wind())
        self._physics = still
        fields = np.array([(*s.direction, s.peak if s.t_cruise > 0.0 else 0.0, s.t_cruise,
                            s.hold_s) for s in segments], dtype=np.float64).reshape(-1, 6)
        keep = ~np.asarray(landing, dtype=bool)
        self._d_e, self._d_n, self._d_u, self._peak, self._cruise_s, self._hold_s = (
            column * keep for column in fields.T)
        self._still_w = _power_at(self._peak, 0.0, self._d_e, self._d_n, self._d_u, still)
        self._hover_w = float(_power_at(np.zeros(1), 0.0, 0.0, 0.0, 0.0, still)[0])
        self._wind: Optional[Wind] = None
        self._delta: NDArray[np.float64] = np.zeros(len(segments))
        self._after: NDArray[np.float64] = np.zeros(len(segments) + 1)

    def _price(self, wind: Wind) -> None:
        windy = dataclasses.replace(self._physics, wind=wind)  # _power_at flies through it
        # The share of its speed a cruise keeps within the air speed limit in this wind.
        scale = np.ones_like(self._peak)
        if self._air_limit > 0.0:
            horizontal = self._peak * np.hypot(self._d_e, self._d_n)
            cap = ground_speed_limit(self._d_e, self._d_n, self._air_limit, wind.vector())
            with np.errstate(divide='ignore', invalid='ignore'):
                scale = np.where(horizontal > cap, cap / horizontal, 1.0)
        cruise = _power_at(self._peak * scale, 0.0, self._d_e, self._d_n, self._d_u, windy)
        hold = float(_power_at(np.zeros(1), 0.0, 0.0, 0.0, 0.0, windy)[0])
        self._delta = ((cruise / scale - self._still_w) * self._cruise_s
                       + (hold - self._hover_w) * self._hold_s)
        self._after = np.concatenate([np.cumsum(self._delta[::-1])[::-1], [0.0]])
        self._wind = wind

    def extra_j(self, index: int, fraction_left: float, wind: Wind) -> float:
        """
        Return what the wind adds to the energy from segment ``index`` on, J.

        :param fraction_left: the share of the current segment still to fly (0 to 1).
        """
        old = self._wind
        if old is None or math.hypot(wind.east_mps - old.east_mps,
                                     wind.north_mps - old.north_mps) > WIND_STEP_MPS:
            self._price(wind)
        if not 0 <= index < len(self._delta):
            return 0.0
        return float(self._after[index + 1] + self._delta[index] * fraction_left)


__all__ = ['WIND_STEP_MPS', 'WindAhead']
