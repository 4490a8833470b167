"""
Learning the airframe in flight: a Kalman filter on three coefficients of the model.

A base file written from a spec sheet is often far off (the Matrice 100's predicts 290 W
of hover where it draws 477 W), and even a fitted file drifts with the season, the
battery and the payload. :class:`AirframeLearner` learns, per battery sample, the four
corrections one flight can identify and that matter most:

- ``hover_power_scale`` k_h scales the rotor power: C1, C2, C3 of (Q) and C6 of (R), (S);
- ``forward_power_offset`` f adds f P_h (V / 10 m/s)^2 to level flight, P_h the model's
  hover power: C2 of (Q) grows by f P_h / 100 (an h^2 term, since on the fitting flights
  of the Matrice 100 the base file's error grows with the square of the speed, not its
  cube; the parasite term C5 is left as it is);
- ``climb_power_scale`` k_c scales the power of climbs beyond hover: C7, C8 and C9 of
  (R) together, so that 4 C7 / C9 and 4 C8 / C9 stay and the climb part of (B5) scales
  by k_c;
- ``descent_power_scale`` k_d scales the power of descents beyond hover the same way:
  C7, C8 and C9 of (S). A descent teaches k_d alone, as a regime of its own: where the
  base file is far off (the Matrice 100's predicts less than hover for a descent that
  costs more) it would teach the hover scale the opposite of the truth, and a rotor in
  its own wake is not a hover's.

The adapted model is (B5) with those coefficients (:func:`adapted_coefficients`), so the
endurance, the mission estimates and ``uav-power plan`` evaluate it as any other.

**The filter.** The measured power less the parasite power is linear in (k_h, f, k_c, k_d)
with regressors (rotor power, P_h (V / 10)^2, climb power, descent power) of the
unadapted model (the climb's regressor is 0 in a descent and the descent's in a climb). A
Kalman filter tracks them as random walks: each gains a variance of
``learning.drift_per_hour``^2 per hour, never beyond its prior (the base file's
``*_sd``), which is also where it starts: the prior regularises toward the base file.
Each battery sample is a measurement with the variance of ``learning.power_noise_fraction``
times the hover power, squared, for one second of data (so that the rate of the battery
messages does not change how fast it learns); a residual beyond four standard deviations
of its prediction is clipped there (a current spike teaches little).

**What teaches what.** Only in the air (:func:`.airborne.in_the_air`) and in steady
flight (the dynamic terms within ``learning.max_dynamic_fraction`` of the steady power;
the learner is given the measured power less those terms), and each coefficient only
where the data identify it, by the fits' regimes (:class:`.dataset.Thresholds`): hover
teaches k_h alone, level forward flight k_h and f, a vertical climb k_h and k_c, a
vertical descent k_d alone; the others are held at their means for that sample (their
terms are in the prediction, and the update leaves them be). The rotor power is part of
hover, level flight and climbs, so each teaches the hover scale, and the prior variances
split a residual between the values it can teach: a take-off's climb, with the hover
scale still uncertain, mostly teaches the hover scale.
"""

from dataclasses import dataclass
import math
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from .coefficients import Coefficients
from .integrals import energy_bias
from .namespaces import LearningSettings
from .parameters import default_of, PARAMETERS_BY_NAME, Scalar
from .regime_rule import MIN_REGIME_SAMPLES, regime_of, Thresholds
from .robust import robust_sd

_isfinite = math.isfinite

#: The speed at which ``forward_power_offset`` is the extra power over the hover power.
REFERENCE_SPEED_MPS = 10.0
#: The learned values, in the order of the filter's state.
NAMES = ('hover_power_scale', 'forward_power_offset', 'climb_power_scale',
         'descent_power_scale')
#: A residual beyond this many standard deviations of its prediction is clipped there.
CLIP_SIGMA = 4.0
#: The measurement's noise is stated for one second of data; intervals are clipped here.
_INTERVAL_RANGE_S = (0.01, 1.0)
_THRESHOLDS = Thresholds()
#: How far inside an exclusive minimum a learned value stays (a scale this small leaves
#: its part as good as nothing).
_INSIDE_EXCLUSIVE = 1e-3


def _value_range(name: str) -> Tuple[float, float]:
    spec = PARAMETERS_BY_NAME[f'learning.{name}']
    low = spec.minimum or 0.0
    high = spec.maximum if spec.maximum is not None else math.inf
    return (low + _INSIDE_EXCLUSIVE if spec.exclusive_minimum else low), high


