"""
The ground's elevation under a plan's terrain-relative waypoints.

QGroundControl's "above terrain" heights (frames 10 and 11, and its calculated-above-terrain
altitude mode) are heights over the ground at each waypoint. A :class:`Terrain` says the
ground's elevation above mean sea level at a point, or that it does not know; where it
does not, the ground is taken as flat at home's elevation and the plan's notes say so
(:data:`FLAT_TERRAIN_NOTE`). :data:`FLAT` knows nothing; a terrain file (an elevation
model) is a Terrain that knows, and goes to :func:`.qgc.parse_qgc_plan` as it is.
"""

from typing import Optional, Protocol


#: What a plan's notes say when a terrain-relative height is flown over flat terrain.
FLAT_TERRAIN_NOTE = ("terrain-relative heights are flown over flat terrain at home's "
                     'elevation (no terrain data here)')


class Terrain(Protocol):
    """The ground's elevation, where it is known."""

    def elevation_m(self, latitude_deg: float, longitude_deg: float) -> Optional[float]:
        """Return the ground's elevation above mean sea level at a point, m (None: unknown)."""


class FlatTerrain:
    """No terrain data: every elevation is unknown (flown flat at home's elevation)."""

    def elevation_m(self, latitude_deg: float, longitude_deg: float) -> Optional[float]:
        """Return None: unknown."""
        return None


#: The terrain when none is given.
FLAT: Terrain = FlatTerrain()
