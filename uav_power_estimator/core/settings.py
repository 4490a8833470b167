"""Options of the estimator shared by the live node and the offline replay."""

from dataclasses import dataclass


@dataclass(frozen=True)
class EstimatorSettings:
    """
    Validated estimator options; see :data:`.parameters.ESTIMATOR_PARAMETERS`.

    :ivar velocity_frame: ``enu`` or ``ned``.
    :ivar current_sign: ``auto``, ``ros`` or ``positive_discharge``.
    :ivar use_wind: subtract the wind estimate from the velocity.
    :ivar sensor_qos_reliability: ``best_effort`` or ``reliable`` (node only).
    :ivar battery_energy_wh: full battery energy, 0 when unknown.
    :ivar battery_nominal_voltage_v: nominal voltage, 0 to use the measured one.
    :ivar reserve_fraction: fraction of the full energy kept in reserve.
    :ivar initial_state_of_charge: state of charge at start, for energy counting.
    :ivar ratio_time_constant_s: smoothing of the measured/predicted ratio.
    :ivar ratio_max_vertical_speed_mps: the ratio learns at vertical speeds up to this.
    :ivar ratio_max_dynamic_fraction: ... and while the dynamic terms stay within this
        fraction of the steady power.
    :ivar ratio_min: lower clamp of that ratio.
    :ivar ratio_max: upper clamp of that ratio.
    :ivar max_speed_mps: faster velocity messages are rejected.
    :ivar max_voltage_v: higher voltages are rejected.
    :ivar max_current_a: larger current magnitudes are rejected.
    :ivar stale_timeout_s: an input silent this long is stale.
    :ivar diagnostics_rate_hz: rate of the diagnostics status (node only).
    :ivar residual_warn_fraction: WARN above this relative residual.
    :ivar time_remaining_warn_s: WARN below this remaining time.
    """

    velocity_frame: str = 'enu'
    current_sign: str = 'auto'
    use_wind: bool = False
    sensor_qos_reliability: str = 'best_effort'
    battery_energy_wh: float = 0.0
    battery_nominal_voltage_v: float = 0.0
    reserve_fraction: float = 0.2
    initial_state_of_charge: float = 1.0
    ratio_time_constant_s: float = 30.0
    ratio_max_vertical_speed_mps: float = 0.5
    ratio_max_dynamic_fraction: float = 0.03
    ratio_min: float = 0.5
    ratio_max: float = 2.0
    max_speed_mps: float = 60.0
    max_voltage_v: float = 200.0
    max_current_a: float = 1000.0
    stale_timeout_s: float = 2.0
    diagnostics_rate_hz: float = 1.0
    residual_warn_fraction: float = 0.3
    time_remaining_warn_s: float = 180.0


#: Parameter name of each settings field.
SETTINGS_PARAMETER_NAMES = {
    'velocity_frame': 'velocity_frame',
    'current_sign': 'current_sign',
    'use_wind': 'use_wind',
    'sensor_qos_reliability': 'sensor_qos_reliability',
    'battery_energy_wh': 'battery.energy_wh',
    'battery_nominal_voltage_v': 'battery.nominal_voltage_v',
    'reserve_fraction': 'battery.reserve_fraction',
    'initial_state_of_charge': 'battery.initial_state_of_charge',
    'ratio_time_constant_s': 'estimator.ratio_time_constant_s',
    'ratio_max_vertical_speed_mps': 'estimator.ratio_max_vertical_speed_mps',
    'ratio_max_dynamic_fraction': 'estimator.ratio_max_dynamic_fraction',
    'ratio_min': 'estimator.ratio_min',
    'ratio_max': 'estimator.ratio_max',
    'max_speed_mps': 'estimator.max_speed_mps',
    'max_voltage_v': 'estimator.max_voltage_v',
    'max_current_a': 'estimator.max_current_a',
    'stale_timeout_s': 'estimator.stale_timeout_s',
    'diagnostics_rate_hz': 'diagnostics.rate_hz',
    'residual_warn_fraction': 'diagnostics.residual_warn_fraction',
    'time_remaining_warn_s': 'diagnostics.time_remaining_warn_s',
}