#: The learned values stay within the parameter table's ranges (a learned file must load).
VALUE_RANGES = tuple(_value_range(name) for name in NAMES)


#: The learned values (or their standard deviations), in the order of :data:`NAMES`.
Values = Tuple[float, float, float, float]


@dataclass(frozen=True)
class LearnedState:
    """
    What has been learned: the three values, their standard deviations, how and when.

    :ivar values: (k_h, f, k_c, k_d), see the module docstring.
    :ivar sd: their standard deviations.
    :ivar samples: battery samples learned from.
    :ivar learned_on: UTC time the state was written ('' when never).
    """

    values: Values = tuple(default_of(f'learning.{name}') for name in NAMES)
    sd: Values = tuple(default_of(f'learning.{name}_sd') for name in NAMES)
    samples: int = 0
    learned_on: str = ''

    @classmethod
    def from_settings(cls, settings: LearningSettings) -> 'LearnedState':
        """Read the state from the ``learning.*`` settings."""
        return cls(values=tuple(float(getattr(settings, n)) for n in NAMES),  # type: ignore
                   sd=tuple(float(getattr(settings, f'{n}_sd')) for n in NAMES),  # type: ignore
                   samples=settings.samples, learned_on=settings.learned_on)

    def parameter_values(self) -> Dict[str, Scalar]:
        """Return the state as parameter values (``learning.*``), as a learned file holds."""
        values: Dict[str, Scalar] = {'learning.samples': self.samples,
                                     'learning.learned_on': self.learned_on}
        for name, value, sd in zip(NAMES, self.values, self.sd):
            values[f'learning.{name}'] = value
            values[f'learning.{name}_sd'] = sd
        return values

    @property
    def neutral(self) -> bool:
        """Whether the values leave the model as it is (1, 0, 1, 1)."""
        return self.values == (1.0, 0.0, 1.0, 1.0)


#: The state that leaves a model unchanged.
NEUTRAL = LearnedState()


def adapted_coefficients(forward: Coefficients, descent: Coefficients,
                         values: Sequence[float]) -> Tuple[Coefficients, Coefficients]:
    """
    Return the coefficients (climbs and level flight, descents) with learned values.

    :param forward: C1..C9 of level flight and climbs (the unadapted model).
    :param descent: C1..C9 whose C7..C9 serve descents.
    :param values: (k_h, f, k_c, k_d).
    """
    k_h, offset, k_c, k_d = values
    hover = forward.c1 + forward.c3
    extra_c2 = offset * hover / REFERENCE_SPEED_MPS ** 2

    def adapt(c: Coefficients, climb: float) -> Coefficients:
        return Coefficients(c.c1 * k_h, c.c2 * k_h + extra_c2, c.c3 * k_h, c.c4, c.c5,
                            c.c6 * k_h, c.c7 * climb, c.c8 * climb, c.c9 * climb)

    return adapt(forward, k_c), adapt(descent, k_d)


@dataclass(frozen=True)
class LearningOptions:
    """
    How the learner learns (``learning.*``).

    :ivar prior_sd: the standard deviations of the prior, the cap of the variances.
    :ivar power_noise_fraction: one second's measurement noise over the hover power.
    :ivar drift_per_hour: the standard deviation gained per square-root hour.
    :ivar flight_to_flight_fraction: the share of the prior variance that is the spread
        between flights (:func:`next_flight`).
    """

    prior_sd: Values
    power_noise_fraction: float
    drift_per_hour: float
    flight_to_flight_fraction: float = 0.0

    @classmethod
    def from_settings(cls, settings: LearningSettings) -> 'LearningOptions':
        """Read the options from the ``learning.*`` settings."""
        return cls(prior_sd=LearnedState.from_settings(settings).sd,
                   power_noise_fraction=settings.power_noise_fraction,
                   drift_per_hour=settings.drift_per_hour,
                   flight_to_flight_fraction=settings.flight_to_flight_fraction)


