"""
The estimator: stamped velocity and battery samples in, power and endurance out.

One :class:`Estimator` serves the live node and the offline replay, so that a bag
replayed gives what the node gave live. It knows nothing of ROS: the adapters turn
messages into :class:`VelocitySample`, :class:`BatterySample` and :class:`WindSample`.

Per velocity sample it predicts the power of the generic model (B5) at the (optionally
air-relative) velocity, plus the dynamic terms beyond the paper. Per battery sample it
measures power (voltage x discharge current), updates a smoothed ratio of measured to
predicted power (in steady level flight only), and computes

    time remaining = usable energy / (level power at the horizontal speed now x ratio),
    range remaining = time remaining x ground speed.

The level power is the model's steady power at the current horizontal speed with no
vertical speed and without the dynamic terms: a climb, a descent or an acceleration
ends, the horizontal speed is what the vehicle holds.

Bad samples are rejected and counted by reason, never raised.
"""

from collections import deque
from dataclasses import dataclass, field
import math
import sys
from typing import Deque, Dict, List, NamedTuple, Optional, Tuple

from .airborne import in_the_air
from .config import build_power_model, ModelConfig
from .energy import optimal_speeds

NAN = float('nan')
_INF = math.inf
_hypot = math.hypot
_isfinite = math.isfinite
#: Builds a NamedTuple from a tuple without its Python-level __new__ (the hot path).
_new_tuple = tuple.__new__

#: mavros publishes this current (A) when the current is unknown.
MAVROS_UNKNOWN_CURRENT_A = 0.01
#: mavros publishes this percentage when the remaining charge is unknown.
MAVROS_UNKNOWN_PERCENTAGE = -0.01
_SENTINEL_TOLERANCE = 1e-6


class VelocitySample(NamedTuple):
    """
    A velocity measurement in the world frame of ``velocity_frame`` (ENU or NED).

    :ivar stamp_s: header stamp, in seconds.
    :ivar x: first world axis component, m/s (east in ENU, north in NED).
    :ivar y: second world axis component, m/s.
    :ivar z: third component, m/s (up in ENU, down in NED).
    :ivar received_s: arrival time on the consumer's clock; NaN means the stamp.
    """

    stamp_s: float
    x: float
    y: float
    z: float
    received_s: float = NAN


class WindSample(NamedTuple):
    """A wind (air mass velocity) estimate in the same world frame, m/s."""

    stamp_s: float
    x: float
    y: float
    z: float
    received_s: float = NAN


class BatterySample(NamedTuple):
    """
    A battery measurement; NaN fields are unmeasured (sensor_msgs/BatteryState).

    :ivar stamp_s: header stamp, in seconds.
    :ivar voltage_v: pack voltage, required.
    :ivar current_a: current, sign as ``current_sign`` says.
    :ivar charge_ah: remaining charge; 0 counts only when a capacity is given too (many
        drivers leave the message's default 0 for unmeasured).
    :ivar capacity_ah: capacity of the full pack now.
    :ivar design_capacity_ah: design capacity of the pack.
    :ivar percentage: state of charge, 0 to 1.
    :ivar received_s: arrival time on the consumer's clock; NaN means the stamp.
    """

    stamp_s: float
    voltage_v: float
    current_a: float = NAN
    charge_ah: float = NAN
    capacity_ah: float = NAN
    design_capacity_ah: float = NAN
    percentage: float = NAN
    received_s: float = NAN


class VelocityUpdate(NamedTuple):
    """
    The result of an accepted velocity sample.

    :ivar predicted_power_w: the model's power at this velocity.
    :ivar horizontal_speed_mps: ground speed, horizontal.
    :ivar vertical_speed_mps: vertical speed, up positive.
    :ivar inside_model_domain: false for a descent beyond the model's validity (the
        power is then that at the fastest valid descent).
    :ivar air_horizontal_speed_mps: horizontal speed the model saw (air-relative with
        ``use_wind``, else the ground speed).
    :ivar air_vertical_speed_mps: vertical speed the model saw.
    :ivar steady_power_w: the model's power at this velocity without the dynamic terms
        (kinetic energy, power lead): what holding this velocity costs, which the
        endurance uses.
    """

    predicted_power_w: float
    horizontal_speed_mps: float
    vertical_speed_mps: float
    inside_model_domain: bool
    air_horizontal_speed_mps: float = math.nan
    air_vertical_speed_mps: float = math.nan
    steady_power_w: float = math.nan


