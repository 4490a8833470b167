"""
Calibrate an airframe on flight samples: every fit, its metrics, and the fitted values.

This is the logic of ``uav-power fit`` without any file or bag: samples in, a report
(plain dict, JSON-ready) and the parameter values of the fitted airframe out.
"""

from dataclasses import asdict, dataclass
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from .coefficients import Coefficients, coefficients_from_airframe
from .config import ModelConfig
from .dataset import AlignedFlight, classify, regime_counts, REGIME_NAMES, Thresholds
from .energy import optimal_speeds
from .errors import FitError
from .fitting import (
    BIN_WIDTH, binned_metrics, coefficient_dict, fit_forward, fit_generic, fit_liu2017,
    fit_vertical, FitOptions, liu_dict, predict_proposed, ProposedCoefficients, summarise)
from .liu2017 import liu2017_power, Liu2017Coefficients
from .power_model import PowerModel

FloatArray = NDArray[np.float64]

FORWARD_NAMES = ('c1', 'c2', 'c3', 'c4', 'c5')
VERTICAL_NAMES = ('c6', 'c7', 'c8', 'c9')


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
    proposed: ProposedCoefficients
    liu2017: Liu2017Coefficients


def _start(config: ModelConfig) -> ProposedCoefficients:
    if config.fitted is not None:
        f = config.fitted
        return ProposedCoefficients(f.forward, f.ascent, f.descent, f.reference_weight_n)
    weight = config.airframe.mass_kg * config.airframe.gravity_mps2
    unloaded = config.airframe.with_payload(0.0)
    c = coefficients_from_airframe(unloaded)
    return ProposedCoefficients(c, c, c, weight)


def _regime_samples(samples: AlignedFlight, regimes: np.ndarray) -> Dict[str, AlignedFlight]:
    forward = samples.select((regimes == 'forward') | (regimes == 'hover'))
    ascent = samples.select((regimes == 'ascent') | (regimes == 'hover'))
    descent = samples.select((regimes == 'descent') | (regimes == 'hover'))
    return {'forward': forward, 'ascent': ascent, 'descent': descent, 'generic': samples}


def _axis(regime: str, samples: AlignedFlight) -> np.ndarray:
    if regime == 'forward':
        return samples.horizontal_speed_mps
    return np.abs(samples.vertical_speed_mps)


def _direction(regime: str, speed: FloatArray) -> Tuple[FloatArray, FloatArray]:
    zero = np.zeros_like(speed)
    if regime == 'forward':
        return speed, zero
    return zero, (-speed if regime == 'descent' else speed)


