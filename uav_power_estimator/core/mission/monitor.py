"""
In flight: the energy to finish the mission and to return home, from where the vehicle is.

The estimator holds one :class:`MissionMonitor`; the node and the replay feed it the
local position (the pose, ENU of home) and, optionally, the mission and a geodetic fix.
Per battery sample it gives, in J:

- the energy to finish the mission and land (:class:`.tracker.MissionTracker`);
- the energy to fly straight home and land (:class:`.return_home.ReturnEstimator`), and that
  energy's bound.

Once the final landing's descent has slowed, both time what is left of it from that moment
(:class:`.landing_clock.LandingClock`, ``mission.land_slow_time_s``), blended with what the
height gives by ``mission.land_clock_weight``. With ``mission.plan_frame_height`` and a
mission, the height is the pose's less its offset from the plan's level legs
(:class:`.height_offset.HeightOffset`).

**The error models.** The return is the simulated energy times
1 + ``mission.return_error_mean``, its bound times 1 + ``mission.return_error_p95`` (the
error model of the final descents, which a return ends with; times the estimator's power
ratio without a mission; the whole flight's error model for its leg did worse on the
CMU fitting flights). The energy to finish is the simulated energy times a factor that
moves from the plan's error model (1 + ``mission.energy_error_mean``, or the limited
plans' ``mission.limited_error_mean`` for a plan above the speed limit) to what this flight has
shown (the energy measured since take-off over the plan's energy up to the point
reached), but for the part that is the final landing, which takes the final descents'
error model: on the CMU fitting flights that brought the remaining energy's MAPE down by
a tenth. With E the plan's energy up to that point and F ``mission.evidence_fraction``
times the plan's whole energy, the flight's ratio weighs E / (E + F) (F = 0 turns it off,
the default: on the CMU fitting flights every F tried did worse than the error model
alone, since a flight's climb says little of its cruise). The bound adds the error
model's spread, ``mission.energy_error_p95`` less the mean, weighed by what is left of
the prior, F / (E + F).

**Frames.** Without a geodetic fix the plan's home is the local origin. With one, the
local origin's geodetic position is the first fix less the pose at that moment, and the
plan's waypoints are moved by the offset of the plan's home from it.

**Building the tables apart.** A new mission, a new configuration or the first fix
gives the mission's tables a rebuild (:class:`TablesJob`): a simulation and a table per
segment, about 0.1 s per 1,000 waypoints. Replay builds them at once. The node
(:attr:`MissionMonitor.deferred`) builds them on a worker thread: until the new tables
are installed (:meth:`MissionMonitor.install`) the old mission's stay, and a job that a
newer one replaced before it finished is dropped.
"""

import math
from typing import NamedTuple, Optional, Tuple

from .energy import mission_energy, Physics, Wind
from .height_offset import HeightOffset, level_height_m
from .landing_clock import LandingClock
from .plan import Mission
from .return_home import ReturnEstimator
from .simulate import AIRBORNE_HEIGHT_M, Vector
from .tracker import MissionTracker
from ..config import ModelConfig
from ..geodesy import enu_from_geodetic, Geodetic, geodetic_from_enu

NAN = math.nan


class MissionEnergies(NamedTuple):
    """
    The in-flight energies, J; NaN where undefined.

    :ivar remaining_j: to finish the mission and land (NaN without a mission).
    :ivar remaining_bound_j: its bound.
    :ivar return_j: to fly straight home and land (NaN without a position).
    :ivar return_bound_j: its bound.
    :ivar leg: the leg of the plan's per-leg table being flown, from 0 (-1: none).
    """

    remaining_j: float = NAN
    remaining_bound_j: float = NAN
    return_j: float = NAN
    return_bound_j: float = NAN
    leg: int = -1


