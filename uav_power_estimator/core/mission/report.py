"""
The answer of ``uav-power plan``: will this mission fit the battery, and with what margin.

:func:`plan_report` simulates a mission for an airframe and returns everything the
command prints and writes: the legs, the totals, the energy-optimal speed, the bound and
the verdict, and the JSON document other tools read (its keys: ``energy_wh``,
``energy_upper_wh``, ``duration_s``, ``distance_m``, ``feasible``, ``segments`` (one per
flight from take-off to touchdown), ``runs_out``, the packs needed, ``legs``, and more).
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, Optional, Tuple

import numpy as np

from .energy import (
    mission_energy, MissionEnergy, optimal_mission_speed, Physics, Verdict,
    verdict, Wind)
from .leg_rows import LegRows
from .pack_plan import FlightPack, MissionPack, pack_along, start_state_of_charge
from .packs import battery_plan, BatteryPlan
from .plan import Mission
from .settings import limit_threshold_mps
from ..battery_circuit import Circuit
from ..battery_temperature import resistance_factor, with_resistance_factor
from ..config import ModelConfig


@dataclass(frozen=True)
class PlanReport:
    """
    A mission's energy for an airframe, and the verdict.

    :ivar mission: the mission.
    :ivar energy: its simulated energy.
    :ivar physics: the physics it was simulated with.
    :ivar optimal_speed_mps: the one speed that, flown on every leg, minimises the energy.
    :ivar optimal_energy_j: the expected energy at that speed.
    :ivar verdict: the bound against the usable energy.
    :ivar state_of_charge: the state of charge at take-off.
    :ivar full_j: the full battery's energy (NaN when unknown).
    :ivar packs: the mission's flights and the packs they need.
    :ivar pack: the pack along the mission under the cutoff rule (None: the reserve rule).
    :ivar cutoff_v: the pack's cutoff voltage (NaN under the reserve rule).
    :ivar start_note: where the state of charge at take-off came from (``''``: given).
    :ivar reserve_s: the cutoff rule's reserve, ``battery.reserve_time_s``.
    :ivar temperature_c: the pack's temperature (NaN: not given, the reference's).
    :ivar temperature_note: what the temperature did to the pack (``''``: not given).
    :ivar speed_limit_mps: ``mission.cruise_speed_limit_mps`` (0: none).
    """

    mission: Mission
    energy: MissionEnergy
    physics: Physics
    optimal_speed_mps: float
    optimal_energy_j: float
    verdict: Verdict
    state_of_charge: float
    full_j: float
    packs: BatteryPlan
    pack: Optional[MissionPack] = None
    cutoff_v: float = math.nan
    start_note: str = ''
    reserve_s: float = 0.0
    temperature_c: float = math.nan
    temperature_note: str = ''
    speed_limit_mps: float = 0.0

    def document(self) -> Dict[str, Any]:
        """Return the JSON document of the report (energies in Wh)."""
        legs = LegRows(self.energy, scale=1.0 + self.energy_error_mean, full_j=self.full_j)
        v = self.verdict
        return {
            'plan': self.mission.source,
            'energy_wh': self.energy.expected_j / 3600.0,
            'energy_upper_wh': self.energy.upper_j / 3600.0,
            'simulated_energy_wh': self.energy.simulated_j / 3600.0,
            'duration_s': self.energy.duration_s,
            'distance_m': self.energy.distance_m,
            'feasible': bool(v.feasible),
            'usable_energy_wh': _finite_or_none(v.usable_j / 3600.0),
            'margin_wh': _finite_or_none(v.margin_j / 3600.0),
            'state_of_charge': self.state_of_charge,
            'optimal_speed_mps': self.optimal_speed_mps,
            'optimal_energy_wh': self.optimal_energy_j / 3600.0,
            'wind_mps': [self.physics.wind.east_mps, self.physics.wind.north_mps],
            **self._speed_limit_keys(),
            'error_model': {'mean': self.energy_error_mean,
                            'p95': (self.energy.energy_error_p95
                                    if self.energy.simulated_j > 0.0 else None)},
            'notes': list(self.mission.notes),
            'usable_energy_rule': 'reserve_fraction' if self.pack is None else 'cutoff_voltage',
            'start_state_of_charge_source': self.start_note or None,
            'temperature_c': _finite_or_none(self.temperature_c),
            'temperature_note': self.temperature_note or None,
            **self._pack_keys(self.pack.whole if self.pack else None),
            'segments': [dict({'first_leg': f['first_leg'], 'last_leg': f['last_leg'],
                               'energy_wh': f['energy_j'] / 3600.0,
                               'energy_upper_wh': f['upper_j'] / 3600.0,
                               'feasible': f['fits'] if math.isfinite(v.usable_j) else False},
                              **self._segment_pack(f['first_leg']))
                         for f in self.packs.flights],
            'runs_out': self.packs.runs_out,
            'packs_with_swaps_at_landings': self.packs.packs_at_landings,
            'packs_with_swaps_at_home_at_least': self.packs.packs_at_home or None,
            'legs': legs,
        }

    def _speed_limit_keys(self) -> Dict[str, Any]:
        """Return the cruise speed limit and how many straight legs it slows."""
        limit = self.speed_limit_mps
        straight = self.energy.flight.straight
        slowed = (int(np.count_nonzero(straight.rows[3] > limit_threshold_mps(limit)))
                  if straight is not None else 0)
        return {'cruise_speed_limit_mps': limit if limit > 0.0 else None,
                'legs_at_speed_limit': slowed}

    def _pack_keys(self, pack: Optional[FlightPack]) -> Dict[str, Any]:
        """Return the voltage keys of one flight's pack (None under the reserve rule)."""
        if pack is None:
            return {'landing_voltage_v': None, 'min_voltage_v': None,
                    'min_voltage_at': None, 'landing_state_of_charge': None,
                    'cutoff_voltage_v': None, 'cutoff_leg': None}
        legs = self.energy.flight.legs
        at = legs[pack.min_voltage_leg] if 0 <= pack.min_voltage_leg < len(legs) else None
        return {'landing_voltage_v': _finite_or_none(pack.landing_voltage_v),
                'min_voltage_v': _finite_or_none(pack.min_voltage_v),
                'min_voltage_at': {'leg': pack.min_voltage_leg,
                                   'kind': at.kind if at else None,
                                   'item': at.item if at else None,
                                   'time_s': pack.min_voltage_time_s},
                'landing_state_of_charge': _finite_or_none(pack.landing_state_of_charge),
                'cutoff_voltage_v': self.cutoff_v,
                'cutoff_leg': pack.cutoff_leg if pack.cutoff_leg >= 0 else None}

    def _segment_pack(self, first_leg: int) -> Dict[str, Any]:
        """Return a segment's voltage keys and, under the cutoff rule, its verdict."""
        if self.pack is None:
            return {}
        for pack in self.pack.flights:
            if pack.first_leg == first_leg:
                keys = self._pack_keys(pack)
                keys.pop('cutoff_voltage_v')
                keys['feasible'] = pack.fits
                return keys
        return {}

    @property
    def energy_error_mean(self) -> float:
        """Return the error model's mean (expected over simulated, less 1)."""
        return self.energy.energy_error_mean


