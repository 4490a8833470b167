"""
The estimator: stamped velocity and battery samples in, power and endurance out.

One :class:`Estimator` serves the live node and the offline replay (it knows nothing of
ROS: :mod:`.samples`). Per velocity sample it predicts (B5) at the (optionally
air-relative) velocity plus the dynamic terms (:mod:`.dynamic_terms`). Per battery sample
it measures the power, teaches the ratio (:mod:`.power_ratio`) or the learner
(:mod:`.learned_model`), and gives the endurance (:mod:`.endurance`): the usable energy
over :meth:`Estimator.power_estimate_w`, the learned level power over the speeds flown
lately (:mod:`.speed_mix`). Bad samples are rejected and counted by reason, never raised.
"""

import math
import sys
from typing import Dict, List, Optional, Tuple

from .air_sensors import AirSensors, DENSITY_TOLERANCE
from .airborne import in_the_air
from .battery_energy import (
    discharge_current, EnergyChain, MAVROS_UNKNOWN_CURRENT_A, MAVROS_UNKNOWN_PERCENTAGE,
    measured as _measured, POSITIVE_CURRENT_WARNING)
from .battery_tracker import PackTracker, tracker_for, with_pack
from .config import (
    build_power_model, configured_density, model_coefficients, ModelConfig, with_density)
from .diagnostics import (
    battery_stale_timeout_s, EstimatorState, Status, status as diagnostics_status)
from .dynamic_terms import DynamicTerms
from .endurance import endurance_update
from .estimator_state import estimator_state
from .learned_model import LearnedModel
from .learning import AirframeLearner, LearnedState
from .mission.follower import MissionFollower
from .mission.plan import Mission
from .optimal_speeds import optimal_speeds
from .power_model import PowerModel
from .power_ratio import RatioLearner
from .sample_checks import battery_problem, sample_problem, SampleCounts, velocity_problem
from .samples import (
    BatterySample, BatteryUpdate, GeoSample, ImuSample, PoseSample, PressureSample,
    TemperatureSample, VelocitySample, VelocityUpdate, WindSample)
from .speed_mix import SpeedMix
from .thrust import ThrustFactor

NAN = float('nan')
_INF = math.inf
_hypot = math.hypot
_isfinite = math.isfinite
#: Builds a NamedTuple from a tuple without its Python-level __new__ (the hot path).
_new_tuple = tuple.__new__


