"""
In flight, the energy to fly straight home and land (``endurance/return_energy``).

:class:`ReturnEstimator` costs the leg home at ``mission.return_speed_mps`` and
``mission.return_altitude_m`` and the landing, from tables built once per mission.
"""

import bisect
import math
from typing import Optional, Tuple

import numpy as np

from .energy import best_range_speed, Physics, segment_energies, Wind
from .simulate import AIRBORNE_HEIGHT_M, landing, leg_limits, trapezoid, Vector
from .straight_legs import air_limited_mps
from .tracker import SegmentTable
from ..config import ModelConfig


#: Descent speeds the return's landing is tabulated at (:meth:`ReturnEstimator.landing_energy`).
LANDING_SPEEDS = 5


class ReturnEstimator:
    """
    The energy to fly straight home from a position and land, at the return speed.

    A climb to ``mission.return_altitude_m`` when below it, a level leg home at
    ``mission.return_speed_mps`` (0: the model's best-range speed) and the landing of
    :func:`.simulate.landing`. The level leg's ramps and the landing are tabulated once;
    the cruise power is evaluated at the air speed of the heading home when a wind is
    given. A vehicle that already descends within the return's braking distance of home
    lands where it is, at its own descent speed (:meth:`energy_parts`): a multirotor over
    home does not fly its last metres of GPS offset before it lands.
    """

    def __init__(self, config: ModelConfig, physics: Physics, *, longest_m: float = 5000.0,
                 highest_m: float = 500.0) -> None:
        """Tabulate the level leg and the landing for this airframe."""
        settings = config.mission
        self.settings = settings
        self.physics = physics
        self.speed_mps = settings.horizontal_limit_mps(
            settings.return_speed_mps or best_range_speed(
                physics, config.airframe.max_forward_speed_mps))
        still = Physics(physics.model, physics.mass_kg, physics.kinetic_gain)
        self._still = still
        _, self._accel = leg_limits((0.0, 0.0, 0.0), (1.0, 0.0, 0.0),
                                    horizontal_mps=self.speed_mps, climb_mps=1.0,
                                    descent_mps=1.0, settings=settings)
        distances = np.concatenate([np.linspace(0.0, 4.0 * self._ramp_m(), 17),
                                    [longest_m]])
        self._leg = SegmentTable(distances, np.array([self._leg_energy(float(d))
                                                      for d in distances]))
        heights = np.concatenate([np.linspace(AIRBORNE_HEIGHT_M,
                                              settings.land_slow_height_m + 30.0, 24),
                                  [highest_m]])
        # A landing at each descent speed from the fitted one to the airframe's fastest: a
        # vehicle already descending faster over home goes on at its speed (one table when
        # the airframe descends no faster than the landing does).
        fastest = max(config.airframe.max_descent_speed_mps, settings.descent_speed_mps)
        self._descents = sorted({float(v) for v in np.linspace(
            settings.descent_speed_mps, fastest, LANDING_SPEEDS)})
        self._lands = [SegmentTable(heights, np.array([self._landing_energy(float(h), v)
                                                       for h in heights]))
                       for v in self._descents]
        self._cruise_still = float(still.model.power(self.speed_mps, 0.0)[0])
        # A second of the landing's slow descent (the landing clock's, :meth:`slow_landing`).
        slow = settings.land_speed_mps
        self._slow_w = float(segment_energies([trapezoid(
            (0.0, 0.0, 1.0 + slow), (0.0, 0.0, 1.0), peak=slow, accel=self._accel, v0=slow,
            v1=slow)], still)[0])
        # The acceleration from rest to each speed: a vehicle already flying home at v0
        # flies the rest of a rest-start profile that passed v0 a ramp earlier.
        speeds = np.linspace(0.0, self.speed_mps, 9)
        self._ramp = SegmentTable(speeds, np.array([self._ramp_energy(float(v)) for v in speeds]))

    def _ramp_m(self) -> float:
        return self.speed_mps ** 2 / self._accel

    def _leg_energy(self, distance: float) -> float:
        if distance <= 0.0:
            return 0.0
        segment = trapezoid((0.0, 0.0, 0.0), (distance, 0.0, 0.0), peak=self.speed_mps,
                            accel=self._accel)
        return float(segment_energies([segment], self._still)[0])

    def _ramp_energy(self, speed: float) -> float:
        if speed <= 0.0:
            return 0.0
        run = speed * speed / (2.0 * self._accel)
        segment = trapezoid((0.0, 0.0, 0.0), (run, 0.0, 0.0), peak=speed, accel=self._accel,
                            v1=speed)
        return float(segment_energies([segment], self._still)[0])

    def _landing_energy(self, height: float, descent_mps: float = 0.0) -> float:
        segments = landing((0.0, 0.0, height), settings=self.settings,
                           descent_mps=descent_mps)
        return float(segment_energies(segments, self._still).sum()) if segments else 0.0

    def climb_energy(self, height: float) -> float:
        """Return the energy of the climb to the return altitude from ``height``, J."""
        floor = self.settings.return_altitude_m
        if height >= floor:
            return 0.0
        speed, accel = leg_limits((0.0, 0.0, height), (0.0, 0.0, floor), horizontal_mps=1.0,
                                  climb_mps=self.settings.climb_speed_mps, descent_mps=1.0,
                                  settings=self.settings)
        segment = trapezoid((0.0, 0.0, height), (0.0, 0.0, floor), peak=speed, accel=accel)
        return float(segment_energies([segment], self._still)[0])

    def energy(self, position: Vector, wind: Optional[Wind] = None,
               velocity: Tuple[float, float] = (0.0, 0.0)) -> float:
        """Return the simulated energy to fly home from ``position`` and land, J."""
        flight, landing = self.energy_parts(position, wind, velocity)
        return flight + landing

    def landing_energy(self, height: float, descent_mps: float = 0.0) -> float:
        """
        Return the simulated energy to land from ``height``, J.

        :param descent_mps: how fast the vehicle descends now (down positive): faster than
            ``mission.descent_speed_mps``, the landing goes on at that speed (up to
            ``airframe.max_descent_speed_mps``) down to ``mission.land_slow_height_m``.
        """
        height = max(height, AIRBORNE_HEIGHT_M)
        speeds = self._descents
        if len(speeds) < 2 or not descent_mps > speeds[0]:
            return self._lands[0](height)
        k = min(bisect.bisect_right(speeds, descent_mps), len(speeds) - 1)
        f = min((descent_mps - speeds[k - 1]) / (speeds[k] - speeds[k - 1]), 1.0)
        return (1.0 - f) * self._lands[k - 1](height) + f * self._lands[k](height)

    def slow_landing(self, seconds: float) -> float:
        """Return the simulated energy of ``seconds`` of the landing's slow descent, J."""
        return self._slow_w * seconds

    def timed_landing(self, seconds: float, by_height_j: float) -> float:
        """
        Return the energy of a landing the clock times, J: its blend with the height's.

        :param seconds: the landing clock's time left.
        :param by_height_j: the landing's energy from the height.
        """
        weight = self.settings.land_clock_weight
        return weight * self.slow_landing(seconds) + (1.0 - weight) * by_height_j

    def energy_parts(self, position: Vector, wind: Optional[Wind] = None,
                     velocity: Tuple[float, float] = (0.0, 0.0),
                     vertical_mps: float = 0.0, landing_s: float = math.nan
                     ) -> Tuple[float, float]:
        """
        Return the simulated energy to fly home (climb and leg) and to land, J.

        :param position: the local (east, north, up) position.
        :param wind: the wind (default: the physics').
        :param velocity: the horizontal (east, north) ground velocity: its part towards
            home, up to the return speed, is the speed the leg home starts at.
        :param vertical_mps: the vertical ground speed (up positive). A vehicle descending
            (at least half ``mission.land_speed_mps``) within a braking distance of home
            (the return speed's ramp) is landing where it is: no leg home, and its descent
            speed carries into the landing (:meth:`landing_energy`).
        :param landing_s: the landing's time left by the landing clock
            (:class:`.landing_clock.LandingClock`; NaN: none): a vehicle landing where it
            is takes that long at the landing speed, blended with what its height gives
            (:meth:`timed_landing`).
        """
        east, north, up = position
        climb = self.climb_energy(up)
        height = max(up, self.settings.return_altitude_m)
        distance = math.hypot(east, north)
        if distance > 0.0 and (velocity[0] or velocity[1]) and \
                self.settings.return_altitude_m <= up:
            v0 = min(max(-(velocity[0] * east + velocity[1] * north) / distance, 0.0),
                     self.speed_mps)
            run = v0 * v0 / (2.0 * self._accel)
            leg = self._leg(max(distance, run) + run) - self._ramp(v0)
        else:
            leg = self._leg(distance)
        wind = wind or self.physics.wind
        if distance > 0.0 and (wind.east_mps or wind.north_mps):
            v = self.speed_mps
            home_e, home_n = -east / distance, -north / distance
            flown = air_limited_mps(v, home_e, home_n, self.settings, wind.vector())
            air = math.hypot(home_e * flown - wind.east_mps, home_n * flown - wind.north_mps)
            cruise = float(self.physics.model.power(air, 0.0)[0])
            # The wind changes the cruise power over the cruise distance, not the ramps;
            # held back by mission.air_speed_limit_mps, the cruise lasts v / flown longer.
            cruise_m = max(distance - self._ramp_m(), 0.0)
            leg += (cruise * (v / flown) - self._cruise_still) * cruise_m / v
        landing_now = distance <= self._ramp_m() and up >= self.settings.return_altitude_m \
            and -vertical_mps >= self.settings.land_speed_mps / 2
        if landing_now:  # it lands where it is: the rest of the way home is in the descent
            by_height = self.landing_energy(height, -vertical_mps)
            if math.isfinite(landing_s):
                return climb, self.timed_landing(landing_s, by_height)
            return climb, by_height
        return climb + leg, self.landing_energy(height)
