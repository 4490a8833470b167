"""
The fleet report's arithmetic: one row per flight, the anomaly rule, the likely reasons.

Pure: arrays in, numbers out. :mod:`..fleet` reads the flights (serially, in local
processes or on a Dask cluster) and calls these.

Per flight, over its samples in the air (those ``uav-power fit`` selects):
- airborne time: the sum of the intervals between consecutive samples no more than
  :data:`.integrals.MAX_GAP_S` apart; distance and energy: the trapezoid integrals of the
  horizontal speed and the measured power over the same intervals;
- the fleet model's power MAPE, and its signed energy bias: measured over predicted
  energy less 1, in %; the same bias over the hover samples alone and over the forward
  flight samples alone.

The anomaly rule: a flight is flagged when its energy bias, its hover bias or its
forward-flight bias lies more than ``k`` robust standard deviations from the fleet's
median of that bias (1.4826 times the median absolute deviation, at least
:data:`MIN_BIAS_SD_PCT`; ``k`` is :data:`DEFAULT_FLAG_SD` unless chosen).
"""

from dataclasses import dataclass
import math
from typing import Dict, List, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from .dataset import AlignedFlight, classify
from .integrals import counted_intervals, energy_bias, gap_integral
from .regime_rule import MIN_REGIME_SAMPLES
from .robust import robust_z

#: The anomaly rule's threshold, in robust standard deviations.
DEFAULT_FLAG_SD = 3.0
#: The least robust standard deviation of a bias the rule uses, percentage points: about
#: the accuracy of a power sensor, so that no flight is flagged for less than k points.
MIN_BIAS_SD_PCT = 1.0
#: A regime's excess over the fleet's that names it as the reason, percentage points.
REASON_MARGIN_PCT = 3.0

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FlightFigures:
    """
    What one flight's samples in the air say, without a model.

    :ivar samples: samples in the air.
    :ivar airborne_s: time in the air, s.
    :ivar distance_m: horizontal distance flown in the air, m.
    :ivar energy_wh: energy measured in the air, Wh.
    :ivar wh_per_km: energy per horizontal km.
    :ivar mean_power_w: mean measured power in the air.
    :ivar mean_speed_mps: mean horizontal speed in the air.
    """

    samples: int
    airborne_s: float
    distance_m: float
    energy_wh: float
    wh_per_km: float
    mean_power_w: float
    mean_speed_mps: float


def flight_figures(air: AlignedFlight) -> FlightFigures:
    """Return the model-free figures of a flight's samples in the air."""
    t = air.stamp_s
    if t.size < 2:
        return FlightFigures(int(t.size), 0.0, 0.0, 0.0, math.nan, math.nan, math.nan)
    dt, counted = counted_intervals(t)
    airborne = float(np.sum(dt[counted]))
    distance = gap_integral(t, air.horizontal_speed_mps)
    energy = gap_integral(t, air.measured_power_w) / 3600.0
    return FlightFigures(
        int(t.size), airborne, distance, energy,
        energy / (distance / 1000.0) if distance > 0.0 else math.nan,
        energy * 3600.0 / airborne if airborne > 0.0 else math.nan,
        distance / airborne if airborne > 0.0 else math.nan)


@dataclass(frozen=True)
class ModelFigures:
    """
    How a model fits one flight.

    :ivar power_mape_pct: mean |predicted - measured| / measured over the samples, %.
    :ivar energy_bias_pct: measured over predicted energy less 1, %.
    :ivar hover_bias_pct: the same over the hover samples (NaN with too few).
    :ivar forward_bias_pct: the same over the forward flight samples (NaN with too few).
    """

    power_mape_pct: float
    energy_bias_pct: float
    hover_bias_pct: float
    forward_bias_pct: float


def _bias(air: AlignedFlight, predicted: FloatArray, mask: NDArray[np.bool_]) -> float:
    return 100.0 * energy_bias(air.stamp_s, air.measured_power_w, predicted, mask)


def model_figures(air: AlignedFlight, predicted_w: FloatArray) -> ModelFigures:
    """Return a model's fit to one flight's samples in the air (``predicted_w`` each)."""
    measured = air.measured_power_w
    ok = measured > 0.0
    if not np.any(ok):
        return ModelFigures(math.nan, math.nan, math.nan, math.nan)
    mape = float(np.mean(np.abs(predicted_w[ok] - measured[ok]) / measured[ok]) * 100.0)
    everything = np.ones(measured.shape, dtype=bool)
    regimes = classify(air)
    by_regime = []
    for name in ('hover', 'forward'):
        mask = regimes == name
        by_regime.append(_bias(air, predicted_w, mask)
                         if np.count_nonzero(mask) >= MIN_REGIME_SAMPLES else math.nan)
    return ModelFigures(mape, _bias(air, predicted_w, everything), *by_regime)


