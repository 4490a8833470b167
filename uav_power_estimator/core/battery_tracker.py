"""
The pack in flight: its state of charge from current and voltage together, and its R.

**State of charge** (a one-state Kalman filter on the circuit of :mod:`.battery_circuit`):

- it starts from the first sample's voltage read through the cell curve, the sag
  added back (``V + R0 I + R1 I``: the branch taken as settled), with a standard
  deviation of :data:`START_SD`; a percentage, when the battery gives one, is fused in;
- each sample counts the charge drawn down (``I dt / 3600 Q``), which adds
  :data:`COUNT_ERROR` of that step to the uncertainty (the current sensor's gain);
- at most once per :data:`VOLTAGE_UPDATE_S` the loaded voltage corrects it: the
  innovation is the voltage less the circuit's, with a standard deviation of
  :data:`VOLTAGE_SD_V` (what the circuit misses), through the curve's slope. A flat
  curve (the middle of a LiPo's) tells little, a steep one much;
- a percentage corrects it when it changes, with :data:`PERCENTAGE_SD`. A percentage that
  stays put while :data:`STUCK_DROP` of the pack is counted out is stuck, and is passed
  over until it moves again.

So the filter holds when the battery reports only voltage and current, and when its
percentage is coarse or stuck.

**Internal resistance**, online: between samples at most 1 s apart whose current steps by
at least :data:`MIN_STEP_A`, the voltage steps by ``-R dI`` (the charge hardly moves in a
second). A least squares of those steps, forgetting with a time constant of
:data:`RESISTANCE_MEMORY_S`, gives R once the steps add up to :data:`MIN_EXCITATION_A2`.
That is the fast (ohmic) part; a fitted R0 also takes in the first seconds of the slow
sag, so a configured ``battery.internal_resistance_ohm`` stays in force, and the estimate
replaces it only where it is 0 (unknown).
"""

import dataclasses
import math
from typing import Callable, Dict, Optional

import numpy as np

from .battery_circuit import advance, Circuit, energy_to_cutoff, simulate_pack
from .diagnostics import fmt
from .samples import BatteryUpdate

NAN = math.nan
#: The starting state of charge's standard deviation (from the voltage alone).
START_SD = 0.15
#: The current sensor's gain error: this share of each step counted adds uncertainty.
COUNT_ERROR = 0.03
#: The loaded voltage corrects the state at most this often, s.
VOLTAGE_UPDATE_S = 1.0
#: What the circuit misses of the loaded voltage (one standard deviation), V.
VOLTAGE_SD_V = 0.3
#: A battery's percentage: its standard deviation (it is often in whole percent or worse).
PERCENTAGE_SD = 0.05
#: A percentage that has not moved while this much was counted out is stuck.
STUCK_DROP = 0.05
#: Current steps of at least this teach the resistance, A.
MIN_STEP_A = 1.0
#: The resistance's memory, s.
RESISTANCE_MEMORY_S = 300.0
#: The resistance is known once the squared current steps add up to this, A^2.
MIN_EXCITATION_A2 = 50.0
#: A capacity the battery reports is taken within these bounds, Ah (else passed over).
MIN_CAPACITY_AH, MAX_CAPACITY_AH = 0.01, 1.0e4
#: A voltage innovation beyond this many standard deviations is not used.
GATE_SD = 5.0


