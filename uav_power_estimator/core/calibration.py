"""
Calibrate an airframe on flight samples: every fit, its metrics, and the fitted values.

This is the logic of ``uav-power fit`` without any file or bag: samples in, a report
(plain dict, JSON-ready) and the parameter values of the fitted airframe out.
"""

from dataclasses import asdict, dataclass
import functools
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from .airframe import Airframe
from .coefficients import Coefficients, coefficients_from_airframe, FittedCoefficients
from .config import ModelConfig
from .dataset import AlignedFlight, classify, regime_counts
from .errors import FitError
from .evaluation import binned_metrics
from .fitting import (
    coefficient_dict, fit_forward, fit_generic, fit_liu2017, fit_subset, fit_vertical,
    FitOptions, liu_dict, predict_fitted, predict_proposed, regime_power_model, RegimeFit,
    summarise)
from .liu2017 import liu2017_power, Liu2017Coefficients
from .optimal_speeds import optimal_speeds
from .regime_rule import REGIME_NAMES, Thresholds
from .regimes import BIN_WIDTH, FIT_REGIMES, regime_samples, regime_velocity, speed_axis

FloatArray = NDArray[np.float64]

FORWARD_NAMES = ('c1', 'c2', 'c3', 'c4', 'c5')
VERTICAL_NAMES = ('c6', 'c7', 'c8', 'c9')
#: The coefficients each report entry lists.
REPORTED_NAMES = {'forward': FORWARD_NAMES, 'ascent': VERTICAL_NAMES,
                  'descent': VERTICAL_NAMES, 'generic': FORWARD_NAMES + VERTICAL_NAMES}


@dataclass
class Calibration:
    """
    The outcome of a calibration.

    :ivar report: JSON-ready dict (per regime and model: coefficients and metrics).
    :ivar values: parameter values to write over the base file.
    :ivar proposed: the per-regime coefficients written (at the reference weight).
    :ivar liu2017: the Liu coefficients written.
    """

    report: Dict[str, Any]
    values: Dict[str, Any]
    proposed: FittedCoefficients
    liu2017: Liu2017Coefficients


@dataclass(frozen=True)
class Fits:
    """
    Every fit of one calibration, before any report or choice.

    :ivar start: the coefficients the fits start from (and fall back to).
    :ivar regimes: each sample's regime name.
    :ivar parts: the samples of each fit (:func:`.regimes.regime_samples`).
    :ivar proposed: the fit of the proposed model per regime and ``generic``.
    :ivar per_regime: the paper's per-regime coefficients, the start where unfitted.
    :ivar generic: the joint fit's coefficients, or None when it was not fitted.
    :ivar liu2017: Liu's fitted coefficients per regime and ``generic``, None if unfitted.
    :ivar liu2017_reasons: why a Liu fit was not made, per regime (``''`` when it was).
    """

    start: FittedCoefficients
    regimes: NDArray[np.str_]
    parts: Dict[str, AlignedFlight]
    proposed: Dict[str, RegimeFit]
    per_regime: FittedCoefficients
    generic: Optional[FittedCoefficients]
    liu2017: Dict[str, Optional[Liu2017Coefficients]]
    liu2017_reasons: Dict[str, str]

    def proposed_for(self, name: str) -> FittedCoefficients:
        """Return the proposed coefficients a report entry scores (the start if unfitted)."""
        if name == 'generic':
            return self.generic if self.generic is not None else self.start
        return self.per_regime


def start_coefficients(config: ModelConfig) -> FittedCoefficients:
    """
    Return the coefficients the fits start from: the file's fitted ones, or the airframe's.

    Physical coefficients are mapped from the airframe without payload, at its weight.
    """
    if config.fitted is not None:
        return config.fitted
    weight = config.airframe.mass_kg * config.airframe.gravity_mps2
    c = coefficients_from_airframe(config.airframe.with_payload(0.0))
    return FittedCoefficients(c, c, c, weight)


#: Runs a list of ``(function, args)`` calls and returns their results in order: the
#: fits are independent, so an engine with workers may run them in parallel.
Runner = Callable[[Sequence[Tuple[Callable[..., Any], Tuple[Any, ...]]]], List[Any]]


def run_in_order(calls: Sequence[Tuple[Callable[..., Any], Tuple[Any, ...]]]) -> List[Any]:
    """Run the calls one after another, here (the default :data:`Runner`)."""
    return [function(*args) for function, args in calls]


