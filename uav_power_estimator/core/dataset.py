"""
Flight data prepared as the paper's Section IV-B does, made robust.

Each battery sample is paired with the velocity over the same interval (the mean of the
velocity samples since the previous battery sample, or the velocity interpolated at the
battery stamp when velocity is slower than battery). Samples on the ground are dropped,
and every sample is classified as hover, forward, ascent, descent or mixed.
"""

from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np
from numpy.typing import NDArray

from .regime_rule import REGIME_NAMES, Thresholds

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class AlignedFlight:
    """
    Battery samples with the velocity of their interval; arrays of equal length.

    :ivar stamp_s: battery header stamps.
    :ivar horizontal_speed_mps: mean horizontal speed over the interval.
    :ivar vertical_speed_mps: mean vertical speed (up > 0) over the interval.
    :ivar measured_power_w: voltage x discharge current.
    :ivar height_m: height above the first pose sample, NaN without pose.
    :ivar weight_n: the flight's weight W, per sample.
    """

    stamp_s: FloatArray
    horizontal_speed_mps: FloatArray
    vertical_speed_mps: FloatArray
    measured_power_w: FloatArray
    height_m: FloatArray
    weight_n: FloatArray

    def __len__(self) -> int:
        """Return the number of samples."""
        return int(self.stamp_s.size)

    def select(self, mask: NDArray[np.bool_]) -> 'AlignedFlight':
        """Return the samples where ``mask`` holds."""
        return AlignedFlight(*(getattr(self, name)[mask] for name in
                               ('stamp_s', 'horizontal_speed_mps', 'vertical_speed_mps',
                                'measured_power_w', 'height_m', 'weight_n')))


def concatenate(flights: 'list[AlignedFlight]') -> AlignedFlight:
    """Join several flights into one set of samples."""
    names = ('stamp_s', 'horizontal_speed_mps', 'vertical_speed_mps', 'measured_power_w',
             'height_m', 'weight_n')
    if not flights:
        return AlignedFlight(*(np.zeros(0) for _ in names))
    return AlignedFlight(*(np.concatenate([getattr(f, n) for f in flights]) for n in names))


def at_stamps(stamp_s: FloatArray, trace_stamp_s: FloatArray, trace: FloatArray
              ) -> FloatArray:
    """Return the trace's value at each stamp it holds exactly (NaN elsewhere, or if empty)."""
    stamp_s = np.asarray(stamp_s, dtype=np.float64)
    out = np.full(stamp_s.shape, np.nan)
    if not len(trace_stamp_s):
        return out
    stamps = np.asarray(trace_stamp_s, dtype=np.float64)
    order = np.argsort(stamps, kind='stable')
    stamps, values = stamps[order], np.asarray(trace, dtype=np.float64)[order]
    at = np.minimum(np.searchsorted(stamps, stamp_s), stamps.size - 1)
    found = stamps[at] == stamp_s
    out[found] = values[at[found]]
    return out


def align(velocity_stamp_s: FloatArray, horizontal_speed_mps: FloatArray,
          vertical_speed_mps: FloatArray, battery_stamp_s: FloatArray,
          measured_power_w: FloatArray, *, weight_n: float,
          pose_stamp_s: Optional[FloatArray] = None,
          pose_z_m: Optional[FloatArray] = None) -> AlignedFlight:
    """
    Pair each battery sample with the velocity over its interval.

    Inputs must be sorted by stamp. A battery sample whose interval holds velocity
    samples gets their mean; one whose interval holds none gets the velocity
    interpolated at its stamp; one before the first or after the last velocity sample is
    dropped, as is one without measured power.
    """
    tv = np.asarray(velocity_stamp_s, dtype=np.float64)
    tb = np.asarray(battery_stamp_s, dtype=np.float64)
    h = np.asarray(horizontal_speed_mps, dtype=np.float64)
    v = np.asarray(vertical_speed_mps, dtype=np.float64)
    power = np.asarray(measured_power_w, dtype=np.float64)
    keep = np.isfinite(power)
    if tv.size == 0 or tb.size == 0:
        empty = np.zeros(0)
        return AlignedFlight(empty, empty, empty, empty, empty, empty)
    keep &= (tb >= tv[0]) & (tb <= tv[-1])
    # Interval (previous battery stamp, this stamp]; the first uses one second before.
    starts = np.concatenate(([tb[0] - 1.0], tb[:-1]))
    low = np.searchsorted(tv, starts, side='right')
    high = np.searchsorted(tv, tb, side='right')
    count = high - low
    cum_h = np.concatenate(([0.0], np.cumsum(h)))
    cum_v = np.concatenate(([0.0], np.cumsum(v)))
    with np.errstate(invalid='ignore', divide='ignore'):
        mean_h = (cum_h[high] - cum_h[low]) / count
        mean_v = (cum_v[high] - cum_v[low]) / count
    sparse = count == 0
    mean_h[sparse] = np.interp(tb[sparse], tv, h)
    mean_v[sparse] = np.interp(tb[sparse], tv, v)
    if pose_stamp_s is not None and pose_z_m is not None and len(pose_stamp_s):
        order = np.argsort(np.asarray(pose_stamp_s, dtype=np.float64), kind='stable')
        tz = np.asarray(pose_stamp_s, dtype=np.float64)[order]
        z = np.asarray(pose_z_m, dtype=np.float64)[order]
        height = np.interp(tb, tz, z - z[0])
    else:
        height = np.full(tb.shape, np.nan)
    flight = AlignedFlight(tb, mean_h, mean_v, power, height,
                           np.full(tb.shape, float(weight_n)))
    return flight.select(keep)


