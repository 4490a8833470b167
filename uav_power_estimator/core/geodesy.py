"""
Geodetic positions to a local east-north-up frame at home, from a flight to a far survey.

The frame is an azimuthal equidistant projection at home (the projection PX4's local
frame uses, ``lib/geo``'s MapProjection): a point lies at its great-circle distance from
home, along its azimuth, so a leg that starts or ends at home keeps its length whatever it
is, and a leg elsewhere is stretched across its line of sight from home by (rho / R) /
sin(rho / R): 0.1 % at 500 km from home, 0.4 % at 1000 km. The arc is measured on the
sphere and scaled by WGS 84's radii of curvature at home's latitude (the meridian's north,
the prime vertical's east), so that near home, over a flight's few kilometres, the frame
is the local tangent plane of WGS 84 (within 0.25 m over 3 km). Up is the altitude above
home's (the Earth's curvature is not taken out of it). Every converter and reader of the package
uses this frame, so that a plan's waypoints and a flight's pose share it.
"""

import math
from typing import NamedTuple, Tuple, Union

import numpy as np
from numpy.typing import NDArray

#: WGS 84 semi-major axis, m, and first eccentricity squared.
WGS84_A_M = 6_378_137.0
WGS84_E2 = 6.69437999014e-3

FloatOrArray = Union[float, NDArray[np.float64]]


class Geodetic(NamedTuple):
    """
    A geodetic position.

    :ivar latitude_deg: WGS 84 latitude, degrees north.
    :ivar longitude_deg: WGS 84 longitude, degrees east.
    :ivar altitude_m: altitude above mean sea level, m.
    """

    latitude_deg: float
    longitude_deg: float
    altitude_m: float = 0.0


def _radii(latitude_deg: float) -> Tuple[float, float]:
    """Return the meridian and prime-vertical radii of curvature at a latitude, m."""
    s = math.sin(math.radians(latitude_deg))
    w = math.sqrt(1.0 - WGS84_E2 * s * s)
    return WGS84_A_M * (1.0 - WGS84_E2) / w ** 3, WGS84_A_M / w


def enu_from_geodetic(latitude_deg: FloatOrArray, longitude_deg: FloatOrArray,
                      altitude_m: FloatOrArray, home: Geodetic
                      ) -> Tuple[FloatOrArray, FloatOrArray, FloatOrArray]:
    """
    Return (east, north, up) in metres of geodetic positions, relative to ``home``.

    :param latitude_deg: latitudes, degrees.
    :param longitude_deg: longitudes, degrees.
    :param altitude_m: altitudes above mean sea level, m.
    :param home: the origin.
    """
    meridian, prime = _radii(home.latitude_deg)
    lat0 = math.radians(home.latitude_deg)
    lat = np.radians(np.asarray(latitude_deg, dtype=np.float64))
    d_lon = np.radians((np.asarray(longitude_deg, dtype=np.float64) - home.longitude_deg
                        + 180.0) % 360.0 - 180.0)
    # The great-circle arc from home (haversine, stable for short arcs) and its direction.
    h = np.sin((lat - lat0) / 2.0) ** 2 + math.cos(lat0) * np.cos(lat) * np.sin(d_lon / 2.0) ** 2
    arc = 2.0 * np.arcsin(np.sqrt(np.clip(h, 0.0, 1.0)))
    along_east = np.cos(lat) * np.sin(d_lon)
    along_north = math.cos(lat0) * np.sin(lat) - math.sin(lat0) * np.cos(lat) * np.cos(d_lon)
    norm = np.hypot(along_east, along_north)
    scale = np.divide(arc, norm, out=np.zeros_like(arc), where=norm > 0.0)
    east = along_east * scale * prime
    north = along_north * scale * meridian
    up = np.asarray(altitude_m, dtype=np.float64) - home.altitude_m
    if np.ndim(east) == 0:
        return float(east), float(north), float(up)
    return east, north, up


def geodetic_from_enu(east_m: float, north_m: float, up_m: float, home: Geodetic) -> Geodetic:
    """Return the geodetic position of a local (east, north, up) point: the inverse map."""
    meridian, prime = _radii(home.latitude_deg)
    lat0 = math.radians(home.latitude_deg)
    x, y = east_m / prime, north_m / meridian
    arc = math.hypot(x, y)
    if arc == 0.0:
        return Geodetic(home.latitude_deg, home.longitude_deg, home.altitude_m + up_m)
    sin_arc, cos_arc = math.sin(arc), math.cos(arc)
    latitude = math.asin(max(-1.0, min(1.0, math.sin(lat0) * cos_arc
                                       + math.cos(lat0) * sin_arc * y / arc)))
    d_lon = math.atan2(x / arc * sin_arc * math.cos(lat0),
                       cos_arc - math.sin(lat0) * math.sin(latitude))
    longitude = home.longitude_deg + math.degrees(d_lon)
    return Geodetic(math.degrees(latitude), (longitude + 180.0) % 360.0 - 180.0,
                    home.altitude_m + up_m)
