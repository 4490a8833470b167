"""
The vehicle's position and the mission it follows, the estimator's mission section.

It keeps the latest local pose (in ENU whatever the velocity's frame), places the plan in
the local frame from a geodetic fix, and gives each battery sample the energies of
:class:`.monitor.MissionMonitor`: to finish the mission and to fly home, and the return
margin. The monitor's tables are built on the first pose or mission.
"""

import math
from typing import Callable, Optional, Tuple

from .energy import Wind
from .monitor import MissionEnergies, MissionMonitor
from .plan import Mission
from ..config import ModelConfig
from ..geodesy import Geodetic
from ..sample_checks import geo_problem, pose_problem
from ..samples import BatteryUpdate, GeoSample, PoseSample, WindSample

#: The learned model's power over the loaded one's at the return's speed: (legs, landing).
Scales = Callable[[float], Tuple[float, float]]


class MissionFollower:
    """
    The pose, the mission, and the energies left.

    :ivar pose: the latest accepted local position (ENU), or None.
    :ivar state: the energies of the last battery sample.
    """

    def __init__(self, config: ModelConfig, *, predict: bool = True) -> None:
        """
        Start with no pose and no mission.

        :param predict: False: no tables are ever built (reading flights for a fit).
        """
        self.config = config
        self._predict = predict
        self.pose: Optional[PoseSample] = None
        self.monitor: Optional[MissionMonitor] = None
        self.state = MissionEnergies()
        #: The wind the last energies flew through: ``measured``, ``learned``, ``none``
        #: ('' before any).
        self.wind_source = ''
        #: Whether the monitor's tables are built apart (:class:`.monitor.TablesJob`).
        self.deferred = False

    def reconfigure(self, config: ModelConfig) -> None:
        """Adopt a configuration: the tables are rebuilt, the mission kept."""
        self.config = config
        if self.monitor is not None:
            self.monitor.reconfigure(config)

    def _monitor(self) -> Optional[MissionMonitor]:
        if self.monitor is None and self._predict:
            self.monitor = MissionMonitor(self.config, deferred=self.deferred)
        return self.monitor

    def take_pose(self, sample: PoseSample, *, ned: bool) -> str:
        """Keep a local position (``ned``: x north, y east, z down); return why not, or ''."""
        reason = pose_problem(sample, self.pose.stamp_s if self.pose is not None
                              else -math.inf)
        if reason:
            return reason
        if ned:
            sample = sample._replace(x=sample.y, y=sample.x, z=-sample.z)
        self.pose = sample
        self._monitor()
        return ''

    def take_global(self, sample: GeoSample, *, stale_timeout_s: float) -> str:
        """Place the plan in the local frame from a geodetic fix; return why not, or ''."""
        reason = geo_problem(sample)
        if reason:
            return reason
        pose = self.pose
        monitor = self._monitor()
        if monitor is not None and pose is not None and \
                abs(pose.stamp_s - sample.stamp_s) <= stale_timeout_s:
            altitude = sample.altitude_m if math.isfinite(sample.altitude_m) else 0.0
            monitor.set_origin(Geodetic(sample.latitude_deg, sample.longitude_deg, altitude),
                               (pose.x, pose.y, pose.z))
        return ''

    def set_mission(self, mission: Optional[Mission], *,
                    start: Optional[Tuple[float, float, float]] = None) -> None:
        """Follow a mission (None: none); ``start``: the position of a path in the air."""
        if mission is None and self.monitor is None:
            return  # nothing to clear; the tables wait for a pose or a mission
        monitor = self._monitor()
        if monitor is not None:
            monitor.set_mission(mission, start=start)

    @property
    def position(self) -> Optional[Tuple[float, float, float]]:
        """Return the latest local (east, north, up) position, or None."""
        pose = self.pose
        return (pose.x, pose.y, pose.z) if pose is not None else None

    @property
    def progress(self) -> str:
        """Return the segment of the mission the vehicle flies (``k/n``; '' without one)."""
        return self.monitor.progress if self.monitor is not None else ''

    def energies(self, update: BatteryUpdate, stamp_s: float, *, stale_timeout_s: float,
                 velocity: Tuple[float, float], vertical_mps: float, ratio: float,
                 consumed_j: float, usable_j: float, scales: Optional[Scales] = None,
                 wind: Optional[WindSample] = None,
                 learned_wind: Tuple[float, float] = (math.nan, math.nan),
                 ned: bool = False) -> BatteryUpdate:
        """
        Return a battery sample's update with the mission's energies and the return margin.

        A fresh measured wind (within ``stale_timeout_s``) is flown through, home and on the
        rest of the mission: a headwind costs more. Without one, the wind learned in flight
        is, once it is published.

        :param velocity: the horizontal (east, north) ground velocity now.
        :param vertical_mps: the vertical ground speed now, up positive.
        :param ratio: the endurance's measured-over-predicted ratio.
        :param consumed_j: the energy the battery has given so far.
        :param usable_j: the usable energy, for the margin.
        :param scales: what was learned of the legs and the landings (None: nothing).
        :param wind: the latest measured wind (``use_wind``), in the velocity's frame.
        :param learned_wind: the wind learned in flight in that frame (NaN: not published).
        :param ned: whether that frame is north-east-down (else east-north-up).
        """
        monitor, pose = self.monitor, self.pose
        if monitor is None or pose is None or abs(stamp_s - pose.stamp_s) > stale_timeout_s:
            self.state, self.wind_source = MissionEnergies(), ''
            return update
        level, landing = scales(monitor.return_speed_mps) if scales else (1.0, 1.0)
        air = None
        (x, y), self.wind_source = learned_wind, 'learned'
        if wind is not None and abs(stamp_s - wind.stamp_s) <= stale_timeout_s:
            (x, y), self.wind_source = (wind.x, wind.y), 'measured'
        if math.isfinite(x) and math.isfinite(y):
            air = Wind(y, x) if ned else Wind(x, y)  # east, north
        else:
            self.wind_source = 'none'
        energies = monitor.energies((pose.x, pose.y, pose.z), ratio, stamp_s, consumed_j,
                                    velocity, vertical_mps=vertical_mps, model_scale=level,
                                    landing_scale=landing, wind=air)
        self.state = energies
        return update._replace(mission_energy_remaining_j=energies.remaining_j,
                               return_energy_j=energies.return_j,
                               return_margin_j=usable_j - energies.return_bound_j,
                               mission_leg=energies.leg)
