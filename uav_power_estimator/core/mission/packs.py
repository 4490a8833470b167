"""
A mission's flights from take-off to touchdown, and the packs it needs.

A plan that lands and takes off again (a delivery, a recharge stop) is several flights.
:func:`battery_plan` gives each flight's expected energy and bound and whether it fits one
pack (the first flight the pack at take-off, each later one a full pack, swapped at the
landing before it); where the pack runs out when the mission does not fit it (the leg and
the point, the bound's energy reached along the leg in proportion); and how many packs the
mission needs with a swap at each landing (every flight then starts on a full pack; none
when a flight needs more than one) or with swaps at home (the bound over a full pack's
usable energy, rounded up: a lower bound, since the flights home to swap are not costed).
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Optional, Tuple

from .energy import MissionEnergy

#: The leg kinds that end a flight (a touchdown). A return home is the leg home and then
#: a ``land`` leg: the touchdown is the landing's, not the return's.
TOUCHDOWNS = ('land',)


@dataclass(frozen=True)
class BatteryPlan:
    """
    The flights of a mission and the packs they need (energies in J).

    :ivar flights: per flight: first and last leg, expected energy, bound, fits.
    :ivar runs_out: where the pack at take-off reaches its usable energy (leg, item, point),
        or None when the mission fits it (or the battery is unknown).
    :ivar packs_at_landings: packs with a swap at each landing, or None when a flight needs
        more than one pack (or the battery is unknown).
    :ivar packs_at_home: at least this many packs with swaps at home (0 when unknown).
    """

    flights: List[Dict[str, Any]]
    runs_out: Optional[Dict[str, Any]]
    packs_at_landings: Optional[int]
    packs_at_home: int


def battery_plan(energy: MissionEnergy, *, usable_j: float, fresh_usable_j: float
                 ) -> BatteryPlan:
    """
    Return the flights and the packs of a simulated mission.

    :param usable_j: the usable energy of the pack at take-off (NaN when unknown).
    :param fresh_usable_j: that of a full pack, for the swaps.
    """
    simulated = energy.simulated_j
    expected_scale = energy.expected_j / simulated if simulated > 0.0 else 1.0
    upper_scale = energy.upper_j / simulated if simulated > 0.0 else 1.0
    legs = energy.flight.legs
    flights: List[Dict[str, Any]] = []
    first, joules = 0, 0.0
    for index, (leg, leg_j) in enumerate(zip(legs, energy.leg_energy_j)):
        joules += float(leg_j)
        if leg.kind in TOUCHDOWNS or index == len(legs) - 1:
            limit = usable_j if not flights else fresh_usable_j
            flights.append({'first_leg': first, 'last_leg': index,
                            'energy_j': joules * expected_scale,
                            'upper_j': joules * upper_scale,
                            'fits': bool(joules * upper_scale <= limit)})
            first, joules = index + 1, 0.0
    known = math.isfinite(usable_j) and math.isfinite(fresh_usable_j) and fresh_usable_j > 0
    runs_out = _runs_out(energy, usable_j, upper_scale) if math.isfinite(usable_j) else None
    at_landings = (len(flights) if known and all(f['upper_j'] <= fresh_usable_j
                                                 for f in flights)
                   and flights and flights[0]['fits'] else None)
    at_home = int(math.ceil(energy.upper_j / fresh_usable_j)) if known else 0
    return BatteryPlan(flights, runs_out, at_landings, at_home)


def _runs_out(energy: MissionEnergy, usable_j: float, upper_scale: float
              ) -> Optional[Dict[str, Any]]:
    """Return the leg, item and point where the bound reaches ``usable_j``, or None."""
    total = 0.0
    start: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    for index, (leg, leg_j) in enumerate(zip(energy.flight.legs, energy.leg_energy_j)):
        need = float(leg_j) * upper_scale
        if total + need > usable_j:
            share = (usable_j - total) / need if need > 0.0 else 0.0
            share = min(max(share, 0.0), 1.0)
            point = [a + (b - a) * share for a, b in zip(start, leg.end)]
            return {'leg': index, 'item': leg.item, 'point_enu_m': point,
                    'share_of_leg': share}
        total += need
        start = leg.end
    return None