class TablesJob:
    """
    The tables of one mission for one configuration, placed by one origin: built apart.

    :meth:`run` reads nothing it does not own and changes nothing, so that it can run on
    another thread while the monitor goes on with the old tables.
    """

    def __init__(self, mission: Mission, config: ModelConfig, physics: Physics,
                 start: Optional[Vector], origin: Optional[Geodetic]) -> None:
        """Keep what the tables are built from (all immutable)."""
        self.mission, self.config, self.physics = mission, config, physics
        self.start, self.origin = start, origin

    def run(self) -> Tuple[MissionTracker, float]:
        """Simulate the mission and tabulate it; return the tracker and the simulated J."""
        mission = self.mission
        if self.origin is not None and mission.home is not None:
            east, north, _ = enu_from_geodetic(mission.home.latitude_deg,
                                               mission.home.longitude_deg, 0.0, self.origin)
            mission = mission.shifted(float(east), float(north))
        energy = mission_energy(mission, self.config, physics=self.physics, start=self.start)
        return (MissionTracker(energy, self.physics,
                               air_speed_limit_mps=self.config.mission.air_speed_limit_mps),
                energy.simulated_j)


class MissionMonitor:
    """
    The mission, the position and the tables of the energies left and to return.

    :ivar deferred: whether a rebuild of the tables waits for :meth:`install` (the node's
        worker thread) rather than running at once.
    """

    def __init__(self, config: ModelConfig, *, deferred: bool = False) -> None:
        """Build the return's tables for a configuration; no mission, no position yet."""
        self.deferred = deferred
        self._job: Optional[TablesJob] = None
        self._handed: Optional[TablesJob] = None
        self._mission: Optional[Mission] = None
        self._start: Optional[Vector] = None
        self._origin: Optional[Geodetic] = None
        self.position: Optional[Vector] = None
        self._tracker: Optional[MissionTracker] = None
        self._total_j = NAN
        self._consumed_start = NAN
        self._height = HeightOffset()
        self.reconfigure(config)

    def reconfigure(self, config: ModelConfig) -> None:
        """Adopt a configuration: the tables are rebuilt, the mission kept."""
        self.config = config
        self.physics = Physics.of(config)
        self._return = ReturnEstimator(config, self.physics)
        self._clock = LandingClock(config.mission)
        self._rebuild()

    @property
    def mission(self) -> Optional[Mission]:
        """Return the mission followed, or None."""
        return self._mission

    def set_mission(self, mission: Optional[Mission], *, start: Optional[Vector] = None
                    ) -> None:
        """
        Follow a mission (None: none), from its take-off or from ``start`` in the air.

        :param mission: the mission, in its own home's frame.
        :param start: where the vehicle is, for a mission without a take-off.
        """
        self._mission = mission
        self._start = start
        self._height = HeightOffset()
        self._rebuild()

    def set_origin(self, fix: Geodetic, position: Vector) -> None:
        """Place the local origin from a geodetic fix and the pose at that moment (once)."""
        if self._origin is not None:
            return
        self._origin = geodetic_from_enu(-position[0], -position[1], -position[2], fix)
        self._rebuild()

    def _rebuild(self) -> None:
        if self._mission is None:
            self._tracker, self._job = None, None
            return
        job = TablesJob(self._mission, self.config, self.physics, self._start, self._origin)
        self._job = job
        if not self.deferred:
            self.install(job, job.run())

    def next_job(self) -> Optional[TablesJob]:
        """Return the newest rebuild not yet handed out, once (None: nothing to build)."""
        job = self._job
        if job is None or job is self._handed:
            return None
        self._handed = job
        return job

    @property
    def loading(self) -> bool:
        """Return whether the tables of the newest mission or configuration are not in."""
        return self._job is not None

    def install(self, job: TablesJob, built: Tuple[MissionTracker, float]) -> bool:
        """
        Take the tables a job built (``job.run()``); return False if a newer job replaced it.

        :param built: the tracker and the simulated energy, J.
        """
        if job is not self._job:
            return False
        self._tracker, self._total_j = built
        self._consumed_start = NAN
        self._job = None
        return True

    def drop(self, job: TablesJob) -> None:
        """Give up a job whose build failed: the old tables stay, until the next job."""
        if job is self._job:
            self._job = None

    def energies(self, position: Optional[Vector], ratio: float, stamp_s: float = NAN,
                 consumed_j: float = NAN, velocity: Tuple[float, float] = (0.0, 0.0), *,
                 vertical_mps: float = 0.0, model_scale: float = 1.0,
                 landing_scale: float = NAN, wind: Optional[Wind] = None) -> MissionEnergies:
        """
        Return the energies from ``position`` (None: unknown) at ``stamp_s``.

        :param position: the local (east, north, up) position.
        :param ratio: the estimator's measured-over-predicted power ratio.
        :param stamp_s: the time.
        :param consumed_j: the energy the battery has given since the start (the
            estimator's count), for what the flight has shown.
        :param velocity: the horizontal (east, north) ground velocity now.
        :param vertical_mps: the vertical ground speed now, up positive (a descent over
            home carries into the return's landing).
        :param model_scale: the learned model's power over the loaded one's in level
            flight (:attr:`return_speed_mps`): the tables, of the loaded model, scale by it.
        :param landing_scale: the same in the landing's descent
            (``mission.descent_speed_mps``), for the final landings; NaN: ``model_scale``.
        :param wind: the wind now, flown home and through the rest of the mission (None: the
            physics', still air).
        """
        if position is None:
            return MissionEnergies()
        settings = self.config.mission
        if not math.isfinite(landing_scale):
            landing_scale = model_scale
        self._clock.update(stamp_s, vertical_mps)
        clock_s = self._clock.seconds_left(stamp_s)
        up = position[2]
        if settings.plan_frame_height and self._tracker is not None:
            position = (position[0], position[1], up - self._height.offset_m)
        flight_j, landing_j = self._return.energy_parts(position, wind=wind, velocity=velocity,
                                                        vertical_mps=vertical_mps,
                                                        landing_s=clock_s)
        home = flight_j * model_scale + landing_j * landing_scale
        home_expected = home * (1.0 + settings.return_error_mean)
        home_bound = home * (1.0 + settings.return_error_p95)
        if self._tracker is None:
            return MissionEnergies(NAN, NAN, home_expected * ratio, home_bound * ratio)
        simulated_left = self._tracker.update(position, stamp_s)
        if self._tracker.segments:
            self._height.update(stamp_s, up,
                                level_height_m(self._tracker.segments[self._tracker.index]),
                                vertical_mps, math.hypot(velocity[0], velocity[1]))
        if wind is not None:  # the mission's tables are in still air: what the wind adds
            simulated_left = max(simulated_left + self._tracker.wind_extra_j(wind), 0.0)
        simulated_landing = min(self._tracker.landing_left(), simulated_left)
        if math.isfinite(clock_s) and self._tracker.in_landing:  # timed, with the height
            timed = self._return.timed_landing(clock_s, simulated_landing)
            simulated_left += timed - simulated_landing
            simulated_landing = timed
        landing = simulated_landing * landing_scale
        left = (simulated_left - simulated_landing) * model_scale + landing
        if not math.isfinite(self._consumed_start) and up > AIRBORNE_HEIGHT_M:
            self._consumed_start = consumed_j
        tracker = self._tracker
        spread = tracker.error_p95 - tracker.error_mean  # the plan's (limited or not)
        factor, prior = 1.0 + tracker.error_mean, 1.0
        flown = self._total_j - left
        used = consumed_j - self._consumed_start
        if settings.evidence_fraction > 0.0 and flown > 0.0 and math.isfinite(used) \
                and used > 0.0:
            evidence = settings.evidence_fraction * self._total_j
            weight = flown / (flown + evidence) if flown + evidence > 0.0 else 1.0
            factor = weight * used / flown + (1.0 - weight) * factor
            prior = 1.0 - weight
        bound = factor + prior * spread
        # The final landing is the return's kind of flight: its own error model.
        landing_factor = 1.0 + settings.return_error_mean
        landing_bound = 1.0 + settings.return_error_p95
        leg = tracker.segments[tracker.index].leg if tracker.segments else -1
        return MissionEnergies((left - landing) * factor + landing * landing_factor,
                               (left - landing) * bound + landing * landing_bound,
                               home_expected, home_bound, leg)

    @property
    def return_speed_mps(self) -> float:
        """Return the horizontal speed of the return home, m/s."""
        return self._return.speed_mps

    @property
    def progress(self) -> str:
        """Return the segment the vehicle flies, as ``k/n`` (empty without a mission)."""
        if self._tracker is None:
            return ''
        return f'{self._tracker.index + 1}/{len(self._tracker.segments)}'
