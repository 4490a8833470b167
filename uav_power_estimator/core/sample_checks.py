"""
Why a sample is rejected: one reason per sample, by the estimator's rules.

Each check returns the reason (``non_finite``, ``zero_stamp``, ``out_of_order`` ...), or
``''`` for a good sample. The estimator counts the reasons by topic, and the diagnostics
report them (``rejected.<topic>.<reason>``); a bad sample is never raised.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, Tuple

from .battery_energy import MAVROS_UNKNOWN_PERCENTAGE, SENTINEL_TOLERANCE
from .estimator_settings import EstimatorSettings
from .samples import BatterySample, GeoSample, PoseSample

_INF = math.inf
#: Positions farther than this from the local origin are rejected as absurd, m.
MAX_POSITION_M = 1.0e6


def finite(*values: float) -> bool:
    """Return whether every value is finite."""
    return all(math.isfinite(v) for v in values)


def sample_problem(stamp_s: float, values: Tuple[float, ...], absurd: str,
                   out_of_order: bool) -> str:
    """
    Return why a stamped sample (wind, pose, pressure, temperature) is rejected, or ''.

    :param values: the values that must be finite.
    :param absurd: the reason when the values are absurd, '' when they are not.
    :param out_of_order: whether the stamp comes before the last accepted one.
    """
    if not finite(stamp_s, *values):
        return 'non_finite'
    if stamp_s <= 0.0:
        return 'zero_stamp'
    if absurd:
        return absurd
    return 'out_of_order' if out_of_order else ''


def velocity_problem(stamp_s: float, values: Tuple[float, float, float], too_fast: bool,
                     last_stamp_s: float) -> str:
    """Return why a velocity sample that failed the estimator's fast check is rejected."""
    if not finite(stamp_s, *values):
        return 'non_finite'
    if stamp_s <= 0.0:
        return 'zero_stamp'
    if too_fast:
        return 'absurd_speed'
    return 'duplicate_stamp' if stamp_s == last_stamp_s else 'out_of_order'


def pose_problem(sample: PoseSample, last_stamp_s: float) -> str:
    """Return why a local position is rejected, or ''."""
    too_far = max(abs(sample.x), abs(sample.y), abs(sample.z)) > MAX_POSITION_M
    return sample_problem(sample.stamp_s, (sample.x, sample.y, sample.z),
                          'absurd_position' if too_far else '', sample.stamp_s < last_stamp_s)


def geo_problem(sample: GeoSample) -> str:
    """Return why a geodetic fix is rejected, or ''."""
    if not finite(sample.stamp_s, sample.latitude_deg, sample.longitude_deg):
        return 'non_finite'
    if not (-90.0 <= sample.latitude_deg <= 90.0
            and -180.0 <= sample.longitude_deg <= 180.0):
        return 'out_of_range'
    if not sample.fixed:
        return 'no_fix'
    return ''


def battery_problem(sample: BatterySample, settings: EstimatorSettings,
                    last_stamp_s: float) -> str:
    """
    Return why a battery sample is rejected, or ''.

    :param last_stamp_s: the stamp of the last accepted battery sample (NaN before one).
    """
    # The hot path: one chained test passes a good sample (NaN, "unmeasured", passes the
    # optional fields' tests, as below); any other goes through the checks in order.
    stamp, voltage, current, charge, capacity, design, percentage = sample[:7]
    if 0.0 < stamp < _INF and not stamp <= last_stamp_s and \
            0.0 < voltage <= settings.max_voltage_v and \
            not abs(current) > settings.max_current_a and \
            not (charge < 0.0 or charge == _INF or capacity < 0.0 or capacity == _INF
                 or design < 0.0 or design == _INF or percentage < 0.0 or percentage > 1.0):
        return ''
    return battery_reason(sample, settings, last_stamp_s)


def battery_reason(sample: BatterySample, settings: EstimatorSettings,
                   last_stamp_s: float) -> str:
    """Return why a battery sample is rejected, or '': the checks in order, no hot path."""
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
    if sample.voltage_v > settings.max_voltage_v:
        return 'absurd_voltage'
    if abs(sample.current_a) > settings.max_current_a:
        return 'absurd_current'
    percentage = sample.percentage
    if math.isfinite(percentage) and \
            abs(percentage - MAVROS_UNKNOWN_PERCENTAGE) > SENTINEL_TOLERANCE and \
            not 0.0 <= percentage <= 1.0:
        return 'percentage_out_of_range'
    if sample.charge_ah < 0.0 or sample.capacity_ah < 0.0 or \
            sample.design_capacity_ah < 0.0:
        return 'negative_charge'
    if math.isfinite(last_stamp_s):
        if sample.stamp_s == last_stamp_s:
            return 'duplicate_stamp'
        if sample.stamp_s < last_stamp_s:
            return 'out_of_order'
    return ''


@dataclass
class SampleCounts:
    """
    The samples accepted by topic and rejected by ``topic.reason``.

    Accepted velocity samples are counted by the estimator itself (its hot path).
    """

    accepted: Dict[str, int] = field(default_factory=lambda: {
        'velocity': 0, 'battery': 0, 'wind': 0, 'pose': 0, 'global_position': 0,
        'static_pressure': 0, 'temperature': 0, 'imu': 0})
    rejected: Dict[str, int] = field(default_factory=dict)

    def reject(self, topic: str, reason: str) -> None:
        """Count one rejected sample of ``topic`` for ``reason``."""
        key = f'{topic}.{reason}'
        self.rejected[key] = self.rejected.get(key, 0) + 1
