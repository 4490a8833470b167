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

In flight, :class:`.tracker.MissionTracker` gives the energy to finish the mission from
where the vehicle is, and :class:`.return_home.ReturnEstimator` the energy to fly
straight home and land, both from tables built once per mission, so that a battery
message costs a few microseconds.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from .plan import Mission
from .settings import MissionSettings
from .simulate import Flight, Segment, simulate, Vector
from .straight_legs import CHUNK, rest_to_rest_fields
from ..battery_energy import usable_energy
from ..config import build_power_model, ModelConfig
from ..integrals import cumulative_integral
from ..optimal_speeds import optimal_speeds
from ..power_model import PowerModel


FloatArray = NDArray[np.float64]


FloatOrArray = Union[float, FloatArray]


#: Gauss-Legendre nodes and weights on [0, 1] for the ramps.
GAUSS_NODES, GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(6)


GAUSS_NODES = 0.5 * (GAUSS_NODES + 1.0)


GAUSS_WEIGHTS = 0.5 * GAUSS_WEIGHTS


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

    def vector(self) -> Tuple[float, float]:
        """Return (east, north), m/s."""
        return self.east_mps, self.north_mps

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
    if not segments:
        return np.zeros(0)
    # A chunk at a time: a list of a tuple per segment would outweigh the segments' array.
    return np.concatenate([_energies(np.array(
        [(s.v0, s.peak, s.accel, s.t_up, s.t_cruise, s.t_down, s.hold_s, *s.direction)
         for s in segments[i:i + CHUNK]], dtype=np.float64).T, physics)
        for i in range(0, len(segments), CHUNK)])


def _energies(fields: FloatArray, physics: Physics) -> FloatArray:
    """Return the energy of segments given by their fields, one row per field."""
    if fields.shape[1] > CHUNK:
        return np.concatenate([_energies(fields[:, i:i + CHUNK], physics)
                               for i in range(0, fields.shape[1], CHUNK)])
    v0, peak, accel, t_up, t_cruise, t_down, held, d_e, d_n, d_u = fields
    # Cruise and holds: constant power over their time (a hold flies at the wind).
    cruise = np.where(t_cruise > 0.0, peak, 0.0)
    out = _power_at(cruise, 0.0, d_e, d_n, d_u, physics) * (t_cruise + held)
    # Ramps: Gauss-Legendre nodes in time, up from v0 and down to v1.
    nodes = GAUSS_NODES[None, :]
    up_speed = v0[:, None] + accel[:, None] * t_up[:, None] * nodes
    down_speed = peak[:, None] - accel[:, None] * t_down[:, None] * nodes
    speed = np.concatenate([up_speed, down_speed], axis=1)
    sign = np.concatenate([np.ones_like(up_speed), -np.ones_like(down_speed)], axis=1)
    duration = np.concatenate([np.repeat(t_up[:, None], nodes.size, axis=1),
                               np.repeat(t_down[:, None], nodes.size, axis=1)], axis=1)
    power = _power_at(speed, sign * accel[:, None], d_e[:, None], d_n[:, None],
                      d_u[:, None], physics)
    weights = np.concatenate([GAUSS_WEIGHTS, GAUSS_WEIGHTS])[None, :] * duration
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
    :ivar expected_j: the expected energy, simulated x (1 + ``mission.energy_error_mean``,
        or ``mission.limited_error_mean`` for a plan above the speed limit).
    :ivar upper_j: the bound, simulated x (1 + the 95th percentile of the same).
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

    @property
    def energy_error_mean(self) -> float:
        """Return the error model's mean (expected over simulated, less 1)."""
        sim = self.simulated_j
        return self.expected_j / sim - 1.0 if sim > 0.0 else 0.0

    @property
    def energy_error_p95(self) -> float:
        """Return the error model's 95th percentile (bound over simulated, less 1)."""
        sim = self.simulated_j
        return self.upper_j / sim - 1.0 if sim > 0.0 else 0.0