def fit_all(samples: AlignedFlight, config: ModelConfig, *, options: FitOptions,
            thresholds: Thresholds = Thresholds(), runner: Runner = run_in_order) -> Fits:
    """
    Fit the proposed model per regime and jointly, and Liu's model per regime, on samples.

    :param samples: the airborne samples.
    :param config: the base configuration: start values and Liu's base coefficients.
    :param options: the fit options.
    :param thresholds: the regime classification thresholds.
    :param runner: runs the eight independent fits (in order here, or on workers).
    """
    start = start_coefficients(config)
    regimes = classify(samples, thresholds)
    parts = regime_samples(samples, regimes)
    # Each fit takes its own evenly spaced subset (fit_subset, idempotent): taken here, a
    # runner with workers sends them the subsets, not every sample.
    used = {name: fit_subset(part, options) for name, part in parts.items()}
    calls: List[Tuple[Callable[..., Any], Tuple[Any, ...]]] = [
        (fit_forward, (used['forward'], start, options)),
        (functools.partial(fit_vertical, descent=False), (used['ascent'], start, options)),
        (functools.partial(fit_vertical, descent=True), (used['descent'], start, options)),
        (fit_generic, (fit_subset(samples, options), start, options))]
    calls += [(fit_liu2017, (part, config.liu2017, options)) for part in used.values()]
    results = runner(calls)
    proposed = dict(zip(('forward', 'ascent', 'descent', 'generic'), results[:4]))
    forward, ascent, descent = (proposed[n].coefficients for n in FIT_REGIMES)
    per_regime = FittedCoefficients(forward or start.forward, ascent or start.ascent,
                                    descent or start.descent, start.reference_weight_n)
    joint = proposed['generic'].coefficients
    generic = (FittedCoefficients(joint, joint, joint, start.reference_weight_n)
               if joint is not None else None)
    liu: Dict[str, Optional[Liu2017Coefficients]] = {}
    liu_reasons: Dict[str, str] = {}
    for name, (coefficients, reason) in zip(parts, results[4:]):
        liu[name], liu_reasons[name] = coefficients, reason
    return Fits(start, regimes, parts, proposed, per_regime, generic, liu, liu_reasons)


def _curves(fits: Fits, name: str, reference_weight_n: float, base_liu: Liu2017Coefficients,
            variant: str) -> Tuple[Callable[[FloatArray], FloatArray],
                                   Callable[[FloatArray], FloatArray]]:
    """Return the proposed and Liu curves of a regime along its speed axis at one weight."""
    coeffs = fits.proposed_for(name)
    liu = fits.liu2017[name] or base_liu

    def proposed(speed: FloatArray) -> FloatArray:
        h, v = regime_velocity(name, speed)
        return predict_proposed(coeffs.forward, coeffs.ascent, coeffs.descent, h, v,
                                np.full(speed.shape,
                                        reference_weight_n / coeffs.reference_weight_n),
                                variant=variant)

    def liu_curve(speed: FloatArray) -> FloatArray:
        h, v = regime_velocity(name, speed)
        return liu2017_power(liu, reference_weight_n, h, v)
    return proposed, liu_curve


def _entry(fitted: bool, reason: str, coefficients: Dict[str, float], measured: FloatArray,
           predicted: Callable[[], FloatArray], binned: Dict[str, float],
           **extra: Any) -> Dict[str, Any]:
    """One model's report entry: whether it was fitted, why not, its values and metrics."""
    metrics = (summarise(measured, predicted(), binned) if measured.size
               else {'n_samples': 0})
    return {'fitted': fitted, 'reason': reason, 'coefficients': coefficients, **extra,
            **metrics}