class BatteryUpdate(NamedTuple):
    """
    The result of an accepted battery sample.

    :ivar measured_power_w: voltage x discharge current; NaN if the current is unknown.
    :ivar time_remaining_s: usable energy over the power estimate; NaN when undefined.
    :ivar range_remaining_m: time remaining x ground speed; NaN when undefined.
    :ivar reason: why the endurance is NaN, or ``''``.
    """

    measured_power_w: float
    time_remaining_s: float
    range_remaining_m: float
    reason: str = ''


@dataclass(frozen=True)
class Status:
    """
    A diagnostics snapshot.

    :ivar level: ``OK``, ``WARN``, ``ERROR`` or ``STALE``.
    :ivar message: one line saying why.
    :ivar values: key-values, formatted as text.
    """

    level: str
    message: str
    values: Dict[str, str]


@dataclass
class _Counts:
    # Accepted velocity samples are counted by the estimator itself (its hot path).
    accepted: Dict[str, int] = field(default_factory=lambda: {
        'velocity': 0, 'battery': 0, 'wind': 0})
    rejected: Dict[str, int] = field(default_factory=dict)

    def reject(self, topic: str, reason: str) -> None:
        key = f'{topic}.{reason}'
        self.rejected[key] = self.rejected.get(key, 0) + 1

    def total_rejected(self, topic: str) -> int:
        return sum(n for key, n in self.rejected.items() if key.startswith(topic + '.'))


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _fmt(value: float, digits: int = 3) -> str:
    return 'nan' if not math.isfinite(value) else f'{value:.{digits}f}'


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
        self._counts = _Counts()
        self._last_velocity_stamp = -_INF
        self._last_update: Optional[VelocityUpdate] = None
        self._velocity_accepted = 0
        self._velocity_received = NAN
        self._velocity_last_rejected = False
        self._interval_power_sum = 0.0
        self._interval_count = 0
        self._outside_domain = 0
        self._wind: Optional[WindSample] = None
        self._battery_stamp = NAN
        self._battery_received = NAN
        self._battery_last_rejected = False
        self._last_battery: Optional[BatteryUpdate] = None
        self._measured_power = NAN
        self._instant_ratio = NAN
        self._ratio = 1.0
        self._ratio_stamp = NAN
        self._ratio_samples = 0
        self._ratio_air_s = 0.0
        self._consumed_j = 0.0
        self._counting_ok = True
        self._energy_j = NAN
        self._usable_j = NAN
        self._full_j = NAN
        self._energy_source = 'none'
        self._known_energy: Optional[Tuple[float, float]] = None
        self._history: Deque[Tuple[float, float, float, float, float]] = deque()
        self._sign_warned = False
        self.warnings: List[str] = []
        self.reconfigure(config)

    # --- configuration ----------------------------------------------------------------

    def reconfigure(self, config: ModelConfig) -> None:
        """
        Adopt a new configuration (model and settings); samples and counts are kept.

        The history of the dynamic terms (kinetic energy, power lead) restarts.
        """
        self.config = config
        self.settings = config.estimator
        self.model = build_power_model(config)
        model = self.model
        self._power = model.power
        self._forward_optimum = optimal_speeds(
            lambda v: model.power_array(v, 0.0)[0], config.airframe.max_forward_speed_mps)
        self._hover_power = self.model.hover_power_w
        self._kinetic_gain = float(config.values.get('model.kinetic_energy_gain', 0.0))
        self._acceleration_window_s = float(config.values.get('model.acceleration_window_s',
                                                              1.0))
        self._lead_s = float(config.values['model.power_lead_s'])
        self._dynamic = self._kinetic_gain > 0.0 or self._lead_s > 0.0
        self._mass_kg = config.airframe.mass_kg + config.airframe.payload_kg
        # Finite, so that the fast check of add_velocity rejects an infinite speed.
        self._max_speed2 = min(self.settings.max_speed_mps ** 2, sys.float_info.max)
        self._up_sign = 1.0 if self.settings.velocity_frame == 'enu' else -1.0
        # The powers in the history belong to the old model: a new one (another payload,
        # say) would otherwise read as a jump in dP/dt for the power lead.
        self._history.clear()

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
            self._reject_velocity(stamp, x, y, up, speed2)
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
            power = self._dynamic_power(stamp, x, y, up, steady) if self._dynamic else steady
            if not inside:
                self._outside_domain += 1
        update = _new_tuple(VelocityUpdate, (power, ground_horizontal, up, inside,
                                             air_horizontal, air_up, steady))
        self._last_velocity_stamp = stamp
        self._last_update = update
        self._velocity_received = received if _isfinite(received) else stamp
        self._velocity_last_rejected = False
        self._interval_power_sum += power
        self._interval_count += 1
        self._velocity_accepted += 1
        return update

    def _reject_velocity(self, stamp: float, x: float, y: float, up: float,
                         speed2: float) -> None:
        """Count a velocity sample that failed the fast check, by its first problem."""
        if not _finite(stamp, x, y, up):
            reason = 'non_finite'
        elif stamp <= 0.0:
            reason = 'zero_stamp'
        elif speed2 > self._max_speed2:
            reason = 'absurd_speed'
        else:
            reason = ('duplicate_stamp' if stamp == self._last_velocity_stamp
                      else 'out_of_order')
        self._counts.reject('velocity', reason)
        self._velocity_last_rejected = True

    def _dynamic_power(self, stamp_s: float, x: float, y: float, up: float,
                       steady_w: float) -> float:
        """
        Return the steady power plus the terms beyond the paper that need the past.

        Both use a backward difference between this velocity sample and the oldest one
        within ``model.acceleration_window_s`` (nothing for the first sample):

        - the rate of change of kinetic energy, ``model.kinetic_energy_gain`` x m a.v;
        - the power lead: the electrical power leads the velocity estimate (thrust and
          attitude change first, the velocity follows, and flight controllers filter
          their velocity), so the prediction is advanced by ``model.power_lead_s`` x
          dP/dt, the slope of the prediction over the same window.
        """
        history = self._history
        window = self._acceleration_window_s
        # Keep, as the first entry, the newest sample at least a window old.
        while len(history) > 1 and history[1][0] <= stamp_s - window:
            history.popleft()
        if history:
            t0, x0, y0, z0, p0 = history[0]
            dt = stamp_s - t0
        else:
            dt = 0.0
        if dt > 0.0:
            a_dot_v = ((x - x0) * x + (y - y0) * y + (up - z0) * up) / dt
            power = steady_w + self._kinetic_gain * self._mass_kg * a_dot_v
            history.append((stamp_s, x, y, up, power))
            return power + self._lead_s * (power - p0) / dt
        history.append((stamp_s, x, y, up, steady_w))
        return steady_w

    # --- wind -------------------------------------------------------------------------

    def add_wind(self, sample: WindSample) -> bool:
        """Store a wind estimate; return False (and count why) if rejected."""
        reason = ''
        if not _finite(sample.stamp_s, sample.x, sample.y, sample.z):
            reason = 'non_finite'
        elif sample.stamp_s <= 0.0:
            reason = 'zero_stamp'
        elif math.hypot(sample.x, sample.y, sample.z) > self.settings.max_speed_mps:
            reason = 'absurd_speed'
        elif self._wind is not None and sample.stamp_s <= self._wind.stamp_s:
            reason = 'out_of_order'
        if reason:
            self._counts.reject('wind', reason)
            return False
        self._wind = sample
        self._counts.accepted['wind'] += 1
        return True

    # --- battery ----------------------------------------------------------------------

    def discharge_current(self, current_a: float) -> float:
        """Return the discharge current (positive while discharging) per ``current_sign``."""
        mode = self.settings.current_sign
        if mode == 'ros':
            return -current_a
        if mode == 'positive_discharge':
            return current_a
        if current_a > 0.0 and not self._sign_warned:
            self._sign_warned = True
            self.warnings.append('battery current is positive, which ROS BatteryState '
                                 'uses for charging; taking its magnitude as discharge '
                                 '(set current_sign to silence this)')
        return abs(current_a)

    def _battery_problem(self, sample: BatterySample) -> str:
        # NaN is "unmeasured" in the optional fields; infinities are not.
        isinf = math.isinf
        if not math.isfinite(sample.stamp_s) or isinf(sample.current_a) or \
                isinf(sample.charge_ah) or isinf(sample.capacity_ah) or \
                isinf(sample.design_capacity_ah) or isinf(sample.percentage):
            return 'non_finite'
        if sample.stamp_s <= 0.0:
            return 'zero_stamp'
        if not math.isfinite(sample.voltage_v):
            return 'non_finite'
        if sample.voltage_v <= 0.0:
            return 'non_positive_voltage'
        if sample.voltage_v > self.settings.max_voltage_v:
            return 'absurd_voltage'
        if abs(sample.current_a) > self.settings.max_current_a:
            return 'absurd_current'
        percentage = sample.percentage
        if math.isfinite(percentage) and \
                abs(percentage - MAVROS_UNKNOWN_PERCENTAGE) > _SENTINEL_TOLERANCE and \
                not 0.0 <= percentage <= 1.0:
            return 'percentage_out_of_range'
        if sample.charge_ah < 0.0 or sample.capacity_ah < 0.0 or \
                sample.design_capacity_ah < 0.0:
            return 'negative_charge'
        if math.isfinite(self._battery_stamp):
            if sample.stamp_s == self._battery_stamp:
                return 'duplicate_stamp'
            if sample.stamp_s < self._battery_stamp:
                return 'out_of_order'
        return ''

    @staticmethod
    def _measured(value: float, sentinel: float) -> float:
        if not math.isfinite(value) or abs(value - sentinel) <= _SENTINEL_TOLERANCE:
            return NAN
        return value

    def add_battery(self, sample: BatterySample) -> Optional[BatteryUpdate]:
        """Measure power and update endurance; return None (and count why) if rejected."""
        reason = self._battery_problem(sample)
        if reason:
            self._counts.reject('battery', reason)
            self._battery_last_rejected = True
            return None
        s = self.settings
        current = self._measured(sample.current_a, MAVROS_UNKNOWN_CURRENT_A)
        measured = (sample.voltage_v * self.discharge_current(current)
                    if math.isfinite(current) else NAN)
        previous_stamp, previous_power = self._battery_stamp, self._measured_power
        if math.isfinite(previous_stamp):
            dt = min(sample.stamp_s - previous_stamp, s.stale_timeout_s)
            # Trapezoid; across a sample without current, hold the known power.
            if _isfinite(measured):
                self._consumed_j += (0.5 * (measured + previous_power)
                                     if _isfinite(previous_power) else measured) * dt
            elif _isfinite(previous_power):
                self._consumed_j += previous_power * dt
            else:
                self._counting_ok = False
        self._battery_stamp = sample.stamp_s
        self._battery_received = (sample.received_s if math.isfinite(sample.received_s)
                                  else sample.stamp_s)
        self._battery_last_rejected = False
        self._measured_power = measured
        if math.isfinite(measured):
            self._counting_ok = True
        self._counts.accepted['battery'] += 1
        if not self._predict:
            return BatteryUpdate(measured, NAN, NAN, 'prediction off')
        latest = self._fresh_velocity(sample.stamp_s)
        self._update_ratio(sample.stamp_s, measured, latest)
        self._update_energy(sample)
        update = self._endurance(measured, latest)
        self._last_battery = update
        return update

    def _fresh_velocity(self, stamp_s: float) -> Optional[VelocityUpdate]:
        update = self._last_update
        if update is None or \
                abs(stamp_s - self._last_velocity_stamp) > self.settings.stale_timeout_s:
            return None
        return update

    def _update_ratio(self, stamp_s: float, measured: float,
                      latest: Optional[VelocityUpdate]) -> None:
        if self._interval_count:
            predicted = self._interval_power_sum / self._interval_count
        else:
            predicted = latest.predicted_power_w if latest is not None else NAN
        self._interval_power_sum, self._interval_count = 0.0, 0
        if latest is None or not math.isfinite(measured) or not predicted > 0.0:
            self._instant_ratio = NAN
            return
        s = self.settings
        self._instant_ratio = measured / predicted
        dt = max(stamp_s - self._ratio_stamp, 0.0) if math.isfinite(self._ratio_stamp) else 0.0
        self._ratio_stamp = stamp_s
        if not in_the_air(measured, predicted):
            # On the ground (motors idle or off) the ratio says nothing about flight: keep it.
            return
        steady = latest.steady_power_w
        if abs(latest.vertical_speed_mps) > s.ratio_max_vertical_speed_mps or \
                abs(predicted - steady) > s.ratio_max_dynamic_fraction * steady:
            # Climbs, descents and accelerations pass; the ratio is there for the slow
            # mismatch of model and airframe (battery, air, payload), which steady level
            # flight shows best.
            return
        clamped = min(max(self._instant_ratio, s.ratio_min), s.ratio_max)
        # Exponential smoothing over the time it learns; until a time constant of that has
        # passed, the plain mean of the ratios so far (so the first one is taken as is, and
        # no single early sample weighs for a whole time constant).
        self._ratio_air_s += dt
        if self._ratio_samples == 0:
            alpha = 1.0
        else:
            alpha = max(1.0 - math.exp(-dt / s.ratio_time_constant_s),
                        1.0 / (self._ratio_samples + 1.0)
                        if self._ratio_air_s < s.ratio_time_constant_s else 0.0)
        self._ratio_samples += 1
        self._ratio += alpha * (clamped - self._ratio)

    def _update_energy(self, sample: BatterySample) -> None:
        s = self.settings
        percentage = self._measured(sample.percentage, MAVROS_UNKNOWN_PERCENTAGE)
        capacity = sample.capacity_ah
        if not (math.isfinite(capacity) and capacity > 0.0):
            capacity = sample.design_capacity_ah
            if not (math.isfinite(capacity) and capacity > 0.0):
                capacity = NAN
        voltage = s.battery_nominal_voltage_v or sample.voltage_v
        configured = s.battery_energy_wh * 3600.0
        full = capacity * voltage * 3600.0 if math.isfinite(capacity) else (
            configured if configured > 0.0 else NAN)
        # A charge of 0 next to no capacity is a driver's unset default, not an empty pack.
        charge_known = math.isfinite(sample.charge_ah) and (
            sample.charge_ah > 0.0 or math.isfinite(capacity))
        if charge_known:
            energy, source = sample.charge_ah * sample.voltage_v * 3600.0, 'charge'
        elif math.isfinite(percentage) and math.isfinite(capacity):
            energy, source = percentage * capacity * voltage * 3600.0, 'percentage_capacity'
        elif math.isfinite(percentage) and configured > 0.0:
            energy, source, full = percentage * configured, 'percentage_configured', configured
        elif self._known_energy is not None and self._counting_ok:
            # Count on from the last energy the battery reported, not from full.
            known_j, consumed_then = self._known_energy
            energy, source = known_j - (self._consumed_j - consumed_then), 'counted'
        elif configured > 0.0 and self._counting_ok:
            energy = s.initial_state_of_charge * configured - self._consumed_j
            source, full = 'counted', configured
        else:
            energy, source = NAN, 'none'
        if source not in ('counted', 'none'):
            self._known_energy = (energy, self._consumed_j)
        self._energy_j, self._full_j, self._energy_source = energy, full, source
        reserve = s.reserve_fraction * full if math.isfinite(full) else 0.0
        self._usable_j = max(energy - reserve, 0.0) if math.isfinite(energy) else NAN

    def power_estimate_w(self) -> float:
        """
        Return the power the endurance uses: level flight at the latest horizontal speed.

        That is the model's steady power at the horizontal (air) speed of the latest
        velocity with no vertical speed, times the smoothed ratio. A climb or a descent
        ends with the altitude it is bounded by, and an acceleration with the speed it
        reaches, so "time remaining" means holding this horizontal speed, level.
        """
        if self._last_update is None:
            return NAN
        return self._level_power(self._last_update) * self._ratio

    def _level_power(self, update: VelocityUpdate) -> float:
        """Return the model's power of level flight at the update's horizontal speed."""
        if not self._predict:
            return NAN
        return self._power(update.air_horizontal_speed_mps, 0.0)[0]

    def _endurance(self, measured: float, latest: Optional[VelocityUpdate]) -> BatteryUpdate:
        if latest is None:
            reason = ('no velocity received' if self._last_update is None
                      else 'velocity stale')
            return BatteryUpdate(measured, NAN, NAN, reason)
        if not math.isfinite(self._usable_j):
            return BatteryUpdate(measured, NAN, NAN,
                                 'no energy information: the battery gives no charge or '
                                 'percentage and battery.energy_wh is 0')
        power = self._level_power(latest) * self._ratio
        if not (math.isfinite(power) and power > 0.0):
            return BatteryUpdate(measured, NAN, NAN, 'power estimate not positive')
        time_s = self._usable_j / power
        return BatteryUpdate(measured, time_s, time_s * latest.horizontal_speed_mps)

    # --- diagnostics ------------------------------------------------------------------

    def status(self, now_s: float) -> Status:
        """Return the diagnostics status at ``now_s`` (the consumer's clock, seconds)."""
        s = self.settings
        values = self._values()
        level, message = 'OK', 'estimating'
        problems = []
        for topic, received in (('velocity', self._velocity_received),
                                ('battery', self._battery_received)):
            if not math.isfinite(received):
                problems.append(f'no {topic} received')
            elif now_s - received > s.stale_timeout_s:
                problems.append(f'{topic} stale for {now_s - received:.1f} s')
        if problems:
            return Status('STALE', '; '.join(problems), values)
        invalid = [topic for topic, flag in (('velocity', self._velocity_last_rejected),
                                             ('battery', self._battery_last_rejected)) if flag]
        if invalid:
            return Status('ERROR', f'last {" and ".join(invalid)} message invalid '
                          '(see rejected counts)', values)
        battery = self._last_battery
        if battery is not None and battery.reason:
            return Status('ERROR', f'time remaining undefined: {battery.reason}', values)
        warnings = []
        predicted = self._last_update.predicted_power_w if self._last_update else NAN
        residual = self._measured_power - predicted
        if math.isfinite(residual) and predicted > 0.0 and \
                abs(residual) > s.residual_warn_fraction * predicted:
            warnings.append(f'measured power differs from predicted by '
                            f'{100.0 * residual / predicted:+.0f} %')
        if battery is not None and math.isfinite(battery.time_remaining_s) and \
                battery.time_remaining_s < s.time_remaining_warn_s:
            warnings.append(f'{battery.time_remaining_s:.0f} s of flight time left')
        if warnings:
            level, message = 'WARN', '; '.join(warnings)
        return Status(level, message, values)

    def _values(self) -> Dict[str, str]:
        predicted = self._last_update.predicted_power_w if self._last_update else NAN
        battery = self._last_battery
        usable, ratio = self._usable_j, self._ratio
        best = self._forward_optimum
        values = {
            'predicted_power_w': _fmt(predicted, 2),
            'measured_power_w': _fmt(self._measured_power, 2),
            'residual_w': _fmt(self._measured_power - predicted, 2),
            'ratio_measured_over_predicted': _fmt(self._instant_ratio, 4),
            'power_correction_ratio': _fmt(ratio, 4),
            'power_estimate_w': _fmt(self.power_estimate_w(), 2),
            'energy_source': self._energy_source,
            'energy_remaining_wh': _fmt(self._energy_j / 3600.0, 2),
            'usable_energy_wh': _fmt(usable / 3600.0, 2),
            'state_of_energy': _fmt(self._energy_j / self._full_j
                                    if self._full_j > 0.0 else NAN, 4),
            'energy_consumed_wh': _fmt(self._consumed_j / 3600.0, 3),
            'time_remaining_s': _fmt(battery.time_remaining_s if battery else NAN, 1),
            'range_remaining_m': _fmt(battery.range_remaining_m if battery else NAN, 1),
            'time_remaining_reason': battery.reason if battery else 'no battery received',
            'hover_power_w': _fmt(self._hover_power, 2),
            'hover_endurance_s': _fmt(usable / (self._hover_power * ratio), 1),
            'best_endurance_speed_mps': _fmt(best.max_endurance_speed_mps, 2),
            'best_endurance_s': _fmt(usable / (best.max_endurance_power_w * ratio), 1),
            'best_range_speed_mps': _fmt(best.max_range_speed_mps, 2),
            'best_range_m': _fmt(usable / (best.max_range_energy_per_metre_j * ratio), 1),
            'velocity_outside_model_domain': str(self._outside_domain),
            'vertical_variant': self.config.vertical_variant,
        }
        for topic, count in self.accepted_counts().items():
            values[f'accepted.{topic}'] = str(count)
            values[f'rejected.{topic}'] = str(self._counts.total_rejected(topic))
        for key, count in sorted(self._counts.rejected.items()):
            values[f'rejected.{key}'] = str(count)
        return values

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
