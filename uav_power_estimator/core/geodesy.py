"""
Geodetic positions to a local east-north-up frame at home, over the short range of a flight.

The local tangent plane of WGS 84 at the home point: east and north are the arcs of the
prime vertical and the meridian at home's latitude, up the altitude above home's. Over a
few kilometres this agrees with the exact ECEF-to-ENU rotation to centimetres (Earth's
curvature drops 8 cm per kilometre of range out of the plane); every converter and reader
of the package uses it, so that a plan's waypoints and a flight's pose share one frame.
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
    cos_lat = math.cos(math.radians(home.latitude_deg))
    d_lon = (np.asarray(longitude_deg, dtype=np.float64) - home.longitude_deg + 180.0) \
        % 360.0 - 180.0
    east = np.radians(d_lon) * prime * cos_lat
    north = np.radians(np.asarray(latitude_deg, dtype=np.float64) - home.latitude_deg) \
        * meridian
    up = np.asarray(altitude_m, dtype=np.float64) - home.altitude_m
    if np.ndim(east) == 0:
        return float(east), float(north), float(up)
    return east, north, up


def geodetic_from_enu(east_m: float, north_m: float, up_m: float, home: Geodetic) -> Geodetic:
    """Return the geodetic position of a local (east, north, up) point: the inverse map."""
    meridian, prime = _radii(home.latitude_deg)
    cos_lat = math.cos(math.radians(home.latitude_deg))
    latitude = home.latitude_deg + math.degrees(north_m / meridian)
    longitude = home.longitude_deg + math.degrees(east_m / (prime * cos_lat))
    return Geodetic(latitude, (longitude + 180.0) % 360.0 - 180.0, home.altitude_m + up_m)
