"""How the airframe's autopilot flies a plan, and the plan's energy error model."""

from dataclasses import dataclass
import math
from typing import Tuple

from ..parameters import default_of


def limit_threshold_mps(limit_mps: float) -> float:
    """
    Return the speed above which a leg is above a cruise speed limit (inf: no limit, 0).

    A speed within a billionth of the limit is at it, not above: the limit over
    ``speed_fraction`` times the fraction may come back an ulp above the limit.
    """
    return limit_mps * (1.0 + 1e-9) if limit_mps > 0.0 else math.inf


@dataclass(frozen=True)
class MissionSettings:
    """
    Validated ``mission.*`` parameters; see :data:`..parameters.MISSION_PARAMETERS`.

    :ivar default_speed_mps: horizontal speed when the plan sets none.
    :ivar speed_fraction: cruise speed flown over the one commanded.
    :ivar cruise_speed_limit_mps: the fastest horizontal speed held on a leg (0 = none).
    :ivar air_speed_limit_mps: the fastest through the air, in a plan's wind (0 = none).
    :ivar climb_speed_mps: climb speed.
    :ivar descent_speed_mps: descent speed above the slow height.
    :ivar land_speed_mps: descent speed below the slow height.
    :ivar land_slow_height_m: where a landing slows down.
    :ivar land_slow_time_s: how long a landing lasts once slowed (0 = not timed).
    :ivar land_clock_weight: the clock's share of the timed landing (the rest the height's).
    :ivar plan_frame_height: whether heights in flight are read in the plan's frame.
    :ivar horizontal_acceleration_mps2: horizontal acceleration limit.
    :ivar vertical_acceleration_mps2: vertical acceleration limit.
    :ivar stop_time_s: a horizontal leg's time beyond its trapezoid, at rest at its start.
    :ivar return_speed_mps: the return's horizontal speed (0 = best range).
    :ivar return_altitude_m: the return's lowest height (0 = as it is).
    :ivar energy_error_mean: mean relative error, measured over planned less 1.
    :ivar energy_error_p95: its 95th percentile.
    :ivar limited_error_mean: the same for plans with a leg above the speed limit.
    :ivar limited_error_p95: its 95th percentile.
    :ivar return_error_mean: the return's mean relative error.
    :ivar return_error_p95: its 95th percentile.
    :ivar evidence_fraction: how fast the flight's own energy outweighs the error model.
    :ivar plan_file: the node's plan file ('' = none).
    """

    default_speed_mps: float = default_of('mission.default_speed_mps')
    speed_fraction: float = default_of('mission.speed_fraction')
    cruise_speed_limit_mps: float = default_of('mission.cruise_speed_limit_mps')
    air_speed_limit_mps: float = default_of('mission.air_speed_limit_mps')

    def error_model(self, fastest_mps: float) -> Tuple[float, float]:
        """
        Return the plan's error model (mean, 95th percentile) for its fastest leg's speed.

        A plan with a leg commanded faster than ``cruise_speed_limit_mps`` takes the
        limited plans' (``limited_error_*``), any other the plans' (``energy_error_*``).
        """
        if self.above_limit(fastest_mps):
            return self.limited_error_mean, self.limited_error_p95
        return self.energy_error_mean, self.energy_error_p95

    def above_limit(self, speed_mps: float) -> bool:
        """Return whether a horizontal speed is above ``cruise_speed_limit_mps`` (when set)."""
        return limit_threshold_mps(self.cruise_speed_limit_mps) < speed_mps

    def horizontal_limit_mps(self, speed_mps: float) -> float:
        """Return a horizontal speed within ``cruise_speed_limit_mps`` (when set)."""
        limit = self.cruise_speed_limit_mps
        return min(speed_mps, limit) if limit > 0.0 else speed_mps
    climb_speed_mps: float = default_of('mission.climb_speed_mps')
    descent_speed_mps: float = default_of('mission.descent_speed_mps')
    land_speed_mps: float = default_of('mission.land_speed_mps')
    land_slow_height_m: float = default_of('mission.land_slow_height_m')
    land_slow_time_s: float = default_of('mission.land_slow_time_s')
    land_clock_weight: float = default_of('mission.land_clock_weight')
    plan_frame_height: bool = default_of('mission.plan_frame_height')
    horizontal_acceleration_mps2: float = default_of('mission.horizontal_acceleration_mps2')
    vertical_acceleration_mps2: float = default_of('mission.vertical_acceleration_mps2')
    stop_time_s: float = default_of('mission.stop_time_s')
    return_speed_mps: float = default_of('mission.return_speed_mps')
    return_altitude_m: float = default_of('mission.return_altitude_m')
    energy_error_mean: float = default_of('mission.energy_error_mean')
    energy_error_p95: float = default_of('mission.energy_error_p95')
    limited_error_mean: float = default_of('mission.limited_error_mean')
    limited_error_p95: float = default_of('mission.limited_error_p95')
    return_error_mean: float = default_of('mission.return_error_mean')
    return_error_p95: float = default_of('mission.return_error_p95')
    evidence_fraction: float = default_of('mission.evidence_fraction')
    plan_file: str = default_of('mission.plan_file')