def _finite_or_none(value: float) -> Any:
    return value if math.isfinite(value) else None


def plan_report(mission: Mission, config: ModelConfig, *,
                state_of_charge: Optional[float] = None,
                start_voltage_v: Optional[float] = None, wind: Wind = Wind(),
                temperature_c: Optional[float] = None) -> PlanReport:
    """
    Simulate a mission for an airframe; return its energy, optimal speed and verdict.

    :param mission: the mission.
    :param config: the airframe (power model, payload, ``mission.*``, ``battery.*``).
    :param state_of_charge: the battery's state of charge at take-off, 0 to 1 (None: 1,
        or the start voltage's).
    :param start_voltage_v: the resting voltage at the pad; with a circuit it gives the
        state of charge through the cell curve, and wins over ``state_of_charge``.
    :param wind: a steady wind.
    :param temperature_c: the pack's temperature; with a circuit, R0 and R1 are taken
        there (:mod:`..battery_temperature`); None: at the reference temperature.
    """
    physics = Physics.of(config, wind)
    energy = mission_energy(mission, config, physics=physics)
    speed, optimal = optimal_mission_speed(mission, config, wind=wind, simulated=energy)
    scale = 1.0 + energy.energy_error_mean
    # Flown at the one optimal speed (its legs at that times mission.speed_fraction), the
    # plan is above the speed limit only if that is: the class mission_energy would give.
    optimal *= 1.0 + config.mission.error_model(speed * config.mission.speed_fraction)[0]
    full = config.battery.energy_wh * 3600.0
    circuit = config.battery.circuit()
    temperature = math.nan if temperature_c is None else temperature_c
    if circuit is None:
        soc = 1.0 if state_of_charge is None else state_of_charge
        judged = verdict(energy, config, state_of_charge=soc)
        fresh = verdict(energy, config).usable_j
        return PlanReport(mission, energy, physics, speed, optimal, judged, soc,
                          full if full > 0.0 else math.nan,
                          battery_plan(energy, usable_j=judged.usable_j, fresh_usable_j=fresh),
                          start_note=_unused('the start voltage', start_voltage_v),
                          temperature_c=temperature,
                          temperature_note=_unused('the temperature', temperature_c),
                          speed_limit_mps=config.mission.cruise_speed_limit_mps)
    circuit, temperature_note = _at_temperature(circuit, config, temperature_c)
    soc, note, circuit = start_state_of_charge(
        circuit, state_of_charge=state_of_charge, start_voltage_v=start_voltage_v,
        rest_voltage_weight=config.battery.rest_voltage_weight)
    hover = physics.model.hover_power_w * scale
    reserve = config.battery.reserve_time_s
    pack = pack_along(energy, circuit, soc_start=soc, reserve_s=reserve, hover_power_w=hover)
    fresh_pack = (pack if soc == 1.0 else
                  pack_along(energy, circuit, soc_start=1.0, reserve_s=reserve,
                             hover_power_w=hover))
    if pack is None or fresh_pack is None:
        judged = Verdict(math.nan, energy.upper_j, math.nan, False)
        fresh = math.nan
    else:
        judged = Verdict(energy.upper_j + pack.whole.margin_j, energy.upper_j,
                         pack.whole.margin_j, pack.whole.fits)
        fresh = energy.upper_j + fresh_pack.whole.margin_j
    full = circuit.capacity_ah * 3600.0 * circuit.open_circuit_v(0.5)
    return PlanReport(mission, energy, physics, speed, optimal, judged, soc, full,
                      battery_plan(energy, usable_j=judged.usable_j, fresh_usable_j=fresh),
                      pack=pack, cutoff_v=circuit.cutoff_v, start_note=note,
                      reserve_s=config.battery.reserve_time_s, temperature_c=temperature,
                      temperature_note=temperature_note,
                      speed_limit_mps=config.mission.cruise_speed_limit_mps)


def _unused(what: str, given: Optional[float]) -> str:
    """Return the note that a given start value is not used under the reserve rule."""
    return (f'{what} is not used: battery.cells is 0 (the reserve rule)'
            if given is not None else '')


def _at_temperature(circuit: Circuit, config: ModelConfig,
                    temperature_c: Optional[float]) -> Tuple[Circuit, str]:
    """Return the circuit at the pack's temperature, and what that did to it."""
    if temperature_c is None:
        return circuit, ''
    battery = config.battery
    factor = resistance_factor(
        temperature_c, reference_c=battery.reference_temperature_c,
        activation_kj_per_mol=battery.resistance_activation_energy_kj_per_mol)
    warm = with_resistance_factor(circuit, factor)
    return warm, (f'the pack at {temperature_c:g} C: R0 {warm.resistance_ohm * 1e3:.1f} mOhm '
                  f'and R1 {warm.branch_resistance_ohm * 1e3:.1f} mOhm, x{factor:.2f} from '
                  f'{battery.reference_temperature_c:g} C (battery.'
                  f'resistance_activation_energy_kj_per_mol '
                  f'{battery.resistance_activation_energy_kj_per_mol:g})')