def next_flight(state: LearnedState, options: LearningOptions) -> LearnedState:
    """
    Return the state a new flight starts from, after the flight that ended in ``state``.

    Each value is the airframe's plus the flight's own deviation: the prior's variance P
    (the file's ``*_sd`` squared, about the neutral value n) is phi P of spread between
    flights and (1 - phi) P of uncertainty about the airframe, phi being
    ``learning.flight_to_flight_fraction``. A flight's learned (m, v) holds the prior; what
    its data said alone has the precision 1/v - 1/P about m_d = (m/v - n/P) / (1/v - 1/P).
    Of the airframe, that says m_d with the variance v_d + phi P. The airframe's posterior
    (its prior N(n, (1 - phi) P) with that) plus a new flight's spread phi P is where the
    next flight starts. phi = 0 keeps (m, v) as it is; phi = 1 starts every flight afresh
    from the prior. A fitted file's prior is the spread of its flights about the fit, and
    its airframe is known from all of them: ``uav-power fit`` writes 1 - 1 / its flights.
    """
    phi = options.flight_to_flight_fraction
    if phi <= 0.0:
        return state
    values, sds = [], []
    for neutral, m, sd, prior in zip(NEUTRAL.values, state.values, state.sd, options.prior_sd):
        big = prior * prior
        v = min(sd * sd, big)
        data_precision = max(1.0 / v - 1.0 / big, 0.0) if v > 0.0 else math.inf
        if phi >= 1.0 or data_precision == 0.0:
            airframe_mean, airframe_var = neutral, (1.0 - phi) * big
        elif math.isinf(data_precision):
            airframe_mean, airframe_var = m, 0.0
        else:
            data_mean = (m / v - neutral / big) / data_precision
            precision = data_precision / (1.0 + phi * big * data_precision)
            airframe_var = 1.0 / (1.0 / ((1.0 - phi) * big) + precision)
            airframe_mean = airframe_var * (neutral / ((1.0 - phi) * big)
                                            + precision * data_mean)
        values.append(airframe_mean)
        sds.append(math.sqrt(airframe_var + phi * big))
    return LearnedState(values=tuple(values), sd=tuple(sds),  # type: ignore[arg-type]
                        samples=state.samples, learned_on=state.learned_on)


#: The regimes that teach, and the values each teaches (by their index in :data:`NAMES`).
TEACHES = {'hover': (0,), 'forward': (0, 1), 'climb': (0, 2), 'descent': (3,)}


#: What a steady sample of each regime of the fits (:func:`.dataset.regime_of`) teaches.
_TAUGHT_IN = {'hover': 'hover', 'forward': 'forward', 'ascent': 'climb',
              'descent': 'descent'}


def taught(horizontal_mps: float, vertical_mps: float) -> Optional[str]:
    """Return the regime a steady sample at this velocity teaches in, or None."""
    return _TAUGHT_IN.get(regime_of(horizontal_mps, vertical_mps, _THRESHOLDS))