def without_dropouts(flight: AlignedFlight, mask: NDArray[np.bool_], *,
                     fraction: float) -> NDArray[np.bool_]:
    """
    Return ``mask`` less the current-sensor dropouts among its samples.

    A dropout is a sample whose measured power is below ``fraction`` of the median over
    ``mask``: no multi-rotor stays aloft on a fifth of its cruise power, but current
    sensors do read 0 A for a moment (the CMU Matrice 100 flights have such readings).
    ``fraction`` 0 keeps every sample.

    :param flight: one flight's aligned samples.
    :param mask: the samples in the air.
    :param fraction: the fraction of the median power below which a sample is a dropout.
    """
    mask = np.asarray(mask, dtype=bool)
    if fraction <= 0.0 or not np.any(mask):
        return mask
    median = float(np.median(flight.measured_power_w[mask]))
    return mask & (flight.measured_power_w > fraction * median)


#: Robust standard deviations (1.4826 MAD) beyond which a measured power is an outlier...
OUTLIER_ROBUST_SD = 10.0
#: ... when it is also beyond this factor of the median, up or down: no regime of a
#: multi-rotor draws 2.5 times its median power (the fits' plausible band ends at 3 x).
OUTLIER_MEDIAN_FACTOR = 2.5


def without_outliers(flight: AlignedFlight, mask: NDArray[np.bool_], *,
                     robust_sd: float = OUTLIER_ROBUST_SD) -> NDArray[np.bool_]:
    """
    Return ``mask`` less the samples whose measured power is far outside the flight's own.

    Far outside means both: more than ``robust_sd`` robust standard deviations (1.4826
    times the median absolute deviation over ``mask``) from the median, and more than
    :data:`OUTLIER_MEDIAN_FACTOR` times the median, or less than the median over it. A
    current sensor's spike (900 A for an instant, still under
    ``estimator.max_current_a``) is both; a climb or a fast cruise, which the models must
    fit, is neither, even in a flight so clean that its spread is a watt or two.
    ``robust_sd`` 0 keeps every sample.

    :param flight: one flight's aligned samples.
    :param mask: the samples in the air.
    :param robust_sd: the threshold in robust standard deviations.
    """
    mask = np.asarray(mask, dtype=bool)
    if robust_sd <= 0.0 or np.count_nonzero(mask) < 3:
        return mask
    power = flight.measured_power_w
    median = float(np.median(power[mask]))
    spread = 1.4826 * float(np.median(np.abs(power[mask] - median)))
    if not median > 0.0:
        return mask
    far = np.abs(power - median) > robust_sd * spread
    implausible = ((power > OUTLIER_MEDIAN_FACTOR * median)
                   | (power < median / OUTLIER_MEDIAN_FACTOR))
    return mask & ~(far & implausible)


def airborne_mask(flight: AlignedFlight, *, hover_power_w: float, min_height_m: float,
                  ground_power_fraction: float) -> NDArray[np.bool_]:
    """
    Mask of samples in the air.

    With height (a pose topic): above ``min_height_m`` over the take-off point. Without:
    measured power above ``ground_power_fraction`` of the model's hover power (motors
    idling on the ground draw far less than hover).
    """
    if np.any(np.isfinite(flight.height_m)):
        return np.nan_to_num(flight.height_m, nan=-np.inf) > min_height_m
    return flight.measured_power_w > ground_power_fraction * hover_power_w


def classify(flight: AlignedFlight, thresholds: Thresholds = Thresholds()) -> np.ndarray:
    """Return each sample's regime name (see :data:`REGIME_NAMES`; one: :func:`regime_of`)."""
    h, v = flight.horizontal_speed_mps, flight.vertical_speed_mps
    t = thresholds
    level = np.abs(v) < t.level_speed_mps
    regime = np.full(h.shape, 'mixed', dtype=object)
    regime[level & (h >= t.hover_speed_mps)] = 'forward'
    regime[(v >= t.level_speed_mps) & (h < t.vertical_only_speed_mps)] = 'ascent'
    regime[(v <= -t.level_speed_mps) & (h < t.vertical_only_speed_mps)] = 'descent'
    regime[level & (h < t.hover_speed_mps)] = 'hover'
    return regime


def speed_bins(speed_mps: FloatArray, width_mps: float) -> FloatArray:
    """Round speeds to the nearest multiple of ``width_mps`` (1 m/s forward, 0.5 vertical)."""
    return np.floor(np.asarray(speed_mps) / width_mps + 0.5) * width_mps


def regime_counts(regimes: np.ndarray) -> Dict[str, int]:
    """Return the number of samples of each regime."""
    return {name: int(np.count_nonzero(regimes == name)) for name in REGIME_NAMES}