def likely_reason(flight: ModelFigures, flagged_bias: str, fleet_hover_pct: float,
                  fleet_forward_pct: float) -> str:
    """
    Name what most likely made a flagged flight draw more (or less) than the model says.

    The flight's hover and forward-flight biases are set against the fleet's medians:
    - an excess in forward flight alone points to the air or the drag (wind, a payload
      or damage out in the airstream);
    - an excess in hover too points to the weight or the propulsion (a payload not
      recorded, a damaged propeller or motor);
    - a flight without enough of both says which it has.

    :param flagged_bias: the bias that flagged it: ``energy``, ``hover`` or ``forward``.
    """
    hover = flight.hover_bias_pct - fleet_hover_pct
    forward = flight.forward_bias_pct - fleet_forward_pct
    against = {'energy': flight.energy_bias_pct, 'hover': hover,
               'forward': forward}.get(flagged_bias, flight.energy_bias_pct)
    sign = 1.0 if against > 0.0 else -1.0
    air = ('wind or drag (a headwind, gusts, or a load or damage in the airstream)'
           if sign > 0.0 else 'a tailwind or less drag than the fleet')
    weight = ('weight or propulsion (a payload not recorded, a damaged propeller or motor)'
              if sign > 0.0 else 'a lighter vehicle than recorded')
    if math.isfinite(hover) and math.isfinite(forward):
        told = f'hover {hover:+.1f} %, forward flight {forward:+.1f} % against the fleet'
        if sign * forward > sign * hover + REASON_MARGIN_PCT:
            return f'{told}: {air}'
        return f'{told}: {weight}'
    if math.isfinite(forward):
        return f'forward flight {forward:+.1f} % against the fleet, no hover to compare: {air}'
    if math.isfinite(hover):
        return f'hover {hover:+.1f} % against the fleet, no forward flight to compare: {weight}'
    return (f'energy {flight.energy_bias_pct:+.1f} %; too little hover or forward flight to '
            'tell the weight from the air')


#: The biases the anomaly rule looks at, by the column they are reported in.
FLAG_COLUMNS = {'energy': 'energy_bias_pct', 'hover': 'hover_bias_pct',
                'forward': 'forward_bias_pct'}


def flag_flights(figures: Sequence[ModelFigures], *, k: float = DEFAULT_FLAG_SD
                 ) -> Tuple[FloatArray, List[str], NDArray[np.bool_]]:
    """
    Return each flight's largest robust z over its biases, which bias it is, and the flag.

    The biases are the whole flight's energy bias, its hover bias and its forward-flight
    bias, each against the fleet's (:func:`robust_z`): a wind that only shows in cruise
    is flagged even where the climbs and the hover dilute the whole flight's bias.
    """
    scores = {name: robust_z([getattr(f, column) for f in figures], floor=MIN_BIAS_SD_PCT)
              for name, column in FLAG_COLUMNS.items()}
    worst = np.full(len(figures), math.nan)
    which = [''] * len(figures)
    for name, z in scores.items():
        for i, value in enumerate(z):
            if math.isfinite(value) and not abs(value) <= abs(np.nan_to_num(worst[i])):
                worst[i], which[i] = value, name
    return worst, which, np.abs(np.nan_to_num(worst, nan=0.0)) > k


#: The least robust standard deviation of the packs' internal resistance the rule uses, as
#: a fraction of the fleet's median: a fleet of near-identical packs would otherwise flag a
#: few milliohm.
MIN_RESISTANCE_SD_FRACTION = 0.05


def flag_resistance(resistance_mohm: Sequence[float], *, k: float = DEFAULT_FLAG_SD
                    ) -> Tuple[FloatArray, NDArray[np.bool_]]:
    """
    Return each flight's robust z of its pack's internal resistance, and the flag.

    Only a high resistance is flagged (a pack that sags more than the fleet's): more than
    ``k`` robust standard deviations above the fleet's median, the deviation at least
    :data:`MIN_RESISTANCE_SD_FRACTION` of the median.
    """
    x = np.asarray(resistance_mohm, dtype=np.float64)
    finite = x[np.isfinite(x)]
    floor = MIN_RESISTANCE_SD_FRACTION * abs(float(np.median(finite))) if finite.size else 0.0
    z = robust_z(x, floor=floor)
    return z, np.nan_to_num(z, nan=0.0) > k


def battery_reason(resistance_mohm: float, fleet_mohm: float, z: float) -> str:
    """Name what a pack's high internal resistance most likely means."""
    return (f'internal resistance {resistance_mohm:.0f} mOhm against the median '
            f'{fleet_mohm:.0f} mOhm of the fleet (z {z:+.1f}): an aging, damaged or cold pack, '
            'which sags more under load')


def percentiles(values: Sequence[float]) -> Dict[str, float]:
    """Return the 5th, 50th and 95th percentiles of the finite values (NaN when none)."""
    x = np.asarray(values, dtype=np.float64)
    x = x[np.isfinite(x)]
    if not x.size:
        return {'p5': math.nan, 'p50': math.nan, 'p95': math.nan}
    p5, p50, p95 = np.percentile(x, [5.0, 50.0, 95.0])
    return {'p5': float(p5), 'p50': float(p50), 'p95': float(p95)}
