"""
Straight legs from rest to rest, as arrays: the trapezoids of many legs at once.

:func:`.simulate.leg_limits` and :func:`.simulate.trapezoid` make one leg's segment in
scalar arithmetic; a plan of 100,000 waypoints makes 100,000 of them. Every straight leg
of a mission starts and ends at rest, so :func:`rest_to_rest_fields` does the same
arithmetic element by element on arrays, for :func:`.simulate.simulate` and the
energy-optimal speed search (``test_straight_legs`` holds them equal to the scalar ones).
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .settings import MissionSettings

FloatArray = NDArray[np.float64]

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


def rest_to_rest_fields(legs: FloatArray, settings: MissionSettings) -> FloatArray:
    """
    Return the segment fields of straight legs from rest to rest.

    ``legs``: one column per leg, rows dx, dy, dz, horizontal, climb and descent speed.
    The result has rows v0, peak, accel, t_up, t_cruise, t_down, hold (0), the unit
    direction's east, north and up, and the path length: the arithmetic of
    :func:`.simulate.leg_limits` and :func:`.simulate.trapezoid`, element by element.
    """
    dx, dy, dz, horizontal, climb, descent = legs
    if settings.cruise_speed_limit_mps > 0.0:
        horizontal = np.minimum(horizontal, settings.cruise_speed_limit_mps)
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
