"""
The evaluation protocol on real flights: which samples count, and the per-flight errors.

Used by ``evaluation/cmu_m100.py`` and the tests of the shipped sample, so that the numbers
in the README and the tests come from one definition:

- only samples more than 7 m above take-off count (Choudhry et al., ICRA 2021, on the
  CMU Matrice 100 data);
- samples whose measured power is below a fifth of the flight's median airborne power
  are current-sensor dropouts (no quadcopter stays aloft on a fifth of its cruise power)
  and are left out for every model alike;
- binned metrics (the paper's Table 2) set a prediction against the median measured power
  of each speed bin (:func:`binned_metrics`, bins of :data:`.regimes.BIN_WIDTH`);
- power MAPE is the mean of |predicted - measured| / measured over a flight's samples;
- the energy error is |E_predicted - E_measured| / E_measured, both integrated by the
  trapezoid rule over the same samples;
- an endurance's consumption rate is scored against the mean of what the flight drew over
  the next seconds (:func:`future_means`), beside PX4's averaged current
  (:func:`px4_average_current`), in ``evaluation/px4_comparison.py``.
"""

import math
from typing import Callable, Dict, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from .dataset import AlignedFlight, speed_bins, without_dropouts
from .integrals import cumulative_integral
from .selection import SampleSelection

#: Samples count from this height above take-off, m.
MIN_HEIGHT_M = 7.0
#: Below this fraction of the flight's median airborne power a sample is a dropout.
DROPOUT_FRACTION = SampleSelection.dropout_fraction


def metric_mask(samples: AlignedFlight, *, min_height_m: float = MIN_HEIGHT_M,
                dropout_fraction: float = DROPOUT_FRACTION) -> NDArray[np.bool_]:
    """
    Select the samples that count: above ``min_height_m`` and not a current dropout.

    :param samples: one flight's aligned samples, with heights.
    :param min_height_m: the height above take-off from which samples count.
    :param dropout_fraction: below this fraction of the median power, a dropout.
    """
    high = np.nan_to_num(samples.height_m, nan=-np.inf) > min_height_m
    return without_dropouts(samples, high, fraction=dropout_fraction)


def binned_metrics(speed: NDArray[np.float64], measured: NDArray[np.float64],
                   predicted: Union[NDArray[np.float64],
                                    Callable[[NDArray[np.float64]], NDArray[np.float64]]],
                   *, width: float, min_samples: int) -> Dict[str, float]:
    """
    Return the MAE and RMSE of a prediction against the per-bin medians of measured power.

    The paper's Table 2: samples are binned on their speed (:func:`.dataset.speed_bins`),
    bins with fewer than ``min_samples`` samples are left out, and each remaining bin's
    median measured power is the reference.

    :param speed: each sample's speed on the regime's axis (:func:`.regimes.speed_axis`).
    :param measured: each sample's measured power.
    :param predicted: a curve of speed, evaluated at the bin centres (a fitted curve, as
        the paper draws it), or each sample's prediction, whose per-bin median is taken
        (a model fed each sample's full velocity and weight).
    :param width: the bin width, m/s.
    :param min_samples: bins with fewer samples are left out.
    :returns: ``binned_mae_w``, ``binned_rmse_w`` (NaN without a bin) and ``bins``.
    """
    bins = speed_bins(speed, width)
    centres, references, medians = [], [], []
    for centre in np.unique(bins):
        rows = bins == centre
        if np.count_nonzero(rows) >= min_samples:
            centres.append(centre)
            references.append(np.median(measured[rows]))
            if not callable(predicted):
                medians.append(np.median(np.asarray(predicted)[rows]))
    if not centres:
        return {'binned_mae_w': math.nan, 'binned_rmse_w': math.nan, 'bins': 0}
    values = predicted(np.asarray(centres)) if callable(predicted) else medians
    error = np.asarray(values, dtype=np.float64) - np.asarray(references)
    return {'binned_mae_w': float(np.mean(np.abs(error))),
            'binned_rmse_w': float(np.sqrt(np.mean(error ** 2))), 'bins': len(centres)}


def flight_errors(stamp_s: NDArray[np.float64], measured_w: NDArray[np.float64],
                  predicted_w: NDArray[np.float64]) -> Tuple[float, float]:
    """
    Return one flight's (power MAPE %, energy error %).

    :param stamp_s: sample stamps, increasing.
    :param measured_w: measured power at those stamps.
    :param predicted_w: predicted power at those stamps.
    """
    measured = np.asarray(measured_w, dtype=np.float64)
    predicted = np.asarray(predicted_w, dtype=np.float64)
    mape = float(np.mean(np.abs(predicted - measured) / measured) * 100.0)
    dt = np.diff(np.asarray(stamp_s, dtype=np.float64))
    energy_measured = float(np.sum(0.5 * (measured[1:] + measured[:-1]) * dt))
    energy_predicted = float(np.sum(0.5 * (predicted[1:] + predicted[:-1]) * dt))
    return mape, abs(energy_predicted - energy_measured) / energy_measured * 100.0


#: PX4's averaged-current filter (src/lib/battery/battery.cpp): time constant and the
#: default of BAT_AVRG_CURRENT, its start value.
PX4_CURRENT_TIME_CONSTANT_S = 50.0
PX4_DEFAULT_AVERAGE_CURRENT_A = 15.0


#: Above this measured power the motors spin: a log without arming state counts as armed.
ARMED_POWER_W = 100.0


def armed_from_power(measured_power_w: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Return, per sample, whether the motors have spun up yet (above ARMED_POWER_W)."""
    return np.maximum.accumulate(np.nan_to_num(measured_power_w) > ARMED_POWER_W)


def px4_average_current(stamp_s: NDArray[np.float64], current_a: NDArray[np.float64],
                        armed: NDArray[np.bool_], start_a: float) -> NDArray[np.float64]:
    """
    Return PX4's averaged discharge current after each sample, the rate of its endurance.

    PX4 (``Battery::computeRemainingTime``) divides the remaining charge by this average:
    a discrete first-order filter, alpha = dt / (dt + 50 s), of max(current, 0), updated
    only while armed and started at ``BAT_AVRG_CURRENT``.

    :param stamp_s: sample stamps, increasing.
    :param current_a: discharge current, positive while discharging (NaN: skipped).
    :param armed: whether the vehicle is armed at each sample.
    :param start_a: the filter's start value (``BAT_AVRG_CURRENT``).
    """
    out = np.empty(len(current_a), dtype=np.float64)
    state, previous = float(start_a), math.nan
    for i, (stamp, current) in enumerate(zip(stamp_s, current_a)):
        if armed[i] and math.isfinite(current):
            dt = stamp - previous if math.isfinite(previous) else 0.0
            if dt > 0.0:
                alpha = dt / (dt + PX4_CURRENT_TIME_CONSTANT_S)
                state += alpha * (max(float(current), 0.0) - state)
            previous = stamp
        out[i] = state
    return out


def future_means(stamp_s: NDArray[np.float64], value: NDArray[np.float64], end_s: float,
                 horizon_s: float) -> NDArray[np.float64]:
    """
    Return, per sample, the mean of ``value`` over [t, t + horizon] (trapezoid).

    Samples whose window reaches past ``end_s`` (landing, say) get NaN.
    """
    cumulative = cumulative_integral(stamp_s, value)
    stops = np.asarray(stamp_s, dtype=np.float64) + horizon_s
    out = (np.interp(stops, stamp_s, cumulative) - cumulative) / horizon_s
    out[stops > end_s] = math.nan
    return out
