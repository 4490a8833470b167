"""The local frame: an azimuthal equidistant projection at home (core.geodesy)."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.geodesy import (
    enu_from_geodetic, Geodetic, geodetic_from_enu, WGS84_A_M, WGS84_E2)

HOME = Geodetic(40.44, -79.94, 300.0)


def _ecef(latitude_deg, longitude_deg, altitude_m):
    lat, lon = math.radians(latitude_deg), math.radians(longitude_deg)
    prime = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * math.sin(lat) ** 2)
    return np.array([(prime + altitude_m) * math.cos(lat) * math.cos(lon),
                     (prime + altitude_m) * math.cos(lat) * math.sin(lon),
                     (prime * (1.0 - WGS84_E2) + altitude_m) * math.sin(lat)])


def _tangent_plane(point):
    """Return (east, north) by the exact ECEF-to-ENU rotation at home."""
    d = _ecef(*point) - _ecef(*HOME)
    lat, lon = math.radians(HOME.latitude_deg), math.radians(HOME.longitude_deg)
    east = -math.sin(lon) * d[0] + math.cos(lon) * d[1]
    north = (-math.sin(lat) * math.cos(lon) * d[0] - math.sin(lat) * math.sin(lon) * d[1]
             + math.cos(lat) * d[2])
    return east, north


def _haversine_m(a, b, radius_m):
    p1, p2 = math.radians(a[0]), math.radians(b[0])
    h = (math.sin((p2 - p1) / 2.0) ** 2
         + math.cos(p1) * math.cos(p2) * math.sin(math.radians(b[1] - a[1]) / 2.0) ** 2)
    return 2.0 * radius_m * math.asin(math.sqrt(h))


@pytest.mark.parametrize('east, north', [(0.0, 0.0), (1234.5, -678.9), (5e5, 3e5),
                                         (-9e5, 1e5), (0.0, -2e6)])
def test_the_inverse_map_round_trips(east, north):
    point = geodetic_from_enu(east, north, 12.0, HOME)
    assert enu_from_geodetic(*point, HOME) == pytest.approx((east, north, 12.0), abs=1e-6)


def test_near_home_it_is_the_tangent_plane_of_wgs84():
    worst = 0.0
    for east in np.linspace(-3000.0, 3000.0, 7):
        for north in np.linspace(-3000.0, 3000.0, 7):
            point = geodetic_from_enu(east, north, 0.0, HOME)
            exact = _tangent_plane((point.latitude_deg, point.longitude_deg, HOME.altitude_m))
            worst = max(worst, math.hypot(exact[0] - east, exact[1] - north))
    assert worst < 0.25  # over 3 km: 0.008 %


def test_a_1000_km_leg_from_home_keeps_its_length():
    # Due north: the meridian arc of WGS 84, integrated.
    far = geodetic_from_enu(0.0, 1e6, 0.0, HOME)
    phi = np.linspace(math.radians(HOME.latitude_deg), math.radians(far.latitude_deg), 20001)
    meridian = WGS84_A_M * (1.0 - WGS84_E2) / (1.0 - WGS84_E2 * np.sin(phi) ** 2) ** 1.5
    arc = float(np.sum(0.5 * (meridian[1:] + meridian[:-1]) * np.diff(phi)))
    assert abs(1e6 - arc) / arc < 1e-3


def test_a_survey_500_km_from_home_keeps_its_legs():
    # The local tangent plane at home made these east-west legs 7.7 % long.
    radius = 6_371_008.8
    area = [(HOME.latitude_deg + 4.5, HOME.longitude_deg + dx) for dx in (0.0, 0.3, 0.6)]
    area.append((HOME.latitude_deg + 4.7, HOME.longitude_deg + 0.6))
    for a, b in zip(area, area[1:]):
        east_a, north_a, _ = enu_from_geodetic(a[0], a[1], 0.0, HOME)
        east_b, north_b, _ = enu_from_geodetic(b[0], b[1], 0.0, HOME)
        length = math.hypot(east_b - east_a, north_b - north_a)
        assert length == pytest.approx(_haversine_m(a, b, radius), rel=5e-3)


def test_arrays_and_the_antimeridian():
    home = Geodetic(-17.0, 179.9, 0.0)
    east, north, up = enu_from_geodetic(np.array([-17.0, -17.0]), np.array([-179.9, 179.8]),
                                        np.array([5.0, 0.0]), home)
    assert east[0] == pytest.approx(21_300.0, rel=0.01) and east[1] < 0.0
    assert abs(north[0]) < 30.0 and list(up) == [5.0, 0.0]
