"""
What the diagnostics read of an :class:`.estimator.Estimator` at one moment.

The snapshot (:class:`.diagnostics.EstimatorState`) that the status and the node's
diagnostics are made of, taken from the estimator's parts; kept apart from the estimator,
whose module holds the per-message path.
"""

import math
from typing import Dict, TYPE_CHECKING

from .battery_tracker import pack_diagnostics
from .diagnostics import EstimatorState, fmt

if TYPE_CHECKING:  # the estimator imports this module
    from .estimator import Estimator

NAN = math.nan


def estimator_state(est: 'Estimator') -> EstimatorState:
    """Return what the diagnostics read of the estimator now."""
    energy = est.energy
    return EstimatorState(
        velocity_received_s=est._velocity_received,
        battery_received_s=est._battery_received,
        velocity_last_rejected=est._velocity_last_rejected,
        battery_last_rejected=est._battery_last_rejected,
        last_battery=est._last_battery,
        predicted_power_w=(est._last_update.predicted_power_w if est._last_update
                           else NAN),
        measured_power_w=energy.power_w, instant_ratio=est.ratio.instant,
        ratio=_correction(est),
        # The rate the published time remaining divided by, so the status agrees.
        power_estimate_w=(est._last_battery.power_estimate_w if est._last_battery
                          else est.power_estimate_w()),
        energy_source=energy.source, energy_j=energy.energy_j, usable_j=energy.usable_j,
        state_of_energy=energy.state_of_energy, consumed_j=energy.consumed_j,
        hover_power_w=est._hover_power, forward_optimum=est._forward_optimum,
        outside_domain=est._outside_domain, vertical_variant=est.config.vertical_variant,
        accepted=est.accepted_counts(), rejected=est.rejected_counts(),
        mission_remaining_bound_j=est._mission.state.remaining_bound_j,
        mission_progress=est.mission_progress, mission_wind=est._mission.wind_source,
        reported_time_remaining_s=est._reported_time_remaining_s,
        learning=_learning_values(est), battery_pack=pack_diagnostics(
            est._pack, rule=est.usable_energy_rule(), usable_j=energy.usable_j,
            reserve_rule_j=est._reserve_rule_j, reserve_s=est.config.battery.reserve_time_s,
            power_w=est._last_battery.power_estimate_w if est._last_battery else NAN))


def _correction(est: 'Estimator') -> float:
    """Return the endurance's power over the loaded model's (ratio, or learned)."""
    if not est._learning:
        return est.ratio.ratio
    # The learned model's power over the loaded one's, level at best range.
    return (est._learned.share(est._forward_optimum.max_range_speed_mps, 0.0)
            if est._predict else 1.0)


def _learning_values(est: 'Estimator') -> Dict[str, str]:
    last = est._last_battery
    values = dict(est._learned.values(learning=est._learning, adapted_power_w=(
        last.adapted_power_w if last else NAN)),
        air_density_kgpm3=fmt(est.config.air_density_kgpm3, 4),
        air_density_source=est.density_source)
    thrust = est._thrust
    if thrust.state != 'off':  # model.thrust_exponent: what the accelerometer reads
        values.update(thrust=thrust.state, thrust_specific_force_g=fmt(thrust.ratio(), 3),
                      thrust_mean_g=fmt(thrust.mean_g, 3),
                      thrust_spread_g=fmt(thrust.spread_g, 3))
    return values
