"""
A simulated flight to energy: per leg, in total, with a bound, and from any point onwards.

Power along the flight is the estimator's physics: the generic model (B5) of the
configuration (:func:`..config.build_power_model`, payload included) at the air-relative
velocity (ground velocity less the wind), plus ``model.kinetic_energy_gain`` x m a.v in
the accelerations. The power lead moves power in time and leaves the energy of a flight
unchanged, so it is left out. Each segment's energy is integrated exactly in its cruise
(constant power) and by Gauss-Legendre quadrature over its ramps.

**The error model of the bound.** ``uav-power fit`` sets the plan of each fitting flight
beside the energy the flight measured, from take-off to touchdown, and stores the mean
and the 95th percentile of the relative errors r = measured / planned - 1
(``mission.energy_error_mean``, ``mission.energy_error_p95``). The expected energy is
the simulated one times 1 + mean, the bound the simulated one times 1 + p95. It assumes
that the flights to come fly like the fitting flights (the same airframe, autopilot
settings and kind of weather) and that their errors are exchangeable with the fitting
flights' errors: then 95 % of them stay under the bound. It does not cover a wind
stronger than the fitting flights met, unless ``--wind`` gives it.

In flight, :class:`MissionTracker` gives the energy to finish the mission from where
the vehicle is, and :class:`ReturnEstimator` the energy to fly straight home and land,
both from tables built once per mission, so that a battery message costs a few
microseconds.
"""

import bisect
from dataclasses import dataclass
import math
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from .plan import Mission
from .simulate import AIRBORNE_HEIGHT_M, Flight, landing, leg_limits, Segment, simulate, \
    trapezoid, Vector
from ..battery_energy import usable_energy
from ..config import build_power_model, ModelConfig
from ..integrals import cumulative_integral
from ..optimal_speeds import optimal_speeds
from ..power_model import PowerModel

FloatArray = NDArray[np.float64]
FloatOrArray = Union[float, FloatArray]

#: Gauss-Legendre nodes and weights on [0, 1] for the ramps.
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(6)
_NODES = 0.5 * (_NODES + 1.0)
_WEIGHTS = 0.5 * _WEIGHTS
#: The one-sided 95 % quantile of the bound, as a fraction of flights.
BOUND_QUANTILE = 0.95


@dataclass(frozen=True)
class Wind:
    """
    A steady wind, the velocity of the air mass (m/s, east and north).

    :ivar east_mps: towards east.
    :ivar north_mps: towards north.
    """

    east_mps: float = 0.0
    north_mps: float = 0.0

    @classmethod
    def from_meteorological(cls, speed_mps: float, from_deg: float) -> 'Wind':
        """Return the wind of a speed blowing from a bearing (degrees clockwise of north)."""
        bearing = math.radians(from_deg)
        return cls(-speed_mps * math.sin(bearing), -speed_mps * math.cos(bearing))


@dataclass(frozen=True)
class Physics:
    """
    What turns a velocity profile into power: the model, the mass and the wind.

    :ivar model: the generic model (B5) at the vehicle's weight.
    :ivar mass_kg: the vehicle's mass with payload.
    :ivar kinetic_gain: ``model.kinetic_energy_gain``.
    :ivar wind: the wind.
    """

    model: PowerModel
    mass_kg: float
    kinetic_gain: float
    wind: Wind = Wind()

    @classmethod
    def of(cls, config: ModelConfig, wind: Wind = Wind()) -> 'Physics':
        """Return the physics of a configuration."""
        return cls(build_power_model(config),
                   config.airframe.mass_kg + config.airframe.payload_kg,
                   config.model.kinetic_energy_gain, wind)


def _power_at(speed: FloatArray, accel: FloatOrArray, east: FloatOrArray,
              north: FloatOrArray, up: FloatOrArray, physics: Physics) -> FloatArray:
    """
    Return the power flying at ``speed`` along a direction (east, north, up), accelerating.

    The model (B5) at the air-relative velocity (ground velocity less the wind) plus the
    rate of change of kinetic energy, ``model.kinetic_energy_gain`` x m a v. Broadcasts.
    """
    wind = physics.wind
    power = physics.model.power_array(np.hypot(speed * east - wind.east_mps,
                                               speed * north - wind.north_mps),
                                      speed * up)[0]
    return power + physics.kinetic_gain * physics.mass_kg * accel * speed


