"""The legs of a plan's JSON document, each made as it is read."""

from collections.abc import Sequence
from typing import Any, Dict, Iterator, List, overload, Union

import numpy as np

from .energy import MissionEnergy


#: Legs made at once when iterated: a few thousand small dicts at a time.
_CHUNK = 4096


class LegRows(Sequence):  # type: ignore[type-arg]
    """
    The ``legs`` of a plan's JSON document, made one by one as they are read.

    Each leg is the mapping ``kind``, ``item``, ``distance_m``, ``duration_s``,
    ``energy_wh`` and ``cumulative_energy_wh`` (the expected energies: simulated x
    ``scale``) and ``battery_fraction`` (the cumulative energy over the full pack; None when
    the pack's energy is unknown). A plan of 100,000 legs would hold 100,000 mappings for
    the time it is written; this holds the mission's arrays alone (``test_plan_legs``
    holds it equal to a list made at once).
    """

    def __init__(self, energy: MissionEnergy, *, scale: float, full_j: float) -> None:
        """Take the legs of ``energy``, expected at ``scale`` x the simulated energy."""
        self._legs = energy.flight.legs
        self._distance = energy.leg_distance_m
        self._duration = energy.leg_duration_s
        self._energy = energy.leg_energy_j
        self._cumulative = np.cumsum(energy.leg_energy_j)  # sequential, as a running sum
        self._scale = scale
        self._full_j = full_j

    def __len__(self) -> int:
        """Return the number of legs."""
        return len(self._legs)

    @overload
    def __getitem__(self, index: int) -> Dict[str, Any]: ...

    @overload
    def __getitem__(self, index: slice) -> List[Dict[str, Any]]: ...

    def __getitem__(self, index: Union[int, slice]) -> Any:
        """Return a leg's mapping (a list of them for a slice)."""
        if isinstance(index, slice):
            return [self._row(i) for i in range(*index.indices(len(self)))]
        i = range(len(self))[index]  # negative indices, and IndexError beyond the end
        return self._row(i)

    def __iter__(self) -> Iterator[Dict[str, Any]]:
        """Yield the legs' mappings in order, made a chunk at a time."""
        for start in range(0, len(self), _CHUNK):
            stop = start + _CHUNK
            for leg, distance, duration, joules, total in zip(
                    self._legs[start:stop], self._distance[start:stop].tolist(),
                    self._duration[start:stop].tolist(), self._energy[start:stop].tolist(),
                    self._cumulative[start:stop].tolist()):
                yield self._mapping(leg.kind, leg.item, distance, duration, joules, total)

    def _row(self, i: int) -> Dict[str, Any]:
        leg = self._legs[i]
        return self._mapping(leg.kind, leg.item, float(self._distance[i]),
                             float(self._duration[i]), float(self._energy[i]),
                             float(self._cumulative[i]))

    def _mapping(self, kind: str, item: int, distance: float, duration: float,
                 joules: float, total: float) -> Dict[str, Any]:
        scale, full = self._scale, self._full_j
        return {'kind': kind, 'item': item, 'distance_m': distance, 'duration_s': duration,
                'energy_wh': joules * scale / 3600.0,
                'cumulative_energy_wh': total * scale / 3600.0,
                'battery_fraction': total * scale / full if full > 0.0 else None}