class Estimator:
    """Power prediction, measurement and endurance from stamped samples."""

    def __init__(self, config: ModelConfig, *, predict: bool = True) -> None:
        """
        Start with no samples; see :meth:`reconfigure` for ``config``.

        :param predict: False keeps validation, frames, signs and measured power but skips
            the model, the ratio and the endurance (predicted power and times are NaN):
            what reading flights for a fit needs, at less cost.
        """
        self._predict = predict
        self._counts = SampleCounts()
        self._last_velocity_stamp = -_INF
        self._last_update: Optional[VelocityUpdate] = None
        self._velocity_accepted = 0
        self._velocity_received = NAN
        self._velocity_last_rejected = False
        self._interval_power_sum = 0.0
        self._interval_count = 0
        self._outside_domain, self._generation = 0, 0
        self._wind: Optional[WindSample] = None
        self._ground_xy = (0.0, 0.0)
        self._battery_received = NAN
        self._battery_last_rejected = False
        self._last_battery: Optional[BatteryUpdate] = None
        self._reported_time_remaining_s = NAN
        self.energy = EnergyChain()
        self.ratio = RatioLearner()
        self._learned = LearnedModel()
        self._speeds: Optional[SpeedMix] = None
        self._air = AirSensors()
        self._dynamic = DynamicTerms()
        self._thrust = ThrustFactor()
        self._sign_warned = False
        self.warnings: List[str] = []
        self._mission = MissionFollower(config, predict=predict)
        self._pack: Optional[PackTracker] = None
        self._reserve_rule_j, self._cutoff_applied = NAN, False
        self.reconfigure(config)

    # --- configuration ----------------------------------------------------------------

    def reconfigure(self, config: ModelConfig) -> None:
        """
        Adopt a new configuration (model and settings); samples and counts are kept.

        The history of the dynamic terms (kinetic energy, power lead) restarts.
        """
        self.config, self.settings = config, config.estimator
        self._generation += 1  # a velocity run computed before is computed again
        coefficients = model_coefficients(config)
        self._coefficients = coefficients
        self.model = build_power_model(config, coefficients=coefficients)
        self._learned.reconfigure(config, self.model, coefficients, latest=self._last_update)
        self._learning = config.learning.enabled
        model = self.model
        self._power = model.power
        self._forward_optimum = optimal_speeds(
            lambda v: model.power_array(v, 0.0)[0], config.airframe.max_forward_speed_mps)
        self._hover_power = self.model.hover_power_w
        self._dynamic.reconfigure(config.model,
                                  config.airframe.mass_kg + config.airframe.payload_kg)
        self._thrust.reconfigure(
            exponent=config.model.thrust_exponent, gravity_mps2=config.airframe.gravity_mps2,
            time_constant_s=config.model.specific_force_time_constant_s)
        # Finite, so that the fast check of add_velocity rejects an infinite speed.
        self._max_speed2 = min(self.settings.max_speed_mps ** 2, sys.float_info.max)
        tau = self.settings.endurance_speed_time_constant_s
        top = config.airframe.max_forward_speed_mps
        if tau <= 0.0:  # the latest speed alone: no mix to keep
            self._speeds = None
        elif self._speeds is None or \
                (self._speeds.time_constant_s, self._speeds.top_mps) != (tau, top):
            self._speeds = SpeedMix(tau, top)
        self._up_sign = 1.0 if self.settings.velocity_frame == 'enu' else -1.0
        self._mission.reconfigure(config)
        circuit = config.battery.circuit()
        if circuit is None:
            self._pack = None
        elif self._pack is None or self._pack.configured != circuit:
            # A new circuit starts its tracker again, from the next sample's voltage.
            self._pack = tracker_for(circuit)

    # --- velocity ---------------------------------------------------------------------

    def add_velocity(self, sample: VelocitySample) -> Optional[VelocityUpdate]:
        """Predict the power at a velocity; return None (and count why) if rejected."""
        # The hot path of the node and of replay (one call per velocity message): one
        # chained comparison accepts a good sample (NaN and infinities fail it), settings
        # are read from attributes cached by reconfigure().
        stamp, x, y, z, received = sample
        up = z * self._up_sign
        speed2 = x * x + y * y + up * up
        if not (self._last_velocity_stamp < stamp < _INF and stamp > 0.0
                and speed2 <= self._max_speed2):
            self._reject_velocity(stamp, x, y, up, speed2, self._last_velocity_stamp)
            return None
        ground_horizontal = _hypot(x, y)
        air_horizontal, air_up = ground_horizontal, up
        wind = self._wind
        if wind is not None and self.settings.use_wind and \
                abs(stamp - wind.stamp_s) <= self.settings.stale_timeout_s:
            air_horizontal = _hypot(x - wind.x, y - wind.y)
            air_up = up - wind.z * self._up_sign
        if not self._predict:
            power, inside = NAN, True
            steady = NAN
        else:
            steady, inside = self._power(air_horizontal, air_up)
            power = (self._dynamic.power(stamp, x, y, up, steady) if self._dynamic.active
                     else steady)
            if not inside:
                self._outside_domain += 1
        update = _new_tuple(VelocityUpdate, (power, ground_horizontal, up, inside,
                                             air_horizontal, air_up, steady, x, y))
        if self._speeds is not None:
            self._speeds.add(stamp, air_horizontal)
        self._last_velocity_stamp = stamp
        self._last_update = update
        self._ground_xy = (x, y)
        self._velocity_received = received if _isfinite(received) else stamp
        self._velocity_last_rejected = False
        self._interval_power_sum += power
        self._interval_count += 1
        self._velocity_accepted += 1
        return update

    def _reject_velocity(self, stamp: float, x: float, y: float, up: float,
                         speed2: float, last_stamp: float) -> None:
        """Count a sample that failed the fast check, after ``last_stamp``, by its problem."""
        self._counts.reject('velocity', velocity_problem(
            stamp, (x, y, up), speed2 > self._max_speed2, last_stamp))
        self._velocity_last_rejected = True

    # --- learning ---------------------------------------------------------------------

    def set_learned(self, state: LearnedState) -> None:
        """
        Start the flight's learning from a learned state (``learning.initial_file``).

        What an earlier flight learned starts this one as :func:`.learning.next_flight`
        says: only what it tells of the airframe, not of that flight.
        """
        self._learned.start_from(state)

    @property
    def learner(self) -> AirframeLearner:
        """Return the airframe's in-flight Kalman filter (:mod:`.learning`)."""
        return self._learned.learner

    def learned_state(self, *, learned_on: Optional[str] = None) -> LearnedState:
        """Return what has been learned (``learned_on``: the time to stamp it with)."""
        return self.learner.state(learned_on=learned_on)

    def learned_wind_enu(self) -> Tuple[float, float]:
        """Return the wind learned in flight, (east, north) m/s; NaN where not known."""
        x, y = self._learned.wind_estimate()
        return (x, y) if self._up_sign > 0.0 else (y, x)

    def adapted_model(self) -> PowerModel:
        """Return the learned model: the loaded one with what has been learned so far."""
        return self._learned.adapted()

    def _endurance_ratio(self) -> float:
        """Return the measured/predicted ratio the endurance applies (1 while learning)."""
        return 1.0 if self._learning else self.ratio.ratio

    # --- air density ------------------------------------------------------------------

    def add_static_pressure(self, sample: PressureSample) -> bool:
        """Store the static pressure (Pa); return False (and count why) if rejected."""
        return self._air_sample('static_pressure', self._air.take_pressure(sample))

    def add_temperature(self, sample: TemperatureSample) -> bool:
        """Store the air temperature (degC); return False (and count why) if rejected."""
        return self._air_sample('temperature', self._air.take_temperature(sample))

    def _air_sample(self, topic: str, reason: str) -> bool:
        if not self._counted(topic, reason):
            return False
        # Fly the models in the sensed air (environment.density_source auto).
        density = self._air.density(self.config.environment, self.settings.stale_timeout_s)
        if density is not None and \
                abs(density / self.config.air_density_kgpm3 - 1.0) > DENSITY_TOLERANCE:
            self.reconfigure(with_density(self.config, density))
        return True

    def _check_density_fresh(self, stamp_s: float) -> None:
        """Go back to the file's density when the air sensors fall silent."""
        if self._air.fell_silent(stamp_s, self.settings.stale_timeout_s):
            density = configured_density(self.config.environment, self.config.airframe)
            if density != self.config.air_density_kgpm3:
                self.reconfigure(with_density(self.config, density))

    @property
    def density_source(self) -> str:
        """Return where the models' air density comes from now."""
        return self._air.source(self.config.environment)

    # --- wind -------------------------------------------------------------------------

    def add_wind(self, sample: WindSample) -> bool:
        """Store a wind estimate; return False (and count why) if rejected."""
        last = self._wind.stamp_s if self._wind is not None else -_INF
        too_fast = math.hypot(sample.x, sample.y, sample.z) > self.settings.max_speed_mps
        reason = sample_problem(sample.stamp_s, (sample.x, sample.y, sample.z),
                                'absurd_speed' if too_fast else '', sample.stamp_s <= last)
        if not self._counted('wind', reason):
            return False
        self._wind = sample
        return True

    def add_imu(self, sample: ImuSample) -> bool:
        """Take an accelerometer sample (:mod:`.thrust`); False (and counted) if rejected."""
        return self._counted('imu', self._thrust.add(sample))

    # --- position and mission ---------------------------------------------------------

    def _counted(self, topic: str, reason: str) -> bool:
        """Count a sample as accepted or rejected by its reason; return whether accepted."""
        if reason:
            self._counts.reject(topic, reason)
            return False
        self._counts.accepted[topic] += 1
        return True

    def add_pose(self, sample: PoseSample) -> bool:
        """Store the local position (the velocity's world frame); False if rejected."""
        return self._counted('pose', self._mission.take_pose(sample, ned=self._up_sign < 0.0))

    def add_global(self, sample: GeoSample) -> bool:
        """Place the plan in the local frame from a geodetic fix; False if rejected."""
        return self._counted('global_position', self._mission.take_global(
            sample, stale_timeout_s=self.settings.stale_timeout_s))

    def set_mission(self, mission: Optional[Mission], *,
                    start: Optional[Tuple[float, float, float]] = None) -> None:
        """Follow a mission (None: none); ``start``: the position of a path in the air."""
        self._mission.set_mission(mission, start=start)

    @property
    def mission_follower(self) -> MissionFollower:
        """Return the mission section (whose tables the node builds apart: ``deferred``)."""
        return self._mission

    def count_rejected(self, topic: str, reason: str) -> None:
        """Count a message an adapter refused (a mission path with a NaN, say)."""
        self._counts.reject(topic, reason)

    def count_accepted(self, topic: str) -> None:
        """Count a message an adapter took (a mission path)."""
        self._counts.accepted[topic] = self._counts.accepted.get(topic, 0) + 1

    @property
    def position(self) -> Optional[Tuple[float, float, float]]:
        """Return the latest local (east, north, up) position, or None."""
        return self._mission.position

    @property
    def mission_progress(self) -> str:
        """Return the segment of the mission the vehicle flies (``k/n``; '' without one)."""
        return self._mission.progress

    def _mission_energies(self, stamp_s: float, update: BatteryUpdate) -> BatteryUpdate:
        latest, (x, y) = self._fresh_velocity(stamp_s), self._ground_xy
        velocity = ((x, y) if self._up_sign > 0.0 else (y, x)) if latest else (0.0, 0.0)
        return self._mission.energies(
            update, stamp_s, stale_timeout_s=self.settings.stale_timeout_s, velocity=velocity,
            vertical_mps=latest.vertical_speed_mps if latest else 0.0,
            ratio=self._endurance_ratio(), consumed_j=self.energy.consumed_j,
            usable_j=self.energy.usable_j, wind=self._wind if self.settings.use_wind else None,
            learned_wind=self._learned.wind_estimate(),
            scales=self._learned.scales if self._learning else None, ned=self._up_sign < 0.0)

    # --- battery ----------------------------------------------------------------------

    def discharge_current(self, current_a: float) -> float:
        """Return the discharge current (positive while discharging) per ``current_sign``."""
        mode = self.settings.current_sign
        if mode == 'auto' and current_a > 0.0 and not self._sign_warned:
            self._sign_warned = True
            self.warnings.append(POSITIVE_CURRENT_WARNING)
        return discharge_current(current_a, mode)

    def add_battery(self, sample: BatterySample) -> Optional[BatteryUpdate]:
        """Measure power and update endurance; return None (and count why) if rejected."""
        reason = battery_problem(sample, self.settings, self.energy.stamp_s)
        if reason:
            self._counts.reject('battery', reason)
            self._battery_last_rejected = True
            return None
        s = self.settings
        current = _measured(sample.current_a, MAVROS_UNKNOWN_CURRENT_A)
        measured = (sample.voltage_v * self.discharge_current(current)
                    if math.isfinite(current) else NAN)
        self.energy.add_power(sample.stamp_s, measured, max_step_s=battery_stale_timeout_s(s))
        self._battery_received = (sample.received_s if math.isfinite(sample.received_s)
                                  else sample.stamp_s)
        self._battery_last_rejected = False
        self._counts.accepted['battery'] += 1
        self._reported_time_remaining_s = sample.reported_time_remaining_s
        if not self._predict:
            return BatteryUpdate(measured, NAN, NAN, 'prediction off')
        if self._air.sensed:
            self._check_density_fresh(sample.stamp_s)
        latest = self._fresh_velocity(sample.stamp_s)
        predicted = self._update_ratio(sample.stamp_s, measured, latest)
        adapted = NAN
        if latest is not None:
            adapted = self._learned.learn(
                sample.stamp_s, measured, latest, teach=self._learning,
                airborne=in_the_air(measured, predicted),
                max_dynamic_fraction=self.config.learning.max_dynamic_fraction,
                thrust=self._thrust.factor(sample.stamp_s, s.stale_timeout_s))
        self.energy.update(sample, self.config.battery)
        self._reserve_rule_j = self.energy.usable_j
        pack = self._pack
        if pack is not None:
            pack.update(sample.stamp_s, sample.voltage_v, measured / sample.voltage_v,
                        _measured(sample.percentage, MAVROS_UNKNOWN_PERCENTAGE),
                        sample.capacity_ah)
        update = self._endurance(measured, latest, adapted)
        if self._mission.pose is not None:
            update = self._mission_energies(sample.stamp_s, update)
        if pack is not None:
            update = with_pack(update, pack, lambda: self._learned.level_power(0.0)
                               * self._endurance_ratio())
        self._last_battery = update
        return update

    def usable_energy_rule(self) -> str:
        """Return the rule of the usable energy: ``cutoff_voltage`` or ``reserve_fraction``."""
        return 'cutoff_voltage' if self._cutoff_applied else 'reserve_fraction'

    def _fresh_velocity(self, stamp_s: float) -> Optional[VelocityUpdate]:
        update = self._last_update
        stale = abs(stamp_s - self._last_velocity_stamp) > self.settings.stale_timeout_s
        return None if update is None or stale else update

    def _update_ratio(self, stamp_s: float, measured: float,
                      latest: Optional[VelocityUpdate]) -> float:
        """Teach the ratio; return the mean prediction over the sample's interval."""
        if self._interval_count:
            predicted = self._interval_power_sum / self._interval_count
        else:
            predicted = latest.predicted_power_w if latest is not None else NAN
        self._interval_power_sum, self._interval_count = 0.0, 0
        if latest is None:
            self.ratio.undefined()
            return predicted
        self.ratio.update(stamp_s, measured, predicted, latest.steady_power_w,
                          latest.vertical_speed_mps, self.settings)
        return predicted

    def power_estimate_w(self) -> float:
        """
        Return the power the endurance uses: level flight at the speeds flown lately.

        That is the learned model's steady power with no vertical speed, averaged over the
        horizontal (air) speeds of about the last
        ``estimator.endurance_speed_time_constant_s`` (:mod:`.speed_mix`; 0: at the latest
        speed), times the smoothed ratio when learning is off. A climb or a descent ends
        with the altitude it is bounded by, and a turn or a stop with the speeds around
        it, so "time remaining" means flying on, level, as the vehicle has flown lately.
        """
        if self._last_update is None:
            return NAN
        speeds = self._speeds
        if speeds is None or not self._predict:
            return self._level_power(self._last_update) * self._endurance_ratio()
        return self._learned.mean_level_power(speeds) * self._endurance_ratio()

    def _level_power(self, update: VelocityUpdate) -> float:
        """Return the learned model's power of level flight at the horizontal speed."""
        if not self._predict:
            return NAN
        return self._learned.level_power(update.air_horizontal_speed_mps)

    def _endurance(self, measured: float, latest: Optional[VelocityUpdate],
                   adapted_power_w: float) -> BatteryUpdate:
        if latest is None:
            return BatteryUpdate(measured, NAN, NAN, 'no velocity received'
                                 if self._last_update is None else 'velocity stale')
        # The one consumption rate: the node, the replay and the benchmarks all read it
        # from this update.
        power = self.power_estimate_w()
        # The cutoff rule (docs/battery.md); the reserve rule without a pack or a power.
        cutoff = (self._pack.usable_j(power, self.config.battery.reserve_time_s)
                  if self._pack is not None else NAN)
        self._cutoff_applied = math.isfinite(cutoff)
        if self._cutoff_applied:
            self.energy.usable_j = cutoff
        return endurance_update(measured, self.energy.usable_j, power,
                                latest.horizontal_speed_mps,
                                adapted_power_w=adapted_power_w)

    # --- diagnostics ------------------------------------------------------------------

    def state(self) -> EstimatorState:
        """Return what the diagnostics read of the estimator now (:mod:`.estimator_state`)."""
        return estimator_state(self)

    def status(self, now_s: float) -> Status:
        """Return the diagnostics status at ``now_s`` (the consumer's clock, seconds)."""
        return diagnostics_status(self.state(), self.settings, now_s)

    @property
    def latest_velocity(self) -> Optional[VelocityUpdate]:
        """Return the update of the last accepted velocity sample, or None."""
        return self._last_update

    def rejected_counts(self) -> Dict[str, int]:
        """Return the rejected messages by ``topic.reason``."""
        return dict(self._counts.rejected)

    def accepted_counts(self) -> Dict[str, int]:
        """Return the accepted messages by topic."""
        return dict(self._counts.accepted, velocity=self._velocity_accepted)