def power_along(segment: Segment, speed: FloatArray, accel: FloatArray,
                physics: Physics) -> FloatArray:
    """Return the power at speeds and accelerations along a segment's path."""
    return _power_at(speed, accel, *segment.direction, physics)


def segment_energies(segments: Sequence[Segment], physics: Physics) -> FloatArray:
    """Return the energy of each segment, J (vectorised over the segments)."""
    n = len(segments)
    if n == 0:
        return np.zeros(0)
    fields = np.array([(s.v0, s.peak, s.accel, s.t_up, s.t_cruise, s.t_down, s.hold_s,
                        *s.direction) for s in segments], dtype=np.float64)
    v0, peak, accel, t_up, t_cruise, t_down, held, d_e, d_n, d_u = fields.T
    # Cruise and holds: constant power over their time (a hold flies at the wind).
    cruise = np.where(t_cruise > 0.0, peak, 0.0)
    out = _power_at(cruise, 0.0, d_e, d_n, d_u, physics) * (t_cruise + held)
    # Ramps: Gauss-Legendre nodes in time, up from v0 and down to v1.
    nodes = _NODES[None, :]
    up_speed = v0[:, None] + accel[:, None] * t_up[:, None] * nodes
    down_speed = peak[:, None] - accel[:, None] * t_down[:, None] * nodes
    speed = np.concatenate([up_speed, down_speed], axis=1)
    sign = np.concatenate([np.ones_like(up_speed), -np.ones_like(down_speed)], axis=1)
    duration = np.concatenate([np.repeat(t_up[:, None], nodes.size, axis=1),
                               np.repeat(t_down[:, None], nodes.size, axis=1)], axis=1)
    power = _power_at(speed, sign * accel[:, None], d_e[:, None], d_n[:, None],
                      d_u[:, None], physics)
    weights = np.concatenate([_WEIGHTS, _WEIGHTS])[None, :] * duration
    return np.asarray(out + np.sum(power * weights, axis=1), dtype=np.float64)


@dataclass(frozen=True)
class MissionEnergy:
    """
    The energy of a simulated mission.

    :ivar flight: the simulated flight.
    :ivar segment_energy_j: each segment's simulated energy.
    :ivar leg_energy_j: each leg's simulated energy.
    :ivar leg_duration_s: each leg's duration.
    :ivar leg_distance_m: each leg's path length (3-D).
    :ivar simulated_j: the simulated total, take-off to touchdown.
    :ivar expected_j: the expected energy, simulated x (1 + ``mission.energy_error_mean``).
    :ivar upper_j: the bound, simulated x (1 + ``mission.energy_error_p95``).
    """

    flight: Flight
    segment_energy_j: FloatArray
    leg_energy_j: FloatArray
    leg_duration_s: FloatArray
    leg_distance_m: FloatArray
    simulated_j: float
    expected_j: float
    upper_j: float

    @property
    def duration_s(self) -> float:
        """Return the duration, take-off to touchdown."""
        return self.flight.duration_s

    @property
    def distance_m(self) -> float:
        """Return the path length, take-off to touchdown."""
        return self.flight.distance_m


def best_range_speed(physics: Physics, upper_mps: float) -> float:
    """Return the level-flight speed of least energy per metre, without wind."""
    model = physics.model
    return optimal_speeds(lambda v: model.power_array(v, 0.0)[0],
                          upper_mps).max_range_speed_mps


