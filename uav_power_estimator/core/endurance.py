"""
The endurance of one battery sample: time and range remaining, or why there are none.

    time remaining = usable energy / power estimate,
    range remaining = time remaining x ground speed,

where the power estimate is :meth:`.estimator.Estimator.power_estimate_w`, the one rate
the node publishes, the replay writes and the benchmarks score.
"""

import math

from .samples import BatteryUpdate

NAN = math.nan


def endurance_update(measured_w: float, usable_j: float, power_w: float,
                     ground_speed_mps: float, *, adapted_power_w: float) -> BatteryUpdate:
    """
    Return the battery update of a sample with a fresh velocity.

    :param measured_w: the sample's measured power.
    :param usable_j: the usable energy (NaN when unknown).
    :param power_w: the power estimate the time remaining divides by.
    :param ground_speed_mps: the horizontal ground speed, for the range.
    :param adapted_power_w: the learned model's power at the latest velocity.
    """
    if not math.isfinite(usable_j):
        return BatteryUpdate(measured_w, NAN, NAN,
                             'no energy information: the battery gives no charge or '
                             'percentage and battery.energy_wh is 0',
                             adapted_power_w=adapted_power_w, power_estimate_w=power_w)
    if not (math.isfinite(power_w) and power_w > 0.0):
        return BatteryUpdate(measured_w, NAN, NAN, 'power estimate not positive',
                             adapted_power_w=adapted_power_w, power_estimate_w=power_w,
                             usable_energy_j=usable_j)
    time_s = usable_j / power_w
    return BatteryUpdate(measured_w, time_s, time_s * ground_speed_mps,
                         adapted_power_w=adapted_power_w, power_estimate_w=power_w,
                         usable_energy_j=usable_j)