class PackTracker:
    """
    The state of charge and the internal resistance of one pack, sample by sample.

    :ivar soc: the state of charge (NaN before the first sample).
    :ivar soc_sd: its standard deviation.
    :ivar branch_v: the RC branch's voltage.
    """

    def __init__(self, circuit: Circuit) -> None:
        """Start knowing nothing of the pack but its circuit (``configured``)."""
        self.configured = circuit
        self.circuit = circuit
        self.soc = NAN
        self.soc_sd = NAN
        self.branch_v = 0.0
        self._stamp = NAN
        self._voltage = NAN
        self._current = NAN
        self._last_voltage_update = -math.inf
        self._percentage = NAN
        self._percentage_soc = NAN
        self._sxy = 0.0
        self._sxx = 0.0

    @property
    def measured_resistance_ohm(self) -> float:
        """Return the online estimate of the resistance, NaN until it is known."""
        if self._sxx < MIN_EXCITATION_A2:
            return NAN
        value = self._sxy / self._sxx
        return value if 0.0 < value < 10.0 else NAN

    @property
    def resistance_ohm(self) -> float:
        """Return the R0 in force: the configured one, else the online estimate (or 0)."""
        if self.circuit.resistance_ohm > 0.0:
            return self.circuit.resistance_ohm
        measured = self.measured_resistance_ohm
        return measured if math.isfinite(measured) else 0.0

    def circuit_now(self) -> Circuit:
        """Return the circuit with the R0 in force."""
        c = self.circuit
        if self.resistance_ohm == c.resistance_ohm:
            return c
        return dataclasses.replace(c, resistance_ohm=self.resistance_ohm)

    def update(self, stamp_s: float, voltage_v: float, current_a: float,
               percentage: float = NAN, capacity_ah: float = NAN) -> None:
        """
        Take one battery sample.

        :param voltage_v: the terminal voltage.
        :param current_a: the discharge current (positive discharging); NaN unknown.
        :param percentage: the battery's state of charge, 0 to 1, NaN when it gives none.
        :param capacity_ah: the capacity the battery reports (a smart pack's full charge),
            which replaces the configured one; NaN when it gives none.
        """
        if not math.isfinite(voltage_v):
            return
        if MIN_CAPACITY_AH <= capacity_ah <= MAX_CAPACITY_AH and \
                capacity_ah != self.circuit.capacity_ah:
            self.circuit = dataclasses.replace(self.circuit, capacity_ah=capacity_ah)
        current = current_a if math.isfinite(current_a) else 0.0
        if not math.isfinite(self.soc):
            self._start(voltage_v, current, percentage)
        else:
            self._learn_resistance(stamp_s, voltage_v, current_a)
            dt = max(stamp_s - self._stamp, 0.0)
            before = self.soc
            self.soc, self.branch_v = advance(self.circuit, self.soc, self.branch_v,
                                              self._current, dt)
            step = before - self.soc
            self.soc_sd = math.hypot(self.soc_sd, COUNT_ERROR * step)
            if stamp_s - self._last_voltage_update >= VOLTAGE_UPDATE_S:
                self._voltage_update(voltage_v, current)
                self._last_voltage_update = stamp_s
            self._percentage_update(percentage)
        self._stamp, self._voltage, self._current = stamp_s, voltage_v, current

    def _start(self, voltage_v: float, current: float, percentage: float) -> None:
        c = self.circuit
        self.branch_v = c.branch_resistance_ohm * current
        self.soc = c.soc_at_rest(voltage_v + self.resistance_ohm * current + self.branch_v)
        self.soc_sd = START_SD
        self._percentage_update(percentage)

    def _correct(self, innovation: float, slope: float, sd: float) -> None:
        variance = self.soc_sd ** 2
        gain = variance * slope / (slope * slope * variance + sd * sd)
        self.soc = min(max(self.soc + gain * innovation, 0.0), 1.0)
        self.soc_sd = math.sqrt(max((1.0 - gain * slope) * variance, 1e-10))

    def _voltage_update(self, voltage_v: float, current: float) -> None:
        c = self.circuit
        predicted = c.open_circuit_v(self.soc) - self.branch_v - self.resistance_ohm * current
        innovation = voltage_v - predicted
        slope = c.slope_v(self.soc)
        spread = math.hypot(slope * self.soc_sd, VOLTAGE_SD_V)
        if abs(innovation) <= GATE_SD * spread:
            self._correct(innovation, slope, VOLTAGE_SD_V)

    def _percentage_update(self, percentage: float) -> None:
        if not (math.isfinite(percentage) and 0.0 <= percentage <= 1.0):
            return
        if percentage == self._percentage:
            return  # nothing new; stuck when the count moves on without it
        self._percentage, self._percentage_soc = percentage, self.soc
        self._correct(percentage - self.soc, 1.0, PERCENTAGE_SD)

    def _learn_resistance(self, stamp_s: float, voltage_v: float, current_a: float) -> None:
        dt = stamp_s - self._stamp
        if not (math.isfinite(current_a) and math.isfinite(self._current) and 0.0 < dt <= 1.0):
            return
        step = current_a - self._current
        forget = math.exp(-dt / RESISTANCE_MEMORY_S)
        self._sxy *= forget
        self._sxx *= forget
        if abs(step) >= MIN_STEP_A:
            self._sxy += -(voltage_v - self._voltage) * step
            self._sxx += step * step

    @property
    def percentage_stuck(self) -> bool:
        """Return whether the battery's percentage has been passed over as stuck."""
        return (math.isfinite(self._percentage_soc) and math.isfinite(self.soc)
                and self._percentage_soc - self.soc > STUCK_DROP)

    def usable_j(self, power_w: float, reserve_s: float) -> float:
        """
        Return the energy to the cutoff at ``power_w``, less ``reserve_s`` at that power.

        NaN before the first sample or without a positive power.
        """
        if not (math.isfinite(self.soc) and math.isfinite(power_w) and power_w > 0.0):
            return NAN
        return max(energy_to_cutoff(self.circuit_now(), self.soc, power_w)
                   - power_w * reserve_s, 0.0)

    def voltage_at_landing(self, energy_j: float, power_w: float,
                           landing_power_w: float) -> float:
        """
        Return the loaded voltage at touchdown after drawing ``energy_j`` at ``power_w``.

        The flight is drawn in :data:`LANDING_STEPS` steps from the state now, and
        touchdown at ``landing_power_w``; NaN when the pack cannot give it or an input is
        unknown.
        """
        if not (math.isfinite(self.soc) and math.isfinite(energy_j) and energy_j >= 0.0
                and math.isfinite(power_w) and power_w > 0.0
                and math.isfinite(landing_power_w) and landing_power_w > 0.0):
            return NAN
        duration = energy_j / power_w
        times = [duration * k / LANDING_STEPS for k in range(LANDING_STEPS + 1)]
        powers = [power_w] * LANDING_STEPS + [landing_power_w]
        trace = simulate_pack(self.circuit_now(), self.soc, np.asarray(times),
                              np.asarray(powers), branch_v0=self.branch_v)
        value = float(trace.voltage_v[-1])
        return value if math.isfinite(value) else NAN