def best_range_speed(physics: Physics, upper_mps: float) -> float:
    """Return the level-flight speed of least energy per metre, without wind."""
    model = physics.model
    return optimal_speeds(lambda v: model.power_array(v, 0.0)[0],
                          upper_mps).max_range_speed_mps


def _return_speed(mission: Mission, config: ModelConfig, physics: Physics,
                  speed_mps: float) -> float:
    """Return the speed a mission's return home flies (0 when it has none)."""
    returns = any(step.kind == 'home' for step in mission.steps)  # else no return speed
    return config.mission.return_speed_mps or speed_mps or (best_range_speed(
        physics, config.airframe.max_forward_speed_mps) if returns else 0.0)


class UniformSpeedEnergy:
    """
    A mission's simulated energy at one horizontal speed flown on every leg, by speed.

    Equal to ``mission_energy(mission, config, speed_mps=v).simulated_j``, at array cost
    per speed: the energy-optimal speed search simulates a mission some twenty times, and
    on a plan of 100,000 waypoints a simulation's Python segments dominate. Each straight
    leg starts and ends at rest, so its segment depends on its own geometry and speed
    alone, and its speed is the one flown everywhere times a constant (the commanded
    speed's fraction, or 1 for a return home) or a constant (``mission.return_speed_mps``).
    No speed changes which legs there are, nor the take-offs, holds and landings. So one
    simulation of the mission (its :class:`.simulate.StraightLegs`, and the energies of
    everything else) serves every speed; a speed then costs the arithmetic of
    :func:`.simulate.leg_limits` and :func:`.simulate.trapezoid` on arrays.
    ``test_mission_speed`` holds it equal to :func:`mission_energy`'s.
    """

    def __init__(self, energy: MissionEnergy, settings: MissionSettings,
                 physics: Physics) -> None:
        """
        Take the straight legs and the other segments' energy of a simulated mission.

        :param energy: ``mission_energy(mission, config, physics=physics)`` at any speed,
            from the ground (no ``start``).
        """
        straight = energy.flight.straight
        if straight is None:
            raise ValueError('the energy at one speed needs a flight made by simulate()')
        self.settings = settings
        self.physics = physics
        others = np.ones(len(energy.flight.segments), dtype=bool)
        others[straight.index] = False
        self._fixed_j = float(energy.segment_energy_j[others].sum())
        legs = straight.rows.copy()
        # Flown at 1 m/s: the commanded legs at the speed's fraction of it, a return home
        # at mission.return_speed_mps when it is set (whatever the speed), else at it.
        legs[3] = np.where(straight.commanded, settings.speed_fraction,
                           settings.return_speed_mps or 1.0)
        self._legs = legs
        self._scaled = straight.commanded | (not settings.return_speed_mps)

    def __call__(self, speed_mps: float) -> float:
        """Return the simulated energy at ``speed_mps`` on every leg, J."""
        if not self._legs.shape[1]:
            return self._fixed_j
        parts = []
        for i in range(0, self._legs.shape[1], CHUNK):  # small arrays: in the cache
            legs = self._legs[:, i:i + CHUNK].copy()
            legs[3] = np.where(self._scaled[i:i + CHUNK], legs[3] * speed_mps, legs[3])
            fields = rest_to_rest_fields(legs, self.settings, self.physics.wind.vector())
            parts.append(_rest_to_rest_energies(fields, self.physics))
        return self._fixed_j + float(np.concatenate(parts).sum())


def _rest_to_rest_energies(fields: FloatArray, physics: Physics) -> FloatArray:
    """
    Return :func:`_energies` of legs from rest to rest, at half its ramps' cost.

    From rest to rest the ramp down mirrors the ramp up: the same time, the speeds of the
    symmetric Gauss-Legendre nodes taken in reverse, and the kinetic term with the opposite
    sign, so the two ramps cost twice the ramp up without its kinetic term.
    """
    _, peak, accel, t_up, t_cruise, _, held, d_e, d_n, d_u, _ = fields
    cruise = np.where(t_cruise > 0.0, peak, 0.0)
    out = _power_at(cruise, 0.0, d_e, d_n, d_u, physics) * (t_cruise + held)
    speed = accel[:, None] * t_up[:, None] * GAUSS_NODES[None, :]
    power = _power_at(speed, 0.0, d_e[:, None], d_n[:, None], d_u[:, None], physics)
    return np.asarray(out + 2.0 * t_up * (power @ GAUSS_WEIGHTS), dtype=np.float64)


