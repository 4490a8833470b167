"""
The thrust the rotors carry, from the accelerometer: the factor of ``power/adapted``.

Beyond the paper. (B5) prices the vehicle's weight W at its velocity, but what the rotors
carry at any moment is the thrust T, and T / m is the specific force an accelerometer
measures (gravity included): g in steady flight, more in a pull-up or a gust that the
controller fights, less as the vehicle sinks into a descent. The induced power goes as
T^1.5 (P_i of the paper's (A), (1 + k) W^1.5 / sqrt(2 rho A), with T for W), so the power
follows |f| / g faster than the velocity shows it.

:class:`ThrustFactor` keeps an exponential mean of the accelerometer's vector (time
constant ``model.specific_force_time_constant_s``, against the vibration of a fast IMU)
and gives ``(|f| / g) ^ model.thrust_exponent``. The fitted exponent is below the
physical 1.5: the accelerometer's noise and the lag of the current behind the thrust
dilute it (docs/learning.md).

The factor is 1 with the exponent 0 (off), before any sample, when the latest is older
than ``estimator.stale_timeout_s``, and while the accelerometer does not read a
flight's thrust: over about the last :data:`QUALITY_TIME_CONSTANT_S` its mean must stay
within :data:`MAX_MEAN_OFFSET` of 1 g and its spread under :data:`MAX_SPREAD`. A log
that keeps one raw sample of a vibrating frame now and then reads the vibration, not
the thrust (its mean rises above 1 g: the rectified shaking); :attr:`ThrustFactor.state`
says which.

Only the magnitude is used, so any body frame will do. A source that has taken gravity
out (a linear acceleration, not a specific force) reads near 0 in steady flight: such a
sample is rejected as ``gravity_removed``.
"""

import math

from .sample_checks import sample_problem
from .samples import ImuSample

#: Below this fraction of g the accelerometer is not giving the specific force.
MIN_FRACTION_OF_G = 0.2
#: Above this many g a multi-rotor's accelerometer is not reading its flight.
MAX_FRACTION_OF_G = 10.0
#: The time constant of the accelerometer's quality: its mean and spread, in g.
QUALITY_TIME_CONSTANT_S = 10.0
#: The mean may differ from 1 g by this much (a climb's acceleration is short-lived).
MAX_MEAN_OFFSET = 0.1
#: The spread (standard deviation, g) above which the readings are vibration. Over the
#: 172 CMU Matrice 100 flights it never passes 0.2 g (take-off and landing jolts among
#: them); the one raw sample at a time of a shaking PX4 log spreads 0.6 g.
MAX_SPREAD = 0.3


class ThrustFactor:
    """The accelerometer's specific force, smoothed, and the power's factor it gives."""

    def __init__(self) -> None:
        """Start with no sample and the factor off."""
        self._exponent = 0.0
        self._tau_s = 0.0
        self._gravity = 1.0
        self._stamp_s = -math.inf
        self._x = self._y = self._z = 0.0
        self._start_s = -math.inf
        self._mean_g = 1.0
        self._variance = 0.0

    def reconfigure(self, *, exponent: float, time_constant_s: float,
                    gravity_mps2: float) -> None:
        """Take the exponent, the mean's time constant and g; the mean is kept."""
        self._exponent, self._tau_s, self._gravity = exponent, time_constant_s, gravity_mps2

    def add(self, sample: ImuSample) -> str:
        """Take one accelerometer sample into the mean; return why it is rejected, or ''."""
        stamp, x, y, z = sample.stamp_s, sample.x, sample.y, sample.z
        g = math.sqrt(x * x + y * y + z * z) / self._gravity if math.isfinite(x + y + z) \
            else 1.0
        absurd = ('gravity_removed' if g < MIN_FRACTION_OF_G else
                  'absurd_acceleration' if g > MAX_FRACTION_OF_G else '')
        reason = sample_problem(stamp, (x, y, z), absurd, stamp <= self._stamp_s)
        if reason:
            return reason
        dt = stamp - self._stamp_s
        # The first sample, or one after a gap of many time constants, starts the mean.
        weight = 1.0 if self._tau_s <= 0.0 or dt > 50.0 * self._tau_s else \
            -math.expm1(-dt / self._tau_s)
        self._x += weight * (x - self._x)
        self._y += weight * (y - self._y)
        self._z += weight * (z - self._z)
        self._stamp_s = stamp
        self._quality(stamp, dt, self.ratio())
        return ''

    def _quality(self, stamp_s: float, dt: float, ratio: float) -> None:
        """Follow the mean and the spread of the smoothed ratio over the quality window."""
        if dt > QUALITY_TIME_CONSTANT_S:  # the first sample, or after a long silence
            self._start_s, self._mean_g, self._variance = stamp_s, ratio, 0.0
            return
        weight = -math.expm1(-dt / QUALITY_TIME_CONSTANT_S)
        deviation = ratio - self._mean_g
        self._mean_g += weight * deviation
        self._variance = (1.0 - weight) * (self._variance + weight * deviation * deviation)

    def ratio(self) -> float:
        """Return |f| / g of the smoothed vector (1 before any sample)."""
        if not math.isfinite(self._stamp_s):
            return 1.0
        x, y, z = self._x, self._y, self._z
        return math.sqrt(x * x + y * y + z * z) / self._gravity

    @property
    def state(self) -> str:
        """Return ``on``, or why the factor is 1: ``off``, ``none``, ``settling``, ``noisy``."""
        if self._exponent == 0.0:
            return 'off'
        if not math.isfinite(self._stamp_s):
            return 'none'
        if self._stamp_s - self._start_s < QUALITY_TIME_CONSTANT_S:
            return 'settling'
        if abs(self._mean_g - 1.0) > MAX_MEAN_OFFSET or \
                self._variance > MAX_SPREAD * MAX_SPREAD:
            return 'noisy'
        return 'on'

    def factor(self, stamp_s: float, stale_timeout_s: float) -> float:
        """Return ``(|f| / g) ^ exponent`` at ``stamp_s``; 1 when off, unknown or stale."""
        if self._exponent == 0.0 or abs(stamp_s - self._stamp_s) > stale_timeout_s or \
                self.state != 'on':
            return 1.0
        return math.pow(self.ratio(), self._exponent)

    @property
    def spread_g(self) -> float:
        """Return the standard deviation of |f| / g over the quality window."""
        return math.sqrt(self._variance)

    @property
    def mean_g(self) -> float:
        """Return the mean of |f| / g over the quality window (1 before any sample)."""
        return self._mean_g
