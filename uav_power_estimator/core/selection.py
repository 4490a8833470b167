"""
Which samples of a flight a fit learns from: in the air, no current dropout, no outlier.

One home for the rule and its defaults, which ``uav-power fit`` offers as options:

- in the air (:func:`.dataset.airborne_mask`): above ``min_height_m`` over the take-off
  point when the bag has a height, else measured power above ``ground_power_fraction``
  of the model's hover power;
- no current dropout (:func:`.dataset.without_dropouts`): above ``dropout_fraction`` of
  the median airborne power;
- no outlier (:func:`.dataset.without_outliers`): within ``outlier_robust_sd`` robust
  standard deviations of the median, or within :data:`.dataset.OUTLIER_MEDIAN_FACTOR`.
"""

from dataclasses import dataclass, fields
import math
from typing import List, NamedTuple

from .dataset import (
    airborne_mask, AlignedFlight, OUTLIER_ROBUST_SD, without_dropouts, without_outliers)


@dataclass(frozen=True)
class SampleSelection:
    """
    The thresholds of the selection; each is a non-negative number.

    :ivar min_height_m: samples count from this height above take-off, m.
    :ivar ground_power_fraction: without a height, samples count above this fraction of
        the hover power.
    :ivar dropout_fraction: below this fraction of the median power, a current dropout
        (0 keeps all).
    :ivar outlier_robust_sd: the outlier threshold in robust standard deviations (0 keeps
        all).
    """

    min_height_m: float = 1.0
    ground_power_fraction: float = 0.5
    dropout_fraction: float = 0.2
    outlier_robust_sd: float = OUTLIER_ROBUST_SD

    def invalid_fields(self) -> List[str]:
        """Return the names of the thresholds that are not finite non-negative numbers."""
        return [f.name for f in fields(self)
                if not (math.isfinite(getattr(self, f.name)) and getattr(self, f.name) >= 0)]


class Selected(NamedTuple):
    """
    The samples a fit uses, and how many each step left out.

    :ivar samples: the selected samples.
    :ivar airborne: how many samples were in the air.
    :ivar dropouts: how many of those were current dropouts.
    :ivar outliers: how many of the rest were outliers.
    """

    samples: AlignedFlight
    airborne: int
    dropouts: int
    outliers: int


def select_for_fit(samples: AlignedFlight, *, hover_power_w: float,
                   selection: SampleSelection) -> Selected:
    """
    Return the samples of one flight that a fit learns from.

    :param samples: the flight's aligned samples.
    :param hover_power_w: the model's hover power, for flights without a height.
    :param selection: the thresholds.
    """
    mask = airborne_mask(samples, hover_power_w=hover_power_w,
                         min_height_m=selection.min_height_m,
                         ground_power_fraction=selection.ground_power_fraction)
    airborne = int(mask.sum())
    mask = without_dropouts(samples, mask, fraction=selection.dropout_fraction)
    dropouts = airborne - int(mask.sum())
    kept = without_outliers(samples, mask, robust_sd=selection.outlier_robust_sd)
    outliers = int(mask.sum()) - int(kept.sum())
    return Selected(samples.select(kept), airborne, dropouts, outliers)