def calibrate(samples: AlignedFlight, config: ModelConfig, *,
              options: Optional[FitOptions] = None,
              thresholds: Thresholds = Thresholds(), write: str = 'auto') -> Calibration:
    """
    Fit every model on airborne ``samples`` and build the report and the fitted values.

    :param write: which proposed coefficients go into the parameter file: ``regimes``
        (the paper's per-regime fits), ``generic`` (the joint fit) or ``auto`` (whichever
        has the lower RMSE on all samples).
    """
    options = options or FitOptions(variant=config.vertical_variant)
    start = _start(config)
    regimes = classify(samples, thresholds)
    parts = _regime_samples(samples, regimes)
    reasons: Dict[str, str] = {}

    fits = {'forward': fit_forward(parts['forward'], start, options),
            'ascent': fit_vertical(parts['ascent'], start, options, descent=False),
            'descent': fit_vertical(parts['descent'], start, options, descent=True),
            'generic': fit_generic(samples, start, options)}
    reasons.update({name: fit.reason for name, fit in fits.items()})
    forward, ascent, descent = (fits[n].coefficients for n in ('forward', 'ascent', 'descent'))
    per_regime = ProposedCoefficients(forward or start.forward, ascent or start.ascent,
                                      descent or start.descent, start.reference_weight_n)
    joint = fits['generic'].coefficients
    generic = (ProposedCoefficients(joint, joint, joint, start.reference_weight_n)
               if joint is not None else None)
    fitted_flags = {'forward': forward is not None, 'ascent': ascent is not None,
                    'descent': descent is not None, 'generic': generic is not None}

    liu: Dict[str, Optional[Liu2017Coefficients]] = {}
    liu_reasons: Dict[str, str] = {}
    for name, part in parts.items():
        liu[name], liu_reasons[name] = fit_liu2017(part, config.liu2017, options)

    def proposed_prediction(coeffs: ProposedCoefficients, part: AlignedFlight) -> np.ndarray:
        return predict_proposed(coeffs.forward, coeffs.ascent, coeffs.descent,
                                part.horizontal_speed_mps, part.vertical_speed_mps,
                                part.weight_n / coeffs.reference_weight_n,
                                variant=options.variant)

    report_regimes: Dict[str, Any] = {}
    reference_weight = float(np.median(samples.weight_n)) if len(samples) else \
        start.reference_weight_n
    for name, part in parts.items():
        entry: Dict[str, Any] = {}
        coeffs = generic if name == 'generic' and generic is not None else per_regime
        if name == 'generic' and generic is None:
            coeffs = start
        measured = part.measured_power_w
        if name == 'generic':
            curve_p = curve_l = None
            extra_p = extra_l = extra_c = {}
        else:
            def curve_p(speed: FloatArray, coeffs: ProposedCoefficients = coeffs,
                        name: str = name) -> FloatArray:
                h, v = _direction(name, speed)
                return predict_proposed(coeffs.forward, coeffs.ascent, coeffs.descent, h, v,
                                        np.full(speed.shape, reference_weight
                                                / coeffs.reference_weight_n),
                                        variant=options.variant)
            liu_c = liu[name] or config.liu2017

            def curve_l(speed: FloatArray, liu_c: Liu2017Coefficients = liu_c,
                        name: str = name) -> FloatArray:
                h, v = _direction(name, speed)
                return liu2017_power(liu_c, reference_weight, h, v)
            axis = _axis(name, part)
            mean = float(np.mean(measured)) if measured.size else float('nan')
            extra_p = binned_metrics(axis, measured, curve_p, BIN_WIDTH[name],
                                     options.min_bin_samples)
            extra_l = binned_metrics(axis, measured, curve_l, BIN_WIDTH[name],
                                     options.min_bin_samples)

            def curve_c(speed: FloatArray, mean: float = mean) -> FloatArray:
                return np.full(speed.shape, mean)
            extra_c = binned_metrics(axis, measured, curve_c, BIN_WIDTH[name],
                                     options.min_bin_samples)
        if name == 'generic':
            names = FORWARD_NAMES + VERTICAL_NAMES
            proposed_coefficients = coefficient_dict(coeffs.ascent, names)
        elif name == 'forward':
            proposed_coefficients = coefficient_dict(coeffs.forward, FORWARD_NAMES)
        else:
            proposed_coefficients = coefficient_dict(getattr(coeffs, name), VERTICAL_NAMES)
        has_samples = measured.size > 0
        entry['proposed'] = {
            'fitted': fitted_flags[name], 'reason': reasons[name],
            'coefficients': proposed_coefficients,
            'standard_errors': fits[name].standard_errors,
            **(summarise(measured, proposed_prediction(coeffs, part), extra_p)
               if has_samples else {'n_samples': 0})}
        liu_c = liu[name] or config.liu2017
        entry['liu2017'] = {
            'fitted': liu[name] is not None, 'reason': liu_reasons[name],
            'coefficients': liu_dict(liu_c),
            **(summarise(measured, liu2017_power(liu_c, part.weight_n,
                                                 part.horizontal_speed_mps,
                                                 part.vertical_speed_mps), extra_l)
               if has_samples else {'n_samples': 0})}
        mean = float(np.mean(measured)) if has_samples else float('nan')
        entry['constant'] = {
            'fitted': has_samples, 'reason': '' if has_samples else 'no samples',
            'coefficients': {'power_w': mean},
            **(summarise(measured, np.full(measured.shape, mean), extra_c)
               if has_samples else {'n_samples': 0})}
        report_regimes[name] = entry

    chosen_name = write
    if write == 'auto':
        rmse_regimes = _rmse(proposed_prediction(per_regime, samples), samples)
        rmse_generic = (_rmse(proposed_prediction(generic, samples), samples)
                        if generic is not None else np.inf)
        chosen_name = 'generic' if rmse_generic < rmse_regimes else 'regimes'
    chosen = generic if chosen_name == 'generic' and generic is not None else per_regime
    if chosen_name == 'generic' and generic is None:
        chosen_name = 'regimes'
    liu_written = liu['generic'] or config.liu2017

    plausibility = check_hover_plausible(
        samples.select(regimes == 'hover'),
        lambda part: proposed_prediction(chosen, part))
    values = _values(chosen, liu_written, options.variant)
    model = PowerModel(chosen.forward if chosen is per_regime else chosen.ascent,
                       variant=options.variant, descent=chosen.descent)
    af = config.airframe
    optimal = {}
    for name, (h_unit, v_unit, bound) in {
            'forward': (1.0, 0.0, af.max_forward_speed_mps),
            'ascent': (0.0, 1.0, af.max_ascent_speed_mps),
            'descent': (0.0, -1.0, min(af.max_descent_speed_mps,
                                       0.999 * model.max_valid_descent_speed_mps))}.items():
        def curve(v: FloatArray, h: float = h_unit, u: float = v_unit) -> FloatArray:
            return model.power_array(h * v, u * v)[0]
        best = optimal_speeds(curve, bound)
        optimal[name] = asdict(best)
    report = {
        'n_samples': len(samples),
        'regime_counts': regime_counts(regimes),
        'thresholds_mps': asdict(thresholds),
        'vertical_variant': options.variant,
        'loss': options.loss,
        'reference_weight_n': start.reference_weight_n,
        'written_coefficients': chosen_name,
        'plausibility': plausibility,
        'regimes': report_regimes,
        'optimal_speeds': optimal,
    }
    return Calibration(report, values, chosen, liu_written)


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


def _values(coeffs: ProposedCoefficients, liu: Liu2017Coefficients, variant: str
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


__all__: List[str] = ['Calibration', 'calibrate', 'REGIME_NAMES']