class AirframeLearner:
    """The Kalman filter of the module docstring; ``state`` is what it has learned."""

    def __init__(self, start: LearnedState, options: LearningOptions) -> None:
        """Start from a state (a base file's prior or a learned file), uncorrelated."""
        self.options = options
        self._prior_var = [sd * sd for sd in options.prior_sd]
        self._mean: List[float] = list(start.values)
        self._cov: List[List[float]] = [[0.0] * len(NAMES) for _ in NAMES]
        for i, (sd, prior) in enumerate(zip(start.sd, options.prior_sd)):
            self._cov[i][i] = min(sd, prior) ** 2
        self._samples = start.samples
        self._learned_on = start.learned_on
        self._stamp_s = math.nan
        self.last_taught: Optional[str] = None

    @property
    def values(self) -> Values:
        """Return the learned (k_h, f, k_c, k_d)."""
        return tuple(self._mean)  # type: ignore[return-value]

    @property
    def sd(self) -> Values:
        """Return their standard deviations."""
        return tuple(math.sqrt(max(row[i], 0.0))  # type: ignore[return-value]
                     for i, row in enumerate(self._cov))

    @property
    def samples(self) -> int:
        """Return the battery samples learned from (this flight and before)."""
        return self._samples

    def state(self, *, learned_on: Optional[str] = None) -> LearnedState:
        """Return what has been learned (``learned_on``: stamp it with that time)."""
        return LearnedState(values=self.values, sd=self.sd, samples=self._samples,
                            learned_on=self._learned_on if learned_on is None else learned_on)

    def reconfigure(self, options: LearningOptions) -> None:
        """Adopt new options; what was learned is kept (variances capped by the new prior)."""
        self.options = options
        self._prior_var = [sd * sd for sd in options.prior_sd]
        self._cap()

    def _cap(self) -> None:
        """Scale each value's row and column so that its variance is at most its prior's."""
        cov = self._cov
        for i, variance in enumerate(self._prior_var):
            if cov[i][i] > variance:
                scale = math.sqrt(variance / cov[i][i])
                for j, row in enumerate(cov):
                    cov[i][j] *= scale
                    row[i] *= scale

    def _predict(self, stamp_s: float) -> float:
        """Let the time since the last sample pass; return that interval (s, clipped)."""
        last, self._stamp_s = self._stamp_s, stamp_s
        dt = stamp_s - last  # NaN before the first sample
        low, high = _INTERVAL_RANGE_S
        if not dt > 0.0:
            return high
        drift = self.options.drift_per_hour
        if drift > 0.0:
            gain = drift * drift * dt / 3600.0
            over = False
            for i, (row, prior) in enumerate(zip(self._cov, self._prior_var)):
                row[i] += gain
                over = over or row[i] > prior
            if over:  # _cap changes only a variance above its prior's
                self._cap()
        return low if dt < low else (high if dt > high else dt)

    def update(self, stamp_s: float, measured_w: float, *, rotor_w: float, parasite_w: float,
               vertical_w: float, hover_w: float, horizontal_mps: float, vertical_mps: float,
               steady: bool, airborne: bool) -> Optional[str]:
        """
        Learn from one battery sample; return the regime it taught in, or None.

        :param measured_w: the measured power.
        :param rotor_w: the unadapted model's rotor power at the sample's horizontal speed.
        :param parasite_w: its parasite power there.
        :param vertical_w: its power of vertical flight beyond hover at the vertical speed.
        :param hover_w: its hover power.
        :param horizontal_mps: the (air-relative) horizontal speed.
        :param vertical_mps: the (air-relative) vertical speed, up positive.
        :param steady: whether the dynamic terms are within their share of the power.
        :param airborne: whether the sample counts as in the air.
        """
        interval = self._predict(stamp_s)
        self.last_taught = None
        if not (airborne and steady and math.isfinite(measured_w)):
            return None
        regime = taught(horizontal_mps, vertical_mps)
        if regime is None:
            return None
        # Once per battery message, so written out: the regime teaches one value or two.
        ratio = horizontal_mps / REFERENCE_SPEED_MPS
        climb = vertical_w if vertical_mps > 0.0 else 0.0
        regressors = (rotor_w, hover_w * ratio * ratio, climb, vertical_w - climb)
        active = TEACHES[regime]
        a, b = active[0], active[-1]
        r_a = regressors[a]
        r_b = regressors[b] if b != a else 0.0
        if not (_isfinite(r_a) and _isfinite(r_b)) or not (r_a or r_b):
            return None
        mean, cov = self._mean, self._cov
        # The others are held at their means: their terms are in the prediction.
        predicted = (parasite_w + mean[0] * regressors[0] + mean[1] * regressors[1]
                     + mean[2] * regressors[2] + mean[3] * regressors[3])
        column = [row[a] * r_a + row[b] * r_b for row in cov] if b != a else \
            [row[a] * r_a for row in cov]
        noise = self.options.power_noise_fraction * hover_w
        innovation_var = column[a] * r_a + column[b] * r_b + noise * noise / interval
        limit = CLIP_SIGMA * math.sqrt(innovation_var)
        residual = min(max(measured_w - predicted, -limit), limit)
        for i, row in enumerate(cov):
            gain = column[i] / innovation_var
            if gain:
                cov[i] = [x - gain * c for x, c in zip(row, column)]
                low, high = VALUE_RANGES[i]
                value = mean[i] + gain * residual
                mean[i] = low if value < low else (high if value > high else value)
        self._samples += 1
        self.last_taught = regime
        return regime


