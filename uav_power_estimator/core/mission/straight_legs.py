"""
Straight legs from rest to rest, as arrays: the trapezoids of many legs at once.

:func:`.simulate.leg_limits` and :func:`.simulate.trapezoid` make one leg's segment in
scalar arithmetic; a plan of 100,000 waypoints makes 100,000 of them. Every straight leg
of a mission starts and ends at rest, so :func:`rest_to_rest_fields` does the same
arithmetic element by element on arrays, for :func:`.simulate.simulate` and the
energy-optimal speed search (``test_straight_legs`` holds them equal to the scalar ones).
"""

from dataclasses import dataclass
from typing import Tuple, Union

import numpy as np
from numpy.typing import NDArray

from .settings import MissionSettings

FloatArray = NDArray[np.float64]
#: A steady wind, the air mass's velocity east and north, m/s.
WindVector = Tuple[float, float]
#: The least ground speed a leg is flown at, m/s, when a wind as strong as
#: ``mission.air_speed_limit_mps`` (or stronger) blows against it or across it.
MIN_GROUND_SPEED_MPS = 0.1

#: Legs (and segments) handled at once: arrays of a few hundred kB stay in the cache (on
#: 100,000 legs, 8,192 at a time took a quarter of the time of all at once).
CHUNK = 8192


@dataclass(frozen=True)
class StraightLegs:
    """
    A simulated flight's straight legs, as the walk met them.

    :ivar rows: one column per leg: dx, dy, dz (m), the horizontal, climb and descent
        speeds flown (m/s).
    :ivar commanded: whether each leg flies a step's commanded speed (else a return's).
    :ivar index: each leg's index among the flight's segments.
    """

    rows: FloatArray
    commanded: NDArray[np.bool_]
    index: NDArray[np.int64]


def ground_speed_limit(dx: FloatArray, dy: FloatArray, limit_mps: float,
                       wind: WindVector = (0.0, 0.0)) -> Union[float, FloatArray]:
    """
    Return the fastest ground speed along each leg whose speed through the air is the limit.

    ``mission.air_speed_limit_mps`` is the vehicle's top speed through the air. In a
    steady wind w a leg of horizontal direction u is flown at ground speed v with
    |v u - w| at most the limit L:
    v = u.w + sqrt(L^2 - (u x w)^2), faster with the wind behind, slower against it or
    across it; at least :data:`MIN_GROUND_SPEED_MPS` (a wind the vehicle cannot beat).
    Without wind, the limit itself (the same floats as before the wind).
    """
    east, north = wind
    if east == 0.0 and north == 0.0:
        return limit_mps
    with np.errstate(divide='ignore', invalid='ignore'):
        dh = np.hypot(dx, dy)
        ue, un = dx / dh, dy / dh
        along = ue * east + un * north
        across = ue * north - un * east
        speed = along + np.sqrt(np.maximum(limit_mps * limit_mps - across * across, 0.0))
    return np.where(dh > 1e-9, np.maximum(speed, MIN_GROUND_SPEED_MPS), limit_mps)


def air_limited_mps(speed_mps: float, dx: float, dy: float, settings: MissionSettings,
                    wind: WindVector = (0.0, 0.0)) -> float:
    """Return one leg's horizontal speed within ``mission.air_speed_limit_mps`` in ``wind``."""
    limit = settings.air_speed_limit_mps
    if not limit > 0.0 or wind == (0.0, 0.0):
        return speed_mps
    cap = ground_speed_limit(np.array([dx]), np.array([dy]), limit, wind)
    return min(speed_mps, float(np.asarray(cap).flat[0]))


def rest_to_rest_fields(legs: FloatArray, settings: MissionSettings,
                        wind: WindVector = (0.0, 0.0)) -> FloatArray:
    """
    Return the segment fields of straight legs from rest to rest.

    ``legs``: one column per leg, rows dx, dy, dz, horizontal, climb and descent speed.
    The result has rows v0, peak, accel, t_up, t_cruise, t_down, hold (0), the unit
    direction's east, north and up, and the path length: the arithmetic of
    :func:`.simulate.leg_limits` and :func:`.simulate.trapezoid`, element by element.
    Each leg's horizontal speed stays within ``mission.cruise_speed_limit_mps`` and, in
    ``wind``, within :func:`ground_speed_limit` of ``mission.air_speed_limit_mps``.
    """
    dx, dy, dz, horizontal, climb, descent = legs
    if settings.cruise_speed_limit_mps > 0.0:
        horizontal = np.minimum(horizontal, settings.cruise_speed_limit_mps)
    if settings.air_speed_limit_mps > 0.0 and wind != (0.0, 0.0):
        horizontal = np.minimum(horizontal, ground_speed_limit(
            dx, dy, settings.air_speed_limit_mps, wind))
    with np.errstate(divide='ignore', invalid='ignore'):
        dh = np.hypot(dx, dy)
        length = np.hypot(dh, dz)
        c, s = dh / length, np.abs(dz) / length
        vertical = np.where(dz > 0.0, climb, descent)
        speed = np.minimum(np.where(c > 1e-9, horizontal / c, np.inf),
                           np.where(s > 1e-9, vertical / s, np.inf))
        accel = np.minimum(
            np.where(c > 1e-9, settings.horizontal_acceleration_mps2 / c, np.inf),
            np.where(s > 1e-9, settings.vertical_acceleration_mps2 / s, np.inf))
        path = np.sqrt(dx * dx + dy * dy + dz * dz)
        top = speed
        needed = ((top * top - 0.0) + (top * top - 0.0)) / (2.0 * accel)
        short = needed > path
        top = np.where(short, np.maximum(np.sqrt(np.maximum(
            (2.0 * accel * path + 0.0 + 0.0) / 2.0, 0.0)), 1e-6), top)
        t_up = np.maximum(top - 0.0, 0.0) / accel
        t_down = t_up
        ramps = (0.0 * t_up + 0.5 * accel * t_up ** 2) + (top * t_down
                                                          - 0.5 * accel * t_down ** 2)
        t_cruise = np.maximum(path - ramps, 0.0) / top
    zeros = np.zeros_like(path)
    return np.array([zeros, top, accel, t_up, t_cruise, t_down, zeros,
                     dx / path, dy / path, dz / path, path])