def mission_energy(mission: Mission, config: ModelConfig, *, wind: Wind = Wind(),
                   speed_mps: float = 0.0, physics: Optional[Physics] = None,
                   start: Optional[Vector] = None) -> MissionEnergy:
    """
    Simulate a mission and return its energy.

    :param mission: the mission.
    :param config: the airframe: power model, mass, ``mission.*``.
    :param wind: a steady wind.
    :param speed_mps: fly every leg at this horizontal speed (0 = as commanded).
    :param physics: the physics, when the caller has built it already.
    :param start: where the vehicle is in the air, for a mission without a take-off.
    """
    physics = physics or Physics.of(config, wind)
    settings = config.mission
    returns = any(step.kind == 'home' for step in mission.steps)  # else no return speed
    return_speed = settings.return_speed_mps or speed_mps or (best_range_speed(
        physics, config.airframe.max_forward_speed_mps) if returns else 0.0)
    flight = simulate(mission, settings, speed_mps=speed_mps, return_speed_mps=return_speed,
                      start=start)
    energies = segment_energies(flight.segments, physics)
    n = len(flight.legs)
    owner = np.array([s.leg for s in flight.segments], dtype=int)
    leg_energy = np.bincount(owner, weights=energies, minlength=n).astype(np.float64)
    leg_duration = np.bincount(owner, weights=[s.duration_s for s in flight.segments],
                               minlength=n).astype(np.float64)
    leg_distance = np.bincount(owner, weights=[s.length_m for s in flight.segments],
                               minlength=n).astype(np.float64)
    total = float(energies.sum())
    return MissionEnergy(flight, energies, leg_energy, leg_duration, leg_distance, total,
                         total * (1.0 + settings.energy_error_mean),
                         total * (1.0 + settings.energy_error_p95))


def optimal_mission_speed(mission: Mission, config: ModelConfig, *, wind: Wind = Wind(),
                          low_mps: float = 0.5) -> Tuple[float, float]:
    """
    Return the one horizontal speed that, flown on every leg, minimises the energy.

    A grid over [``low_mps``, ``airframe.max_forward_speed_mps``] finds the basin, then a
    golden-section search refines it to 5 cm/s.

    :returns: the speed and the simulated energy at it, J.
    """
    physics = Physics.of(config, wind)
    high = config.airframe.max_forward_speed_mps

    def energy(v: float) -> float:
        return mission_energy(mission, config, speed_mps=v, physics=physics).simulated_j

    grid = np.linspace(low_mps, high, 9)
    values = [energy(float(v)) for v in grid]
    k = int(np.argmin(values))
    a, b = float(grid[max(k - 1, 0)]), float(grid[min(k + 1, grid.size - 1)])
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - ratio * (b - a), a + ratio * (b - a)
    fc, fd = energy(c), energy(d)
    while b - a > 0.05:
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - ratio * (b - a)
            fc = energy(c)
        else:
            a, c, fc = c, d, fd
            d = a + ratio * (b - a)
            fd = energy(d)
    best = 0.5 * (a + b)
    return best, energy(best)


@dataclass(frozen=True)
class Verdict:
    """
    Whether a mission fits the battery.

    :ivar usable_j: the energy available: full x state of charge, less the reserve.
    :ivar needed_j: the bound of the mission's energy.
    :ivar margin_j: usable less needed.
    :ivar feasible: whether the bound is at most the usable energy.
    """

    usable_j: float
    needed_j: float
    margin_j: float
    feasible: bool


def verdict(energy: MissionEnergy, config: ModelConfig, *, state_of_charge: float = 1.0
            ) -> Verdict:
    """
    Set a mission's bound against the usable energy of the battery.

    The usable energy is ``battery.energy_wh`` x the state of charge, less the reserve of
    ``battery.reserve_fraction`` of the full pack; NaN when the energy is unknown (0).
    """
    full = config.battery.energy_wh * 3600.0
    if not full > 0.0:
        return Verdict(math.nan, energy.upper_j, math.nan, False)
    usable = usable_energy(full * state_of_charge, full, config.battery.reserve_fraction)
    margin = usable - energy.upper_j
    return Verdict(usable, energy.upper_j, margin, margin >= 0.0)


class _Table:
    """A function of one variable tabulated on a grid, linear in between and beyond."""

    def __init__(self, x: FloatArray, y: FloatArray) -> None:
        self.x = [float(v) for v in x]
        self.y = [float(v) for v in y]
        self.slope_end = (self.y[-1] - self.y[-2]) / (self.x[-1] - self.x[-2]) \
            if len(self.x) > 1 else 0.0

    def __call__(self, value: float) -> float:
        x, y = self.x, self.y
        if value <= x[0]:
            return y[0]
        if value >= x[-1]:
            return y[-1] + self.slope_end * (value - x[-1])
        hi = bisect.bisect_right(x, value)
        lo = hi - 1
        f = (value - x[lo]) / (x[hi] - x[lo])
        return y[lo] + f * (y[hi] - y[lo])