#: The least prior standard deviation a fit writes, and the least flights it is told
#: from (each flight's bias in a regime from at least :data:`.fleet_report.MIN_REGIME_SAMPLES`).
MIN_FITTED_SD = 0.02
MIN_FITTED_FLIGHTS = 3
#: How much one second teaches a fitted file (``learning.power_noise_fraction``, which a
#: fit writes): what is left of a fitted model's error lasts for seconds (a take-off's
#: climb, a gust), so a second teaches it less than a spec sheet's. Chosen on the fitting
#: flights' date folds (evaluation/learning_folds.py --flights fitting, of 0.15, 0.3, 0.6).
FITTED_NOISE_FRACTION = 0.3
#: The regime of the fits that tells the spread of each learned value.
PRIOR_REGIMES = {'hover_power_scale': 'hover', 'forward_power_offset': 'forward',
                 'climb_power_scale': 'ascent', 'descent_power_scale': 'descent'}


def fitted_prior(stamp_s: NDArray[np.float64], measured_w: NDArray[np.float64],
                 predicted_w: NDArray[np.float64], level_w: NDArray[np.float64],
                 regimes: NDArray[np.str_], flight_sizes: Sequence[int]) -> Dict[str, float]:
    """
    Return the prior a fitted file gives the learning: how much flights differ from it.

    Per flight and regime, the bias b = measured / predicted energy - 1 of the fitted
    model (:func:`.fleet_report.energy_bias`, the fleet report's time integrals); the prior
    standard deviation of each value is the robust standard deviation
    (:func:`.robust.robust_sd`) of those biases over the flights, at least
    :data:`MIN_FITTED_SD`: the hover scale's from the hover samples, the forward offset's
    from forward flight (a bias of b at the speeds flown is taken as an offset of b: the
    offset is a share of the hover power at 10 m/s, about a cruise's power), the climb
    and descent scales' from the climbs and the descents, over the vertical part of their
    energy (a bias of b over the energy E is one of b E / (E - E_level) of that part).
    That spread is between flights, and the fit knows the airframe from N of them:
    ``flight_to_flight_fraction`` is 1 - 1/N (N the fewest flights a value was told
    from; :func:`next_flight`), and ``power_noise_fraction`` :data:`FITTED_NOISE_FRACTION`.

    :param stamp_s: the fitting samples' stamps.
    :param measured_w: their measured power.
    :param predicted_w: the fitted model's prediction.
    :param level_w: its prediction at the same horizontal speed, level.
    :param regimes: each sample's regime (:func:`.dataset.classify`).
    :param flight_sizes: the samples of each flight, in order.
    :returns: ``learning.*_sd`` values, for the regimes with enough flights, and with
        any, ``learning.flight_to_flight_fraction`` and ``learning.power_noise_fraction``.
    """
    bounds = np.cumsum([0, *flight_sizes])
    prior: Dict[str, float] = {}
    told_from: List[int] = []
    for name, regime in PRIOR_REGIMES.items():
        biases = []
        for start, end in zip(bounds[:-1], bounds[1:]):
            mask = regimes[start:end] == regime
            if np.count_nonzero(mask) < MIN_REGIME_SAMPLES:
                continue
            stamps = stamp_s[start:end]
            bias = energy_bias(stamps, measured_w[start:end], predicted_w[start:end], mask)
            if regime in ('ascent', 'descent'):
                # Over the vertical part: a bias b over the energy E is b E / (E - E_level).
                level = energy_bias(stamps, predicted_w[start:end], level_w[start:end], mask)
                bias = bias * (1.0 + level) / level if level != 0.0 else math.nan
            if math.isfinite(bias):
                biases.append(bias)
        if len(biases) >= MIN_FITTED_FLIGHTS:
            spread = robust_sd(biases)
            if math.isfinite(spread):
                most = PARAMETERS_BY_NAME[f'learning.{name}_sd'].maximum or math.inf
                prior[f'learning.{name}_sd'] = min(max(spread, MIN_FITTED_SD), most)
                told_from.append(len(biases))
    if told_from:
        # The spread is between flights; the airframe is known to about 1 / N of it.
        prior['learning.flight_to_flight_fraction'] = 1.0 - 1.0 / min(told_from)
        prior['learning.power_noise_fraction'] = FITTED_NOISE_FRACTION
    return prior


def with_state(values: Mapping[str, Scalar], state: LearnedState) -> Dict[str, Scalar]:
    """Return parameter values with the learned state in place of theirs."""
    return dict(values, **state.parameter_values())


__all__ = ['adapted_coefficients', 'AirframeLearner', 'LearnedState', 'LearningOptions',
           'fitted_prior', 'NAMES', 'NEUTRAL', 'next_flight', 'REFERENCE_SPEED_MPS', 'TEACHES',
           'taught', 'with_state']