def regime_report(fits: Fits, samples: AlignedFlight, config: ModelConfig, *,
                  options: FitOptions) -> Dict[str, Any]:
    """
    Score every model on each regime's samples: the report's ``regimes`` entry.

    Each regime has the proposed model, Liu's model and the constant mean, with point
    metrics on the samples and binned metrics (:func:`.evaluation.binned_metrics`) of the
    curves at the samples' median weight; ``generic`` has point metrics only.
    """
    reference_weight = (float(np.median(samples.weight_n)) if len(samples)
                        else fits.start.reference_weight_n)
    report: Dict[str, Any] = {}
    for name, part in fits.parts.items():
        measured = part.measured_power_w
        mean = float(np.mean(measured)) if measured.size else float('nan')
        binned: Dict[str, Dict[str, float]] = {'proposed': {}, 'liu2017': {}, 'constant': {}}
        if name != 'generic':
            curve_p, curve_l = _curves(fits, name, reference_weight, config.liu2017,
                                       options.variant)
            axis = speed_axis(name, part)

            def constant(speed: FloatArray, mean: float = mean) -> FloatArray:
                return np.full(speed.shape, mean)
            for model, curve in (('proposed', curve_p), ('liu2017', curve_l),
                                 ('constant', constant)):
                binned[model] = binned_metrics(axis, measured, curve, width=BIN_WIDTH[name],
                                               min_samples=options.min_bin_samples)
        coeffs = fits.proposed_for(name)
        shown = coeffs.ascent if name == 'generic' else getattr(coeffs, name)
        fitted = fits.proposed[name].coefficients is not None
        liu = fits.liu2017[name] or config.liu2017
        report[name] = {
            'proposed': _entry(
                fitted, fits.proposed[name].reason,
                coefficient_dict(shown, REPORTED_NAMES[name]), measured,
                lambda: predict_fitted(coeffs, part, variant=options.variant),
                binned['proposed'], standard_errors=fits.proposed[name].standard_errors),
            'liu2017': _entry(
                fits.liu2017[name] is not None, fits.liu2017_reasons[name], liu_dict(liu),
                measured, lambda: liu2017_power(liu, part.weight_n, part.horizontal_speed_mps,
                                                part.vertical_speed_mps),
                binned['liu2017']),
            'constant': _entry(
                bool(measured.size), '' if measured.size else 'no samples',
                {'power_w': mean}, measured, lambda: np.full(measured.shape, mean),
                binned['constant']),
        }
    return report


def choose(fits: Fits, samples: AlignedFlight, *, write: str, variant: str
           ) -> Tuple[str, FittedCoefficients]:
    """
    Choose the proposed coefficients to write: ``regimes``, ``generic`` or ``auto``.

    ``auto`` takes whichever has the lower RMSE on all samples; ``generic`` falls back to
    the per-regime fits when the joint fit was not made.

    :returns: the name of the choice (``regimes`` or ``generic``) and its coefficients.
    """
    if write == 'auto':
        rmse_regimes = _rmse(predict_fitted(fits.per_regime, samples, variant=variant),
                             samples)
        rmse_generic = (_rmse(predict_fitted(fits.generic, samples, variant=variant),
                              samples) if fits.generic is not None else np.inf)
        write = 'generic' if rmse_generic < rmse_regimes else 'regimes'
    if write == 'generic' and fits.generic is not None:
        return 'generic', fits.generic
    return 'regimes', fits.per_regime


def optimal_speed_report(chosen: FittedCoefficients, airframe: Airframe, *, variant: str
                         ) -> Dict[str, Any]:
    """
    Return the minimum-power and best-range speeds of each regime with the written model.

    Each regime's speed is bounded by the airframe's limit, and descents by the model's
    own bound of validity (:attr:`.power_model.PowerModel.max_valid_descent_speed_mps`).
    """
    model = regime_power_model(chosen.forward, chosen.ascent, chosen.descent,
                               variant=variant)
    bounds = {'forward': airframe.max_forward_speed_mps,
              'ascent': airframe.max_ascent_speed_mps,
              'descent': min(airframe.max_descent_speed_mps,
                             0.999 * model.max_valid_descent_speed_mps)}
    optimal = {}
    for name in FIT_REGIMES:
        def curve(speed: FloatArray, name: str = name) -> FloatArray:
            return model.power_array(*regime_velocity(name, speed))[0]
        optimal[name] = asdict(optimal_speeds(curve, bounds[name]))
    return optimal


