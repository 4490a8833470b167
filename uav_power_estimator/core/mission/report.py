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
from typing import Any, Dict, List

from .energy import (
    leg_table, mission_energy, MissionEnergy, optimal_mission_speed, Physics, Verdict,
    verdict, Wind)
from .packs import battery_plan, BatteryPlan
from .plan import Mission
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

    def document(self) -> Dict[str, Any]:
        """Return the JSON document of the report (energies in Wh)."""
        legs: List[Dict[str, Any]] = []
        scale = 1.0 + self.energy_error_mean
        for kind, item, distance, duration, joules, total in leg_table(self.energy):
            legs.append({'kind': kind, 'item': item, 'distance_m': distance,
                         'duration_s': duration, 'energy_wh': joules * scale / 3600.0,
                         'cumulative_energy_wh': total * scale / 3600.0,
                         'battery_fraction': (total * scale / self.full_j
                                              if self.full_j > 0.0 else None)})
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
            'error_model': {'mean': self.energy_error_mean,
                            'p95': (self.energy.upper_j / self.energy.simulated_j - 1.0
                                    if self.energy.simulated_j > 0.0 else None)},
            'notes': list(self.mission.notes),
            'segments': [{'first_leg': f['first_leg'], 'last_leg': f['last_leg'],
                          'energy_wh': f['energy_j'] / 3600.0,
                          'energy_upper_wh': f['upper_j'] / 3600.0,
                          'feasible': f['fits'] if math.isfinite(v.usable_j) else False}
                         for f in self.packs.flights],
            'runs_out': self.packs.runs_out,
            'packs_with_swaps_at_landings': self.packs.packs_at_landings,
            'packs_with_swaps_at_home_at_least': self.packs.packs_at_home or None,
            'legs': legs,
        }

    @property
    def energy_error_mean(self) -> float:
        """Return the error model's mean (expected over simulated, less 1)."""
        sim = self.energy.simulated_j
        return self.energy.expected_j / sim - 1.0 if sim > 0.0 else 0.0


def _finite_or_none(value: float) -> Any:
    return value if math.isfinite(value) else None


def plan_report(mission: Mission, config: ModelConfig, *, state_of_charge: float = 1.0,
                wind: Wind = Wind()) -> PlanReport:
    """
    Simulate a mission for an airframe; return its energy, optimal speed and verdict.

    :param mission: the mission.
    :param config: the airframe (power model, payload, ``mission.*``, ``battery.*``).
    :param state_of_charge: the battery's state of charge at take-off, 0 to 1.
    :param wind: a steady wind.
    """
    physics = Physics.of(config, wind)
    energy = mission_energy(mission, config, physics=physics)
    speed, optimal = optimal_mission_speed(mission, config, wind=wind)
    scale = 1.0 + config.mission.energy_error_mean
    full = config.battery.energy_wh * 3600.0
    judged = verdict(energy, config, state_of_charge=state_of_charge)
    packs = battery_plan(energy, usable_j=judged.usable_j,
                         fresh_usable_j=verdict(energy, config).usable_j)
    return PlanReport(mission, energy, physics, speed, optimal * scale, judged,
                      state_of_charge, full if full > 0.0 else math.nan, packs)