def _energy_to_end(segment: Segment, physics: Physics, points: int = 17
                   ) -> Tuple[FloatArray, FloatArray]:
    """Return distances along a segment and the energy from each to the segment's end."""
    if segment.length_m <= 0.0:
        energy = float(segment_energies([segment], physics)[0])
        return np.array([0.0, 1.0]), np.array([energy, energy])
    distances = np.linspace(0.0, segment.length_m, points)
    rest = []
    for s in distances:
        t0 = segment.time_at(float(s))
        rest.append(_energy_between(segment, t0, segment.duration_s, physics))
    return distances, np.asarray(rest)


def _energy_between(segment: Segment, t0: float, t1: float, physics: Physics) -> float:
    """Return a segment's energy between two of its times, by quadrature on each phase."""
    bounds = [(0.0, segment.t_up), (segment.t_up, segment.t_up + segment.t_cruise),
              (segment.t_up + segment.t_cruise, segment.duration_s)]
    total = 0.0
    for a, b in bounds:
        lo, hi = max(a, t0), min(b, t1)
        if hi <= lo:
            continue
        t = lo + _NODES * (hi - lo)
        speed, accel = _speed_accel(segment, t)
        power = power_along(segment, speed, accel, physics)
        total += float(np.sum(power * _WEIGHTS) * (hi - lo))
    return total


def _speed_accel(segment: Segment, t: FloatArray) -> Tuple[FloatArray, FloatArray]:
    up_end = segment.t_up
    cruise_end = segment.t_up + segment.t_cruise
    speed = np.where(t < up_end, segment.v0 + segment.accel * t,
                     np.where(t < cruise_end, segment.peak,
                              segment.peak - segment.accel * (t - cruise_end)))
    accel = np.where(t < up_end, segment.accel, np.where(t < cruise_end, 0.0,
                                                         -segment.accel))
    return speed, accel


def _nearest_on(segment: Segment, position: Vector, from_m: float = 0.0
                ) -> Tuple[float, float]:
    """
    Return (distance along, distance from the path) of the point nearest ``position``.

    Only the part of the path from ``from_m`` on counts (progress never goes back).
    """
    d = segment.direction
    rel = (position[0] - segment.start[0], position[1] - segment.start[1],
           position[2] - segment.start[2])
    s = min(max(rel[0] * d[0] + rel[1] * d[1] + rel[2] * d[2], from_m), segment.length_m)
    gap = math.sqrt((rel[0] - d[0] * s) ** 2 + (rel[1] - d[1] * s) ** 2
                    + (rel[2] - d[2] * s) ** 2)
    return s, gap