def simulated_flight(mission: Mission, config: ModelConfig, physics: Physics, *,
                     speed_mps: float = 0.0, start: Optional[Vector] = None) -> Flight:
    """Return the flight :func:`mission_energy` simulates (its return at the return speed)."""
    return simulate(mission, config.mission, speed_mps=speed_mps,
                    return_speed_mps=_return_speed(mission, config, physics, speed_mps),
                    start=start, wind=physics.wind.vector())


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
    flight = simulated_flight(mission, config, physics, speed_mps=speed_mps, start=start)
    energies = segment_energies(flight.segments, physics)
    n = len(flight.legs)
    owner = np.array([s.leg for s in flight.segments], dtype=int)
    leg_energy = np.bincount(owner, weights=energies, minlength=n).astype(np.float64)
    leg_duration = np.bincount(owner, weights=[s.duration_s for s in flight.segments],
                               minlength=n).astype(np.float64)
    leg_distance = np.bincount(owner, weights=[s.length_m for s in flight.segments],
                               minlength=n).astype(np.float64)
    total = float(energies.sum())
    mean, p95 = settings.error_model(fastest_leg_mps(flight))
    return MissionEnergy(flight, energies, leg_energy, leg_duration, leg_distance, total,
                         total * (1.0 + mean), total * (1.0 + p95))


def fastest_leg_mps(flight: Flight) -> float:
    """Return the fastest horizontal speed a flight's straight legs ask for (0: none)."""
    straight = flight.straight
    if straight is None or not straight.rows.shape[1]:
        return 0.0
    return float(np.max(straight.rows[3]))


def optimal_mission_speed(mission: Mission, config: ModelConfig, *, wind: Wind = Wind(),
                          low_mps: float = 0.5, simulated: Optional[MissionEnergy] = None
                          ) -> Tuple[float, float]:
    """
    Return the one horizontal speed that, flown on every leg, minimises the energy.

    ``simulated``: the mission's :func:`mission_energy` in this wind, when the caller has
    it (from the ground), which saves simulating it again.

    The speed is the one commanded; the legs fly it times ``mission.speed_fraction``. A
    grid over commanded speeds from ``low_mps`` to the one whose legs fly at
    ``airframe.max_forward_speed_mps`` (or at ``mission.cruise_speed_limit_mps``, below it:
    a faster command flies no faster) finds the basin, then a golden-section search refines
    it to 5 cm/s.

    :returns: the commanded speed and the simulated energy at it, J.
    """
    physics = Physics.of(config, wind)
    settings = config.mission
    high = max(settings.horizontal_limit_mps(config.airframe.max_forward_speed_mps)
               / settings.speed_fraction, low_mps)
    energy = UniformSpeedEnergy(simulated or mission_energy(mission, config, physics=physics),
                                config.mission, physics)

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
    least = energy(best)
    top = values[-1] if b == high else math.inf  # the least at the top (the grid's last)
    return (high, top) if top <= least else (best, least)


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


def speed_and_acceleration(segment: Segment, t: FloatArray) -> Tuple[FloatArray, FloatArray]:
    up_end = segment.t_up
    cruise_end = segment.t_up + segment.t_cruise
    speed = np.where(t < up_end, segment.v0 + segment.accel * t,
                     np.where(t < cruise_end, segment.peak,
                              segment.peak - segment.accel * (t - cruise_end)))
    accel = np.where(t < up_end, segment.accel, np.where(t < cruise_end, 0.0,
                                                         -segment.accel))
    return speed, accel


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
        speed, accel = speed_and_acceleration(segment, t)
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
