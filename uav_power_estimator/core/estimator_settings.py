"""Options of the estimator shared by the live node and the offline replay."""

from dataclasses import dataclass
from typing import Dict

from .parameters import default_of, ESTIMATOR_PARAMETERS


@dataclass(frozen=True)
class EstimatorSettings:
    """
    Validated estimator options; see :data:`.parameters.ESTIMATOR_PARAMETERS`.

    :ivar velocity_frame: ``enu`` or ``ned``.
    :ivar current_sign: ``auto``, ``ros`` or ``positive_discharge``.
    :ivar use_wind: subtract the wind estimate from the velocity.
    :ivar sensor_qos_reliability: ``best_effort`` or ``reliable`` (node only).
    :ivar input_profile: ``standard`` or ``px4`` (node only).
    :ivar px4_velocity_source: ``local_position`` or ``odometry`` (px4 profile).
    :ivar px4_topic_discovery: subscribe to versioned PX4 topic names found (px4 profile).
    :ivar px4_battery_stale_timeout_s: the battery's staleness in the px4 profile.
    :ivar ratio_time_constant_s: smoothing of the measured/predicted ratio.
    :ivar endurance_speed_time_constant_s: the speeds the power estimate averages over.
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
    :ivar return_margin_warn_wh: WARN below this return margin.
    """

    velocity_frame: str = default_of('velocity_frame')
    current_sign: str = default_of('current_sign')
    use_wind: bool = default_of('use_wind')
    sensor_qos_reliability: str = default_of('sensor_qos_reliability')
    input_profile: str = default_of('input_profile')
    px4_velocity_source: str = default_of('px4.velocity_source')
    px4_topic_discovery: bool = default_of('px4.topic_discovery')
    px4_battery_stale_timeout_s: float = default_of('px4.battery_stale_timeout_s')
    ratio_time_constant_s: float = default_of('estimator.ratio_time_constant_s')
    endurance_speed_time_constant_s: float = default_of(
        'estimator.endurance_speed_time_constant_s')
    ratio_max_vertical_speed_mps: float = default_of('estimator.ratio_max_vertical_speed_mps')
    ratio_max_dynamic_fraction: float = default_of('estimator.ratio_max_dynamic_fraction')
    ratio_min: float = default_of('estimator.ratio_min')
    ratio_max: float = default_of('estimator.ratio_max')
    max_speed_mps: float = default_of('estimator.max_speed_mps')
    max_voltage_v: float = default_of('estimator.max_voltage_v')
    max_current_a: float = default_of('estimator.max_current_a')
    stale_timeout_s: float = default_of('estimator.stale_timeout_s')
    diagnostics_rate_hz: float = default_of('diagnostics.rate_hz')
    residual_warn_fraction: float = default_of('diagnostics.residual_warn_fraction')
    time_remaining_warn_s: float = default_of('diagnostics.time_remaining_warn_s')
    return_margin_warn_wh: float = default_of('diagnostics.return_margin_warn_wh')


#: Parameter name of each settings field, from the table's ``setting`` column.
SETTINGS_PARAMETER_NAMES: Dict[str, str] = {
    spec.setting: spec.name for spec in ESTIMATOR_PARAMETERS if spec.setting}
