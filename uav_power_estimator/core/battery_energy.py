"""
The energy chain: what the battery has left, from whatever the battery reports.

One home for the energy bookkeeping of the estimator (node and replay alike):

- measured power is integrated by the trapezoid rule into the energy consumed; across a
  sample without current the last known power is held, and with none known the count
  stops being trustworthy until a current is measured again;
- the energy left comes from the best source the battery gives, in this order: its
  charge (Ah x measured voltage), its percentage x capacity x voltage, its percentage x
  ``battery.energy_wh``, counting on from the last energy it reported, or counting down
  from ``battery.initial_state_of_charge`` x ``battery.energy_wh``;
- the usable energy is what is left above the reserve, ``battery.reserve_fraction`` of
  the full pack.

mavros fills unmeasured fields with sentinels; :func:`measured` turns them into NaN.
"""

import math
from typing import Optional, Tuple

from .namespaces import BatterySettings
from .samples import BatterySample

NAN = math.nan
_isfinite = math.isfinite

#: mavros publishes this current (A) when the current is unknown.
MAVROS_UNKNOWN_CURRENT_A = 0.01
#: mavros publishes this percentage when the remaining charge is unknown.
MAVROS_UNKNOWN_PERCENTAGE = -0.01
#: A field this close to a sentinel is the sentinel.
SENTINEL_TOLERANCE = 1e-6


#: What ``current_sign`` auto says once when a current is positive.
POSITIVE_CURRENT_WARNING = ('battery current is positive, which ROS BatteryState uses for '
                            'charging; taking its magnitude as discharge (set current_sign '
                            'to silence this)')


def discharge_current(current_a: float, current_sign: str) -> float:
    """
    Return the discharge current (positive while discharging) by ``current_sign``.

    ``ros``: BatteryState's sign (negative while discharging); ``positive_discharge``: as
    given; ``auto``: the magnitude (a positive current is then worth a warning).
    """
    if current_sign == 'ros':
        return -current_a
    if current_sign == 'positive_discharge':
        return current_a
    return abs(current_a)


def usable_energy(energy_j: float, full_j: float, reserve_fraction: float) -> float:
    """
    Return the energy left above the reserve, never below 0 (NaN when ``energy_j`` is).

    :param energy_j: the energy left.
    :param full_j: the full pack's energy (NaN when unknown: no reserve is kept).
    :param reserve_fraction: ``battery.reserve_fraction``.
    """
    if not math.isfinite(energy_j):
        return NAN
    reserve = reserve_fraction * full_j if math.isfinite(full_j) else 0.0
    return max(energy_j - reserve, 0.0)


def measured(value: float, sentinel: float) -> float:
    """Return ``value``, or NaN when it is not finite or is mavros' ``sentinel``."""
    if not math.isfinite(value) or abs(value - sentinel) <= SENTINEL_TOLERANCE:
        return NAN
    return value


class EnergyChain:
    """
    Energy consumed, energy left, and usable energy, updated per battery sample.

    :ivar consumed_j: measured power integrated over the samples.
    :ivar energy_j: the energy left (NaN when unknown).
    :ivar full_j: the energy of the full pack (NaN when unknown).
    :ivar usable_j: the energy left above the reserve (NaN when unknown).
    :ivar source: where ``energy_j`` came from: ``charge``, ``percentage_capacity``,
        ``percentage_configured``, ``counted`` or ``none``.
    :ivar stamp_s: the stamp of the last sample (NaN before the first).
    :ivar power_w: the measured power of the last sample (NaN when unknown).
    """

    def __init__(self) -> None:
        """Start with nothing consumed and nothing known."""
        self.consumed_j = 0.0
        self.energy_j = NAN
        self.full_j = NAN
        self.usable_j = NAN
        self.source = 'none'
        self.stamp_s = NAN
        self.power_w = NAN
        self._counting_ok = True
        self._known: Optional[Tuple[float, float]] = None

    def add_power(self, stamp_s: float, power_w: float, *, max_step_s: float) -> None:
        """
        Integrate the measured power up to ``stamp_s``.

        :param stamp_s: the sample's stamp, after the last one.
        :param power_w: the measured power, NaN when the current is unknown.
        :param max_step_s: a gap counts for at most this long (a stale input).
        """
        previous = self.power_w
        if _isfinite(self.stamp_s):
            dt = min(stamp_s - self.stamp_s, max_step_s)
            # Trapezoid; across a sample without current, hold the known power.
            if _isfinite(power_w):
                self.consumed_j += (0.5 * (power_w + previous)
                                    if _isfinite(previous) else power_w) * dt
            elif _isfinite(previous):
                self.consumed_j += previous * dt
            else:
                self._counting_ok = False
        self.stamp_s = stamp_s
        self.power_w = power_w
        if _isfinite(power_w):
            self._counting_ok = True

    def update(self, reading: BatterySample, battery: BatterySettings) -> None:
        """Set the energy left, full and usable from one accepted battery sample."""
        s = battery
        percentage = measured(reading.percentage, MAVROS_UNKNOWN_PERCENTAGE)
        capacity = reading.capacity_ah
        if not (math.isfinite(capacity) and capacity > 0.0):
            capacity = reading.design_capacity_ah
            if not (math.isfinite(capacity) and capacity > 0.0):
                capacity = NAN
        voltage = s.nominal_voltage_v or reading.voltage_v
        configured = s.energy_wh * 3600.0
        full = capacity * voltage * 3600.0 if math.isfinite(capacity) else (
            configured if configured > 0.0 else NAN)
        # A charge of 0 next to no capacity is a driver's unset default, not an empty pack.
        charge_known = math.isfinite(reading.charge_ah) and (
            reading.charge_ah > 0.0 or math.isfinite(capacity))
        if charge_known:
            energy, source = reading.charge_ah * reading.voltage_v * 3600.0, 'charge'
        elif math.isfinite(percentage) and math.isfinite(capacity):
            energy, source = percentage * capacity * voltage * 3600.0, 'percentage_capacity'
        elif math.isfinite(percentage) and configured > 0.0:
            energy, source, full = percentage * configured, 'percentage_configured', configured
        elif self._known is not None and self._counting_ok:
            # Count on from the last energy the battery reported, not from full.
            known_j, consumed_then = self._known
            energy, source = known_j - (self.consumed_j - consumed_then), 'counted'
        elif configured > 0.0 and self._counting_ok:
            energy = s.initial_state_of_charge * configured - self.consumed_j
            source, full = 'counted', configured
        else:
            energy, source = NAN, 'none'
        if source not in ('counted', 'none'):
            self._known = (energy, self.consumed_j)
        self.energy_j, self.full_j, self.source = energy, full, source
        self.usable_j = usable_energy(energy, full, s.reserve_fraction)

    @property
    def state_of_energy(self) -> float:
        """Return the energy left over the full pack's, NaN when either is unknown."""
        return self.energy_j / self.full_j if self.full_j > 0.0 else NAN