class MissionTracker:
    """
    The energy to finish a mission from where the vehicle is, as it flies it.

    **Progress rule.** The tracker holds the segment the vehicle flies. At each position
    it looks at that segment and the next :attr:`LOOK_AHEAD` motions (holds in between
    included) and takes the one whose path passes nearest the position, or, when that one
    lies more than one motion ahead, the earliest within :attr:`TOLERANCE_M` of it (so
    that a route coming back home is not taken for its end while it starts);
    it never goes back, and never runs ahead of the plan by more than what the time since
    the first position allows (its simulated time from take-off at most :attr:`PACE`
    times the time flown plus :attr:`PACE_SLACK_S`): a wobble near home during the climb
    must not be taken for the final approach. The vehicle is then at the point of that
    path nearest to it, and the energy to finish is the simulated energy from that point
    to the segment's end plus every later segment's, a hold counting in full until the
    vehicle has moved on to what follows it.
    The position is the local ENU of home (the pose), so the plan and the pose must share
    that frame; ``finished`` turns true when the last segment is reached within
    :data:`.simulate.AIRBORNE_HEIGHT_M` of its end.
    """

    #: How many motions ahead of the current one the tracker considers.
    LOOK_AHEAD = 3
    #: A later motion is taken only when it passes this much nearer than an earlier one, m.
    TOLERANCE_M = 5.0
    #: Progress never runs ahead of this many times the time flown, plus the slack.
    PACE = 1.5
    PACE_SLACK_S = 30.0

    def __init__(self, energy: MissionEnergy, physics: Physics) -> None:
        """Tabulate each segment's energy to its end and the suffix sums (once)."""
        self.segments = energy.flight.segments
        self._tables = []
        for segment in self.segments:
            distances, rest = _energy_to_end(segment, physics)
            self._tables.append(_Table(distances, rest))
        energies = [float(e) for e in energy.segment_energy_j]
        self._after = [0.0] * (len(energies) + 1)
        for i in range(len(energies) - 1, -1, -1):
            self._after[i] = self._after[i + 1] + energies[i]
        # The final landing's segments (the last leg, when it lands), for its own error.
        legs = energy.flight.legs
        last = len(legs) - 1 if legs and legs[-1].kind == 'land' else -1
        self._landing = [s.leg == last for s in self.segments]
        self._after_landing = [0.0] * (len(energies) + 1)
        for i in range(len(energies) - 1, -1, -1):
            self._after_landing[i] = self._after_landing[i + 1] + (
                energies[i] if self._landing[i] else 0.0)
        self._starts = [0.0] * len(self.segments)
        for i in range(1, len(self.segments)):
            self._starts[i] = self._starts[i - 1] + self.segments[i - 1].duration_s
        self._first_s = math.nan
        self.index = 0
        self.along_m = 0.0

    def update(self, position: Vector, stamp_s: float = math.nan) -> float:
        """
        Advance with a position; return the simulated energy left to touchdown, J.

        :param position: the local (east, north, up) position.
        :param stamp_s: its time; with it, progress stays within what could have been
            flown (see the class's rule).
        """
        segments = self.segments
        if not segments:
            return 0.0
        if math.isfinite(stamp_s) and not math.isfinite(self._first_s):
            self._first_s = stamp_s
        horizon = (self.PACE * (stamp_s - self._first_s) + self.PACE_SLACK_S
                   if math.isfinite(stamp_s) else math.inf)
        candidates = []
        considered = 0
        i = self.index
        while i < len(segments) and considered <= self.LOOK_AHEAD:
            segment = segments[i]
            if segment.length_m > 0.0 or i == self.index:
                s, gap = _nearest_on(segment, position,
                                     self.along_m if i == self.index else 0.0)
                if i == self.index or self._starts[i] + segment.time_at(s) <= horizon:
                    candidates.append((i, s, gap))
                considered += 1
            i += 1
        best, best_s, best_gap = min(candidates, key=lambda c: c[2])
        if best > self.index + 1:
            # More than one motion ahead: the earliest candidate about as near instead. A
            # route that comes back home passes its first leg's start again, and must not
            # be taken for its end.
            best, best_s, _gap = next(c for c in candidates
                                      if c[2] <= best_gap + self.TOLERANCE_M)
        if best != self.index or best_s >= self.along_m or \
                segments[best].length_m <= 0.0:
            self.index, self.along_m = best, best_s
        current = segments[self.index]
        return self._tables[self.index](self.along_m) + self._after[self.index + 1] \
            if current.length_m > 0.0 else self._after[self.index]

    def landing_left(self) -> float:
        """Return how much of the simulated energy left is the final landing's, J."""
        if not self.segments:
            return 0.0
        i = self.index
        if self._landing[i] and self.segments[i].length_m > 0.0:
            return self._tables[i](self.along_m) + self._after_landing[i + 1]
        return self._after_landing[i + 1] + (
            self._after_landing[i] - self._after_landing[i + 1]
            if self.segments[i].length_m <= 0.0 else 0.0)

    @property
    def finished(self) -> bool:
        """Return whether the vehicle has reached the end of the last segment."""
        last = len(self.segments) - 1
        return self.index == last and \
            self.segments[last].length_m - self.along_m <= AIRBORNE_HEIGHT_M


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
        self.speed_mps = settings.return_speed_mps or best_range_speed(
            physics, config.airframe.max_forward_speed_mps)
        still = Physics(physics.model, physics.mass_kg, physics.kinetic_gain)
        self._still = still
        _, self._accel = leg_limits((0.0, 0.0, 0.0), (1.0, 0.0, 0.0),
                                    horizontal_mps=self.speed_mps, climb_mps=1.0,
                                    descent_mps=1.0, settings=settings)
        distances = np.concatenate([np.linspace(0.0, 4.0 * self._ramp_m(), 17),
                                    [longest_m]])
        self._leg = _Table(distances, np.array([self._leg_energy(float(d))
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
        self._lands = [_Table(heights, np.array([self._landing_energy(float(h), v)
                                                 for h in heights]))
                       for v in self._descents]
        self._cruise_still = float(still.model.power(self.speed_mps, 0.0)[0])
        # The acceleration from rest to each speed: a vehicle already flying home at v0
        # flies the rest of a rest-start profile that passed v0 a ramp earlier.
        speeds = np.linspace(0.0, self.speed_mps, 9)
        self._ramp = _Table(speeds, np.array([self._ramp_energy(float(v)) for v in speeds]))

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

    def energy_parts(self, position: Vector, wind: Optional[Wind] = None,
                     velocity: Tuple[float, float] = (0.0, 0.0),
                     vertical_mps: float = 0.0) -> Tuple[float, float]:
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
            air = math.hypot(-east / distance * v - wind.east_mps,
                             -north / distance * v - wind.north_mps)
            cruise = float(self.physics.model.power(air, 0.0)[0])
            # The wind changes the cruise power over the cruise distance, not the ramps.
            cruise_m = max(distance - self._ramp_m(), 0.0)
            leg += (cruise - self._cruise_still) * cruise_m / v
        landing_now = distance <= self._ramp_m() and up >= self.settings.return_altitude_m \
            and -vertical_mps >= self.settings.land_speed_mps / 2
        if landing_now:  # it lands where it is: the rest of the way home is in the descent
            return climb, self.landing_energy(height, -vertical_mps)
        return climb + leg, self.landing_energy(height)


def leg_table(energy: MissionEnergy) -> List[Tuple[str, int, float, float, float, float]]:
    """Return the rows (kind, item, distance m, duration s, energy J, cumulative J)."""
    rows = []
    total = 0.0
    for leg, distance, duration, joules in zip(energy.flight.legs, energy.leg_distance_m,
                                               energy.leg_duration_s, energy.leg_energy_j):
        total += float(joules)
        rows.append((leg.kind, leg.item, float(distance), float(duration), float(joules),
                     total))
    return rows


@dataclass(frozen=True)
class Profile:
    """
    A simulated flight sampled in time: for figures and tables.

    :ivar time_s: time since the take-off.
    :ivar east_m: position east of home.
    :ivar north_m: position north of home.
    :ivar up_m: height above home.
    :ivar power_w: power.
    :ivar energy_j: cumulative energy (trapezoid over the samples).
    :ivar leg: the leg of each sample.
    """

    time_s: FloatArray
    east_m: FloatArray
    north_m: FloatArray
    up_m: FloatArray
    power_w: FloatArray
    energy_j: FloatArray
    leg: NDArray[np.int_]


def sample_profile(energy: MissionEnergy, physics: Physics, *, step_s: float = 0.5
                   ) -> Profile:
    """Return the flight sampled at most ``step_s`` apart (each segment's ends included)."""
    times, east, north, up, power, legs = [], [], [], [], [], []
    offset = 0.0
    for segment in energy.flight.segments:
        n = max(int(math.ceil(segment.duration_s / step_s)), 1)
        t = np.linspace(0.0, segment.duration_s, n + 1)
        speed, accel = _speed_accel(segment, t)
        if segment.hold_s > 0.0 or segment.length_m <= 0.0:
            speed, accel = np.zeros_like(t), np.zeros_like(t)
            s = np.zeros_like(t)
        else:
            s = np.array([segment.distance_at(float(x)) for x in t])
        d = segment.direction
        times.append(offset + t)
        east.append(segment.start[0] + d[0] * s)
        north.append(segment.start[1] + d[1] * s)
        up.append(segment.start[2] + d[2] * s)
        power.append(power_along(segment, speed, accel, physics))
        legs.append(np.full(t.shape, segment.leg))
        offset += segment.duration_s
    if not times:
        empty = np.zeros(0)
        return Profile(empty, empty, empty, empty, empty, empty, np.zeros(0, dtype=int))
    time_s = np.concatenate(times)
    power_w = np.concatenate(power)
    cumulative = cumulative_integral(time_s, power_w)
    return Profile(time_s, np.concatenate(east), np.concatenate(north), np.concatenate(up),
                   power_w, cumulative, np.concatenate(legs))


def remaining_path_m(tracker: MissionTracker) -> float:
    """Return the path length left to fly from the tracker's point to touchdown, m."""
    segments = tracker.segments
    if not segments:
        return 0.0
    rest = sum(s.length_m for s in segments[tracker.index + 1:])
    return rest + max(segments[tracker.index].length_m - tracker.along_m, 0.0)