#: The steps of :meth:`PackTracker.voltage_at_landing`.
LANDING_STEPS = 20


def pack_diagnostics(pack: Optional[PackTracker], *, rule: str, usable_j: float,
                     reserve_rule_j: float, power_w: float, reserve_s: float
                     ) -> Dict[str, str]:
    """
    Return the diagnostics key-values of the usable energy's rule and of the pack.

    :param pack: the tracker (None under the reserve rule for want of a circuit).
    :param rule: the rule in force, ``cutoff_voltage`` or ``reserve_fraction``.
    :param usable_j: the usable energy in force.
    :param reserve_rule_j: what the reserve rule gives, for comparison.
    :param power_w: the power the cutoff rule drew at.
    :param reserve_s: ``battery.reserve_time_s``.
    """
    values = {'usable_energy_rule': rule,
              'usable_energy_reserve_rule_wh': fmt(reserve_rule_j / 3600.0, 2)}
    if pack is None:
        values['usable_energy_why'] = ('battery.cells is 0: the energy left less '
                                       'battery.reserve_fraction of the full pack')
        return values
    values.update(state_of_charge=fmt(pack.soc, 4), state_of_charge_sd=fmt(pack.soc_sd, 4),
                  internal_resistance_ohm=fmt(pack.resistance_ohm, 4),
                  internal_resistance_measured_ohm=fmt(pack.measured_resistance_ohm, 4),
                  battery_percentage_stuck=str(pack.percentage_stuck).lower(),
                  cutoff_voltage_v=fmt(pack.circuit.cutoff_v, 2))
    if rule != 'cutoff_voltage':
        values['usable_energy_why'] = ('no battery voltage or no fresh velocity (no power '
                                       'to draw at): the reserve rule')
        return values
    why = (f'at {power_w:.0f} W the loaded voltage reaches the cutoff '
           f'{pack.circuit.cutoff_v:.2f} V, less {reserve_s:.0f} s at that power')
    if math.isfinite(reserve_rule_j) and math.isfinite(usable_j):
        gap = (usable_j - reserve_rule_j) / 3600.0
        why += (f': {-gap:.1f} Wh less than the reserve rule' if gap < 0.0
                else f': {gap:.1f} Wh more than the reserve rule')
    values['usable_energy_why'] = why
    return values


def with_pack(update: BatteryUpdate, pack: PackTracker,
              landing_power_w: Callable[[], float]) -> BatteryUpdate:
    """
    Return a battery update with the pack's state and the loaded voltage at touchdown.

    The touchdown follows the rest of the mission, or a return home now without one, at
    the update's power estimate, and lands at ``landing_power_w()`` (the learned hover;
    asked only when there is a touchdown to draw).
    """
    energy = update.mission_energy_remaining_j
    if not math.isfinite(energy):
        energy = update.return_energy_j
    landing = (pack.voltage_at_landing(energy, update.power_estimate_w, landing_power_w())
               if math.isfinite(energy) else NAN)
    resistance = pack.resistance_ohm
    # The fields from state_of_charge to internal_resistance_measured_ohm, in their order.
    return _new_tuple(BatteryUpdate, update[:_PACK_FIELDS] + (
        pack.soc, resistance, landing, pack.measured_resistance_ohm)
        + update[_PACK_FIELDS + 4:])


#: Where the pack's fields start in a :class:`.samples.BatteryUpdate`.
_PACK_FIELDS = BatteryUpdate._fields.index('state_of_charge')
_new_tuple = tuple.__new__


def tracker_for(circuit: Optional[Circuit]) -> Optional[PackTracker]:
    """Return a tracker of a circuit, or None without one (the reserve rule)."""
    return PackTracker(circuit) if circuit is not None else None


__all__ = ['pack_diagnostics', 'PackTracker', 'tracker_for', 'with_pack']
