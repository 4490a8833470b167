"""
The wind learned in flight, where no wind is measured: a two-state Kalman filter.

The state is the horizontal wind (the air mass's velocity) in the velocity's world frame,
slowly varying: a random walk of ``learning.wind_drift_mps_per_min`` per square-root
minute, from a prior of ``learning.wind_sd_mps`` about calm. It is observed through the
measured power, in steady level flight in the air: the learned model's level power at the
speed through the air, P(|v - w|), against the measured power, linearised at the
estimate (an extended Kalman filter):

    H = dP/dh (h) x -(v - w) / h,   h = |v - w|,

with the learning's measurement noise (``learning.power_noise_fraction`` of the hover
power per square-root second). What tells the wind is how the power changes with the
heading and the speed flown: at one heading and speed the wind and the airframe's own
forward power cannot be told apart, and the estimate stays near its prior. So it is
published only once both its standard deviations are below
``learning.wind_publish_sd_mps`` (else NaN).

The learned model's level power takes the speed through the air; the wind learned here
is not fed back into it (the model then sees the ground speed, or the measured wind with
``use_wind``). Once published, the return and the rest of a mission fly through it when no
measured wind is fresh (:mod:`.mission.follower`).
"""

import math
from typing import Callable, List, Tuple

#: Level flight, where the wind is learned: a vertical speed of at most this, m/s.
LEVEL_MPS = 0.5
#: Below this speed through the air the direction of the power's change is not defined.
MIN_AIR_SPEED_MPS = 0.5
#: The step of the numerical derivative of the level power, m/s.
DERIVATIVE_STEP_MPS = 0.25
#: Innovations beyond this many standard deviations are clipped (a gust, a manoeuvre).
CLIP_SIGMA = 3.0
#: The prior of the power the learned model leaves unexplained (a third state beside
#: the wind, so that a bias of the model is not read as a wind along the track), as a
#: fraction of the hover power.
BIAS_SD_FRACTION = 0.1
#: The longest interval one sample stands for, s, and the shortest.
INTERVAL_RANGE_S = (0.01, 1.0)

LevelPower = Callable[[float], float]


class WindLearner:
    """The horizontal wind, learned from the power (see the module)."""

    def __init__(self, *, prior_sd_mps: float, drift_mps_per_min: float,
                 noise_fraction: float, publish_sd_mps: float) -> None:
        """
        Start calm, with ``prior_sd_mps`` on each component.

        :param publish_sd_mps: the estimate is published once both standard deviations
            are below this (:attr:`observable`); it may be changed at any time.
        """
        self.publish_sd_mps = publish_sd_mps
        self.prior_var = prior_sd_mps * prior_sd_mps
        self.drift_var_per_s = drift_mps_per_min * drift_mps_per_min / 60.0
        self.noise_fraction = noise_fraction
        self.x, self.y, self.bias_w = 0.0, 0.0, 0.0
        self.p: List[List[float]] = []
        self.stamp_s = math.nan
        self.samples = 0

    @property
    def sd_mps(self) -> Tuple[float, float]:
        """Return the standard deviations of the two components."""
        if not self.p:
            return math.sqrt(self.prior_var), math.sqrt(self.prior_var)
        return math.sqrt(self.p[0][0]), math.sqrt(self.p[1][1])

    @property
    def observable(self) -> bool:
        """Return whether the estimate is known well enough to publish."""
        return max(self.sd_mps) < self.publish_sd_mps

    def estimate(self) -> Tuple[float, float]:
        """Return the wind (x, y) in the velocity's frame, NaN until observable."""
        return (self.x, self.y) if self.observable else (math.nan, math.nan)

    def _predict(self, stamp_s: float, hover_w: float) -> float:
        """Let the time pass; return the interval the sample stands for (clipped)."""
        if not self.p:  # the bias: what the learned model leaves, up to its prior's share
            bias = BIAS_SD_FRACTION * hover_w
            self.p = [[self.prior_var, 0.0, 0.0], [0.0, self.prior_var, 0.0],
                      [0.0, 0.0, bias * bias]]
        dt = stamp_s - self.stamp_s  # NaN before the first
        self.stamp_s = stamp_s
        low, high = INTERVAL_RANGE_S
        if not dt > 0.0:
            return high
        gain = self.drift_var_per_s * dt
        for i in range(2):
            self.p[i][i] = min(self.p[i][i] + gain, self.prior_var)
        return low if dt < low else (high if dt > high else dt)

    def update(self, stamp_s: float, measured_w: float, ground_x: float, ground_y: float, *,
               level_power: LevelPower, hover_w: float, teach: bool) -> bool:
        """
        Learn from one battery sample at the ground velocity (x, y); return whether it did.

        :param level_power: the learned model's level power at a horizontal air speed.
        :param hover_w: the hover power, which the measurement noise is a fraction of.
        :param teach: whether the sample is in steady level flight in the air.
        """
        interval = self._predict(stamp_s, hover_w)
        if not (teach and math.isfinite(measured_w) and math.isfinite(ground_x)
                and math.isfinite(ground_y)):
            return False
        ax, ay = ground_x - self.x, ground_y - self.y
        h = math.hypot(ax, ay)
        if h < MIN_AIR_SPEED_MPS:
            return False
        step = DERIVATIVE_STEP_MPS
        low = max(h - step, 0.0)
        slope = (level_power(h + step) - level_power(low)) / (h + step - low)
        row = (-slope * ax / h, -slope * ay / h, 1.0)  # d(power)/d(wind x, wind y, bias)
        p = self.p
        column = [sum(p[i][j] * row[j] for j in range(3)) for i in range(3)]
        noise = self.noise_fraction * hover_w
        s = sum(row[i] * column[i] for i in range(3)) + noise * noise / interval
        if not (s > 0.0 and math.isfinite(s)):
            return False
        limit = CLIP_SIGMA * math.sqrt(s)
        residual = min(max(measured_w - level_power(h) - self.bias_w, -limit), limit)
        gain = [c / s for c in column]
        self.x += gain[0] * residual
        self.y += gain[1] * residual
        self.bias_w += gain[2] * residual
        self.p = [[p[i][j] - gain[i] * column[j] for j in range(3)] for i in range(3)]
        self.samples += 1
        return True


__all__ = ['LEVEL_MPS', 'WindLearner']
