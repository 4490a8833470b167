"""
The ratio learner: a smoothed ratio of measured to predicted power, learnt in the air.

The ratio corrects the model for the slow mismatch of model and airframe (battery, air,
payload), which steady level flight shows best: it learns only in the air
(:func:`.airborne.in_the_air`), at vertical speeds up to
``estimator.ratio_max_vertical_speed_mps`` and while the dynamic terms stay within
``estimator.ratio_max_dynamic_fraction`` of the steady power. Each ratio is clamped to
[``estimator.ratio_min``, ``estimator.ratio_max``] and smoothed exponentially over
``estimator.ratio_time_constant_s``; until that long has been learnt, the plain mean of
the ratios so far is taken, so that no single early sample weighs for a whole time
constant.
"""

import math

from .airborne import in_the_air
from .estimator_settings import EstimatorSettings

NAN = math.nan


class RatioLearner:
    """
    The measured-over-predicted power ratio, per battery sample.

    :ivar ratio: the smoothed ratio (1 before it has learnt).
    :ivar instant: the last sample's own ratio (NaN when undefined).
    :ivar samples: how many samples it has learnt from.
    """

    def __init__(self) -> None:
        """Start at a ratio of 1."""
        self.ratio = 1.0
        self.instant = NAN
        self.samples = 0
        self._stamp_s = NAN
        self._air_s = 0.0

    def update(self, stamp_s: float, measured_w: float, predicted_w: float,
               steady_w: float, vertical_speed_mps: float,
               settings: EstimatorSettings) -> None:
        """
        Learn from one battery sample.

        :param stamp_s: the sample's stamp.
        :param measured_w: its measured power (NaN when unknown).
        :param predicted_w: the model's mean prediction over the sample's interval.
        :param steady_w: the steady power (without the dynamic terms) of the latest velocity.
        :param vertical_speed_mps: the latest vertical speed.
        :param settings: the estimator's options.
        """
        if not math.isfinite(measured_w) or not predicted_w > 0.0:
            self.instant = NAN
            return
        s = settings
        self.instant = measured_w / predicted_w
        dt = max(stamp_s - self._stamp_s, 0.0) if math.isfinite(self._stamp_s) else 0.0
        self._stamp_s = stamp_s
        if not in_the_air(measured_w, predicted_w):
            # On the ground (motors idle or off) the ratio says nothing about flight: keep it.
            return
        if abs(vertical_speed_mps) > s.ratio_max_vertical_speed_mps or \
                abs(predicted_w - steady_w) > s.ratio_max_dynamic_fraction * steady_w:
            return
        clamped = min(max(self.instant, s.ratio_min), s.ratio_max)
        self._air_s += dt
        if self.samples == 0:
            alpha = 1.0
        else:
            alpha = max(1.0 - math.exp(-dt / s.ratio_time_constant_s),
                        1.0 / (self.samples + 1.0)
                        if self._air_s < s.ratio_time_constant_s else 0.0)
        self.samples += 1
        self.ratio += alpha * (clamped - self.ratio)

    def undefined(self) -> None:
        """Note a sample without a ratio (no fresh velocity, say): its ratio is NaN."""
        self.instant = NAN
