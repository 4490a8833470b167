"""
The diagnostics of the estimator: a level, one line saying why, and key-values.

One home for the rules of the diagnostics status that the node publishes and the replay
writes (``/diagnostics``, diagnostic_msgs/DiagnosticStatus):

- STALE when an input has never arrived or has been silent for
  ``estimator.stale_timeout_s``;
- ERROR when the last message of an input was rejected, or the time remaining is
  undefined (and why), or the return margin is negative ("return now"), or the bound of
  the energy to finish the mission exceeds the usable energy;
- WARN when the measured power differs from the prediction by more than
  ``diagnostics.residual_warn_fraction``, or less flight time than
  ``diagnostics.time_remaining_warn_s`` is left, or the return margin is below
  ``diagnostics.return_margin_warn_wh``;
- OK otherwise.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, Mapping, Optional

from .estimator_settings import EstimatorSettings
from .optimal_speeds import OptimalSpeeds
from .samples import BatteryUpdate

#: The levels of diagnostic_msgs/DiagnosticStatus (its byte constants OK..STALE).
DIAGNOSTIC_LEVELS = {'OK': 0, 'WARN': 1, 'ERROR': 2, 'STALE': 3}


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


@dataclass(frozen=True)
class EstimatorState:
    """
    What the diagnostics read of the estimator at one moment.

    :ivar velocity_received_s: arrival of the last accepted velocity (NaN: none yet).
    :ivar battery_received_s: arrival of the last accepted battery sample (NaN: none yet).
    :ivar velocity_last_rejected: whether the last velocity message was rejected.
    :ivar battery_last_rejected: whether the last battery message was rejected.
    :ivar last_battery: the update of the last accepted battery sample, or None.
    :ivar predicted_power_w: the prediction at the latest velocity (NaN: none).
    :ivar measured_power_w: the latest measured power (NaN: unknown).
    :ivar instant_ratio: the latest measured-over-predicted ratio.
    :ivar ratio: the smoothed ratio the endurance uses.
    :ivar power_estimate_w: the power the endurance uses.
    :ivar energy_source: where the energy left came from (:mod:`.battery_energy`).
    :ivar energy_j: the energy left.
    :ivar usable_j: the energy left above the reserve.
    :ivar state_of_energy: the energy left over the full pack's.
    :ivar consumed_j: the energy consumed so far.
    :ivar hover_power_w: the model's hover power.
    :ivar forward_optimum: the model's best level-flight speeds.
    :ivar outside_domain: velocities outside the model's domain so far.
    :ivar vertical_variant: the model's vertical variant.
    :ivar accepted: accepted messages by topic.
    :ivar rejected: rejected messages by ``topic.reason``.
    :ivar mission_remaining_bound_j: the bound of the energy to finish the mission.
    :ivar mission_progress: the mission segment flown, ``k/n`` ('' without a mission).
    :ivar mission_wind: the wind the mission's energies fly through (``measured``,
        ``learned``, ``none``; '' without them).
    :ivar reported_time_remaining_s: the flight controller's own time remaining with the
        last battery message (PX4's), NaN when it gave none.
    :ivar learning: the learned state and the air density, as key-values.
    :ivar battery_pack: the usable energy's rule and the pack's state, as key-values.
    """

    velocity_received_s: float
    battery_received_s: float
    velocity_last_rejected: bool
    battery_last_rejected: bool
    last_battery: Optional[BatteryUpdate]
    predicted_power_w: float
    measured_power_w: float
    instant_ratio: float
    ratio: float
    power_estimate_w: float
    energy_source: str
    energy_j: float
    usable_j: float
    state_of_energy: float
    consumed_j: float
    hover_power_w: float
    forward_optimum: OptimalSpeeds
    outside_domain: int
    vertical_variant: str
    accepted: Mapping[str, int]
    rejected: Mapping[str, int]
    mission_remaining_bound_j: float = math.nan
    mission_progress: str = ''
    mission_wind: str = ''
    reported_time_remaining_s: float = math.nan
    learning: Mapping[str, str] = field(default_factory=dict)
    battery_pack: Mapping[str, str] = field(default_factory=dict)


def battery_stale_timeout_s(settings: EstimatorSettings) -> float:
    """Return how long the battery may be silent: ``px4.battery_stale_timeout_s`` for px4."""
    if settings.input_profile == 'px4':
        return max(settings.px4_battery_stale_timeout_s, settings.stale_timeout_s)
    return settings.stale_timeout_s


def fmt(value: float, digits: int = 3) -> str:
    """Format a diagnostics value: ``nan`` when not finite, else ``digits`` decimals."""
    return 'nan' if not math.isfinite(value) else f'{value:.{digits}f}'


def status(state: EstimatorState, settings: EstimatorSettings, now_s: float) -> Status:
    """
    Return the diagnostics status of ``state`` at ``now_s`` (the consumer's clock).

    :param state: the estimator's state.
    :param settings: the estimator's options (timeouts, warning thresholds).
    :param now_s: the time now, seconds, on the clock of the arrival stamps.
    """
    s = settings
    values = diagnostic_values(state)
    problems = []
    for topic, received, timeout in (
            ('velocity', state.velocity_received_s, s.stale_timeout_s),
            ('battery', state.battery_received_s, battery_stale_timeout_s(s))):
        if not math.isfinite(received):
            problems.append(f'no {topic} received')
        elif now_s - received > timeout:
            problems.append(f'{topic} stale for {now_s - received:.1f} s')
    if problems:
        return Status('STALE', '; '.join(problems), values)
    invalid = [topic for topic, flag in (('velocity', state.velocity_last_rejected),
                                         ('battery', state.battery_last_rejected)) if flag]
    if invalid:
        return Status('ERROR', f'last {" and ".join(invalid)} message invalid '
                      '(see rejected counts)', values)
    battery = state.last_battery
    if battery is not None and battery.reason:
        return Status('ERROR', f'time remaining undefined: {battery.reason}', values)
    margin = battery.return_margin_j if battery is not None else math.nan
    if margin < 0.0:
        return Status('ERROR', f'return now: the return needs {margin / -3600.0:.1f} Wh more '
                      'than the usable energy (its bound)', values)
    needed = state.mission_remaining_bound_j
    if needed > state.usable_j:
        return Status('ERROR', f'the rest of the mission no longer fits: it needs '
                      f'{needed / 3600.0:.1f} Wh (bound), {state.usable_j / 3600.0:.1f} Wh '
                      'usable', values)
    warnings = []
    predicted = state.predicted_power_w
    residual = state.measured_power_w - predicted
    if math.isfinite(residual) and predicted > 0.0 and \
            abs(residual) > s.residual_warn_fraction * predicted:
        warnings.append(f'measured power differs from predicted by '
                        f'{100.0 * residual / predicted:+.0f} %')
    if battery is not None and math.isfinite(battery.time_remaining_s) and \
            battery.time_remaining_s < s.time_remaining_warn_s:
        warnings.append(f'{battery.time_remaining_s:.0f} s of flight time left')
    if margin < s.return_margin_warn_wh * 3600.0:
        warnings.append(f'return margin {margin / 3600.0:.1f} Wh')
    if warnings:
        return Status('WARN', '; '.join(warnings), values)
    return Status('OK', 'estimating', values)


def diagnostic_values(state: EstimatorState) -> Dict[str, str]:
    """Return the key-values of the diagnostics status (documented in docs/node.md)."""
    predicted = state.predicted_power_w
    battery = state.last_battery
    usable, ratio = state.usable_j, state.ratio
    best = state.forward_optimum
    values = {
        'predicted_power_w': fmt(predicted, 2),
        'measured_power_w': fmt(state.measured_power_w, 2),
        'residual_w': fmt(state.measured_power_w - predicted, 2),
        'ratio_measured_over_predicted': fmt(state.instant_ratio, 4),
        'power_correction_ratio': fmt(ratio, 4),
        'power_estimate_w': fmt(state.power_estimate_w, 2),
        'energy_source': state.energy_source,
        'energy_remaining_wh': fmt(state.energy_j / 3600.0, 2),
        'usable_energy_wh': fmt(usable / 3600.0, 2),
        'state_of_energy': fmt(state.state_of_energy, 4),
        'energy_consumed_wh': fmt(state.consumed_j / 3600.0, 3),
        'time_remaining_s': fmt(battery.time_remaining_s if battery else math.nan, 1),
        'range_remaining_m': fmt(battery.range_remaining_m if battery else math.nan, 1),
        'time_remaining_reason': battery.reason if battery else 'no battery received',
        'flight_controller_time_remaining_s': fmt(state.reported_time_remaining_s, 1),
        'hover_power_w': fmt(state.hover_power_w, 2),
        'hover_endurance_s': fmt(usable / (state.hover_power_w * ratio), 1),
        'best_endurance_speed_mps': fmt(best.max_endurance_speed_mps, 2),
        'best_endurance_s': fmt(usable / (best.max_endurance_power_w * ratio), 1),
        'best_range_speed_mps': fmt(best.max_range_speed_mps, 2),
        'best_range_m': fmt(usable / (best.max_range_energy_per_metre_j * ratio), 1),
        'mission_energy_remaining_wh': fmt(
            battery.mission_energy_remaining_j / 3600.0 if battery else math.nan, 2),
        'mission_energy_remaining_bound_wh': fmt(state.mission_remaining_bound_j / 3600.0, 2),
        'mission_progress': state.mission_progress,
        'mission_wind': state.mission_wind,
        'return_energy_wh': fmt(battery.return_energy_j / 3600.0 if battery else math.nan, 2),
        'return_margin_wh': fmt(battery.return_margin_j / 3600.0 if battery else math.nan, 2),
        'velocity_outside_model_domain': str(state.outside_domain),
        'vertical_variant': state.vertical_variant,
        **state.learning,
        **state.battery_pack,
    }
    for topic, count in state.accepted.items():
        values[f'accepted.{topic}'] = str(count)
        values[f'rejected.{topic}'] = str(sum(
            n for key, n in state.rejected.items() if key.startswith(topic + '.')))
    for key, count in sorted(state.rejected.items()):
        values[f'rejected.{key}'] = str(count)
    return values