def calibrate(samples: AlignedFlight, config: ModelConfig, *,
              options: Optional[FitOptions] = None,
              thresholds: Thresholds = Thresholds(), write: str = 'auto',
              runner: Runner = run_in_order) -> Calibration:
    """
    Fit every model on airborne ``samples`` and build the report and the fitted values.

    :func:`fit_all`, then :func:`regime_report`, :func:`choose`, the hover plausibility
    check (:func:`check_hover_plausible`) and :func:`optimal_speed_report`.

    :param write: which proposed coefficients go into the parameter file: ``regimes``
        (the paper's per-regime fits), ``generic`` (the joint fit) or ``auto`` (whichever
        has the lower RMSE on all samples).
    :param runner: runs the independent fits (see :func:`fit_all`).
    :raises FitError: when the chosen model's hover power is implausible.
    """
    options = options or FitOptions(variant=config.vertical_variant)
    fits = fit_all(samples, config, options=options, thresholds=thresholds, runner=runner)
    report_regimes = regime_report(fits, samples, config, options=options)
    chosen_name, chosen = choose(fits, samples, write=write, variant=options.variant)
    liu_written = fits.liu2017['generic'] or config.liu2017
    plausibility = check_hover_plausible(
        samples.select(fits.regimes == 'hover'),
        lambda part: predict_fitted(chosen, part, variant=options.variant))
    report = {
        'n_samples': len(samples),
        'regime_counts': regime_counts(fits.regimes),
        'thresholds_mps': asdict(thresholds),
        'vertical_variant': options.variant,
        'loss': options.loss,
        'reference_weight_n': fits.start.reference_weight_n,
        'written_coefficients': chosen_name,
        'plausibility': plausibility,
        'regimes': report_regimes,
        'optimal_speeds': optimal_speed_report(chosen, config.airframe,
                                               variant=options.variant),
    }
    return Calibration(report, _values(chosen, liu_written, options.variant), chosen,
                       liu_written)


#: The band around the data's own median hover power that a written model's hover
#: prediction must stay in: a fit outside it is refused, and nothing is written.
HOVER_PLAUSIBLE_BAND = (0.8, 1.25)


def check_hover_plausible(hover: AlignedFlight,
                          predict: Callable[[AlignedFlight], FloatArray]) -> Dict[str, Any]:
    """
    Refuse coefficients whose hover power leaves :data:`HOVER_PLAUSIBLE_BAND` of the data.

    The median of the predicted power over the hover samples is set against the median of
    their measured power. Without hover samples the check cannot be made, and the report
    says so.

    :param hover: the airborne samples classified as hover.
    :param predict: the written model's prediction for a set of samples.
    :returns: the report's ``plausibility`` entry.
    :raises FitError: when the predicted hover power is outside the band.
    """
    low, high = HOVER_PLAUSIBLE_BAND
    if len(hover) == 0:
        return {'checked': False, 'reason': 'no hover samples'}
    measured = float(np.median(hover.measured_power_w))
    predicted = float(np.median(predict(hover)))
    entry = {'checked': True, 'hover_measured_median_w': measured,
             'hover_predicted_median_w': predicted, 'band': [low, high]}
    if not (measured > 0 and low * measured <= predicted <= high * measured):
        raise FitError(f'the fitted model predicts {predicted:.0f} W of hover where the '
                       f'flights hovered at {measured:.0f} W (median), outside {low:g} to '
                       f'{high:g} x: refused, nothing written (outliers in the current? see '
                       '--outlier-sd and --loss)')
    return entry


def _rmse(predicted: np.ndarray, samples: AlignedFlight) -> float:
    return float(np.sqrt(np.mean((predicted - samples.measured_power_w) ** 2)))


def _values(coeffs: FittedCoefficients, liu: Liu2017Coefficients, variant: str
            ) -> Dict[str, Any]:
    values: Dict[str, Any] = {'model.coefficients': 'fitted',
                              'model.vertical_variant': variant,
                              'model.reference_weight_n': float(coeffs.reference_weight_n)}
    for name, value in coefficient_dict(coeffs.forward, FORWARD_NAMES).items():
        values[f'model.forward.{name}'] = value
    for regime in ('ascent', 'descent'):
        c: Coefficients = getattr(coeffs, regime)
        for name, value in coefficient_dict(c, VERTICAL_NAMES).items():
            values[f'model.{regime}.{name}'] = value
    for name, value in liu_dict(liu).items():
        values[f'liu2017.{name}'] = value
    return values


__all__: List[str] = ['Calibration', 'calibrate', 'choose', 'fit_all', 'Fits',
                      'optimal_speed_report', 'regime_report', 'REGIME_NAMES',
                      'start_coefficients']
