"""
Least-squares fits of the paper's forms (U), (V), (W), the generic model, and baselines.

* forward flight: C1..C5 of (Q) on hover and level-flight samples, eq. (U);
* vertical ascent and descent: C6..C9 of (R) and (S) on hover and vertical samples,
  eqs. (V) and (W);
* generic: C1..C5 and C7..C9 of (B5) jointly on every airborne sample (C6 = C1 + C3);
* Liu 2017: k1, k2, c2, c3, c4, c5, with a weak pull towards the base values, since its
  hover terms (k1 / k2 and c2 multiply the same T^1.5) are not separately identifiable;
* constant: the mean power.

Every fit uses scipy.optimize.least_squares with bounds that keep the coefficients
physical, and samples of different weight (payloads) are evaluated with the coefficients
scaled to their weight (:func:`.coefficients.scale_to_weight`). A regime with too few
samples or too narrow a speed range is not fitted, and a fit that is no better than the
constant baseline, or that predicts powers outside a plausible band, is refused.
"""

from dataclasses import asdict, dataclass, field, replace
from typing import Any, Callable, Dict, List, Literal, NamedTuple, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from .coefficients import Coefficients, FittedCoefficients, scale_to_weight
from .dataset import AlignedFlight, speed_bins
from .fitting_options import FitOptions
from .liu2017 import liu2017_power, liu2017_power_and_angle, Liu2017Coefficients
from .power_model import PowerModel
from .regimes import BIN_WIDTH

FloatArray = NDArray[np.float64]


def fit_subset(samples: AlignedFlight, options: FitOptions) -> AlignedFlight:
    """
    Return the samples a fit uses: all, or ``options.max_samples`` evenly spaced ones.

    :param samples: the samples of one fit.
    :param options: the fit options.
    """
    n = len(samples)
    if options.max_samples <= 0 or n <= options.max_samples:
        return samples
    return samples.select(np.unique(np.linspace(0, n - 1, options.max_samples).astype(int)))


def regime_power_model(forward: Coefficients, ascent: Coefficients, descent: Coefficients,
                       *, variant: str, weight_ratio: float = 1.0) -> PowerModel:
    """
    Build the model (B5) of per-regime coefficients.

    C1..C5 come from ``forward`` everywhere, C6..C9 from ``ascent`` for climbs and from
    ``descent`` for descents.

    :param weight_ratio: the weight flown over the coefficients' reference weight.
    """
    up = Coefficients(*forward.as_tuple()[:5], *ascent.as_tuple()[5:])
    down = Coefficients(*forward.as_tuple()[:5], *descent.as_tuple()[5:])
    return PowerModel(scale_to_weight(up, weight_ratio), variant=variant,
                      descent=scale_to_weight(down, weight_ratio))


def predict_proposed(forward: Coefficients, ascent: Coefficients, descent: Coefficients,
                     horizontal: FloatArray, vertical: FloatArray, weight_ratio: FloatArray,
                     *, variant: str) -> FloatArray:
    """Predict (B5) with per-regime coefficients, scaled to each sample's weight."""
    out = np.empty(np.shape(horizontal))
    for ratio in np.unique(weight_ratio):
        rows = weight_ratio == ratio
        model = regime_power_model(forward, ascent, descent, variant=variant,
                                   weight_ratio=float(ratio))
        out[rows] = model.power_array(horizontal[rows], vertical[rows])[0]
    return out


def predict_fitted(coefficients: FittedCoefficients, samples: AlignedFlight, *,
                   variant: str) -> FloatArray:
    """Predict (B5) with fitted coefficients at each of ``samples``' velocity and weight."""
    return predict_proposed(coefficients.forward, coefficients.ascent, coefficients.descent,
                            samples.horizontal_speed_mps, samples.vertical_speed_mps,
                            samples.weight_n / coefficients.reference_weight_n,
                            variant=variant)


def _metrics(measured: FloatArray, predicted: FloatArray) -> Dict[str, float]:
    error = predicted - measured
    positive = measured > 0
    return {
        'n_samples': int(measured.size),
        'mae_w': float(np.mean(np.abs(error))) if measured.size else float('nan'),
        'rmse_w': float(np.sqrt(np.mean(error ** 2))) if measured.size else float('nan'),
        'mape_pct': float(100.0 * np.mean(np.abs(error[positive]) / measured[positive]))
        if np.any(positive) else float('nan'),
    }


def _identifiable(speed: FloatArray, width: float, options: FitOptions) -> str:
    if speed.size < options.min_samples:
        return f'{speed.size} samples, fewer than {options.min_samples}'
    bins = speed_bins(speed, width)
    populated = [b for b in np.unique(bins)
                 if np.count_nonzero(bins == b) >= options.min_bin_samples]
    if len(populated) < options.min_bins:
        return (f'speeds span {len(populated)} populated bins of {width:g} m/s, fewer than '
                f'{options.min_bins}')
    return ''


class _Solution(NamedTuple):
    """One least-squares solve: the solution, its cost, standard errors, and a failure."""

    x: FloatArray
    cost: float
    errors: List[float]
    failure: str


#: The most function evaluations of one least-squares solve.
MAX_EVALUATIONS = 2000


def solver() -> Callable[..., Any]:
    """Return scipy.optimize.least_squares, imported on first use (0.3 s to import)."""
    from scipy.optimize import least_squares
    return least_squares


#: The losses of least_squares the fits offer.
LOSSES = ('linear', 'soft_l1', 'huber')


def _loss(name: str) -> Literal['linear', 'soft_l1', 'huber']:
    """Return a loss name as least_squares types it; refuse any other."""
    if name == 'linear':
        return 'linear'
    if name == 'soft_l1':
        return 'soft_l1'
    if name == 'huber':
        return 'huber'
    raise ValueError(f'unknown loss {name!r}; expected one of {", ".join(LOSSES)}')


def _solve(residuals: Callable[[FloatArray], FloatArray], x0: FloatArray, lower: FloatArray,
           upper: FloatArray, loss: str, f_scale: float) -> _Solution:
    """
    Solve one bounded least-squares problem.

    ``failure`` is ``''`` when least_squares converged, else why not: it stopped at
    :data:`MAX_EVALUATIONS` (status 0) or failed (status -1). A caller never uses such a
    solution: the regime keeps its base coefficients, and the report says why.
    """
    x0 = np.clip(x0, lower + 1e-12 * np.abs(lower) + 1e-12, upper - 1e-12 * np.abs(upper))
    scale = np.maximum(np.abs(x0), 1e-3)
    result = solver()(residuals, x0, bounds=(lower, upper), loss=_loss(loss),
                      f_scale=f_scale, x_scale=scale, max_nfev=MAX_EVALUATIONS)
    failure = '' if result.status > 0 else (
        f'least squares did not converge (status {result.status}: '
        f'{" ".join(str(result.message).split())})')
    return _Solution(result.x, float(np.sum(result.fun ** 2)),
                     standard_errors(np.asarray(result.jac), result.fun), failure)


def standard_errors(jacobian: FloatArray, residuals: FloatArray) -> List[float]:
    """
    Return the standard errors of least-squares estimates: sqrt(diag((J^T J)^-1) s^2).

    s^2 is the residual variance. A coefficient that the data do not identify (a
    singular direction) gets an infinite error.
    """
    dof = max(residuals.size - jacobian.shape[1], 1)
    variance = float(np.sum(residuals ** 2)) / dof
    try:
        covariance = np.linalg.pinv(jacobian.T @ jacobian) * variance
    except np.linalg.LinAlgError:
        return [float('inf')] * jacobian.shape[1]
    diagonal = np.diag(covariance)
    return [float(np.sqrt(d)) if d > 0 else float('inf') for d in diagonal]


@dataclass(frozen=True)
class RegimeFit:
    """
    The outcome of one proposed-model fit.

    :ivar coefficients: the fitted coefficients, or None when not fitted.
    :ivar reason: why not fitted, or ``''``.
    :ivar standard_errors: standard error per fitted coefficient name.
    """

    coefficients: Optional[Coefficients]
    reason: str = ''
    standard_errors: Dict[str, float] = field(default_factory=dict)


def _plausible(predicted: FloatArray, measured: FloatArray) -> bool:
    reference = float(np.median(measured))
    return bool(np.all(np.isfinite(predicted)) and predicted.min() > 0.3 * reference
                and predicted.max() < 3.0 * reference)


def _forward_part(x: FloatArray, base: Coefficients) -> Coefficients:
    return replace(base, c1=x[0], c2=x[1], c3=x[2], c4=x[3], c5=x[4])


def _vertical_part(x: FloatArray, base: Coefficients) -> Coefficients:
    return replace(base, c6=x[0], c7=x[1], c8=x[2], c9=x[3])


def fit_forward(samples: AlignedFlight, start: FittedCoefficients, options: FitOptions
                ) -> RegimeFit:
    """Fit C1..C5 of (Q) to hover and level-flight samples, eq. (U)."""
    samples = fit_subset(samples, options)
    reason = _identifiable(samples.horizontal_speed_mps, BIN_WIDTH['forward'], options)
    if reason:
        return RegimeFit(None, reason)
    h, measured = samples.horizontal_speed_mps, samples.measured_power_w
    ratio = samples.weight_n / start.reference_weight_n
    zero = np.zeros_like(h)
    base = start.forward
    hover = float(np.median(measured[h < 1.0])) if np.any(h < 1.0) else float(
        np.median(measured))
    share = base.c1 / max(base.c1 + base.c3, 1e-9)

    def residuals(x: FloatArray) -> FloatArray:
        c = _forward_part(x, base)
        return predict_proposed(c, start.ascent, start.descent, h, zero, ratio,
                                variant=options.variant) - measured

    lower = np.array([0.0, 0.0, 0.0, 0.05, 0.0])
    upper = np.array([10 * hover, 100.0, 10 * hover, 2000.0, 10.0])
    best: Optional[_Solution] = None
    failure = ''
    for c4 in (base.c4, base.c4 / 4, base.c4 * 4, 10.0, 40.0):
        x0 = np.array([share * hover, max(base.c2, 0.01), (1 - share) * hover,
                       np.clip(c4, 0.1, 1000.0), max(base.c5, 1e-3)])
        solution = _solve(residuals, x0, lower, upper, options.loss, 0.05 * hover)
        if solution.failure:
            failure = solution.failure
        elif best is None or solution.cost < best.cost:
            best = solution
    if best is None:
        return RegimeFit(None, failure)
    fitted = _forward_part(best.x, base)
    return _accept(fitted, residuals(best.x) + measured, measured,
                   dict(zip(('c1', 'c2', 'c3', 'c4', 'c5'), best.errors)))


def _accept(fitted: Coefficients, predicted: FloatArray, measured: FloatArray,
            errors: Dict[str, float]) -> RegimeFit:
    constant_rmse = float(np.std(measured))
    rmse = float(np.sqrt(np.mean((predicted - measured) ** 2)))
    if not _plausible(predicted, measured):
        return RegimeFit(None, 'the fitted curve leaves the plausible band (0.3 to 3 x '
                         'median power)')
    if rmse > constant_rmse * 1.0001:
        return RegimeFit(None, f'the fit (RMSE {rmse:.1f} W) is no better than the constant '
                         f'baseline ({constant_rmse:.1f} W)')
    return RegimeFit(fitted, '', errors)


def fit_vertical(samples: AlignedFlight, start: FittedCoefficients, options: FitOptions,
                 *, descent: bool) -> RegimeFit:
    """Fit C6..C9 of (R) (ascent) or (S) (descent), eqs. (V) and (W)."""
    samples = fit_subset(samples, options)
    speed = np.abs(samples.vertical_speed_mps)
    reason = _identifiable(speed, BIN_WIDTH['ascent'], options)
    if reason:
        return RegimeFit(None, reason)
    measured = samples.measured_power_w
    ratio = samples.weight_n / start.reference_weight_n
    base = start.descent if descent else start.ascent
    sign = -1.0 if descent else 1.0
    zero = np.zeros_like(speed)
    weight_half = 0.5 * start.reference_weight_n
    hover = float(np.median(measured[speed < 0.3])) if np.any(speed < 0.3) else float(
        np.median(measured))

    def model(x: FloatArray) -> FloatArray:
        vertical = _vertical_part(x, base)
        # Forward part reduced to the constant C6 so that P(0, v) is (R) or (S) itself.
        flat = Coefficients(x[0], 0.0, 0.0, 1.0, 0.0, *vertical.as_tuple()[5:])
        return predict_proposed(flat, vertical, vertical, zero, sign * speed, ratio,
                                variant=options.variant)

    def residuals(x: FloatArray) -> FloatArray:
        return model(x) - measured

    lower = np.array([0.0, 0.25 * weight_half, 0.0, 1e-3])
    upper = np.array([10 * hover, 4.0 * weight_half, 50.0, 100.0])
    x0 = np.array([hover, np.clip(base.c7, lower[1], upper[1]), max(base.c8, 1e-3),
                   np.clip(base.c9, 1e-2, 50.0)])
    x, _, errors, failure = _solve(residuals, x0, lower, upper, options.loss, 0.05 * hover)
    if failure:
        return RegimeFit(None, failure)
    fitted = _vertical_part(x, base)
    top = float(speed.max())
    if descent and top >= np.sqrt(fitted.c7 / max(fitted.c8, 1e-12)):
        # (L) needs C8 v^2 < C7 over the data. Solve again with C8 = u C7 / v_max^2 and
        # 0 <= u <= 0.98, so that the descent model stays valid wherever it is used.
        scale = 1.0 / top ** 2

        def constrained(z: FloatArray) -> FloatArray:
            return np.array([z[0], z[1], z[2] * z[1] * scale, z[3]])

        def residuals_u(z: FloatArray) -> FloatArray:
            return residuals(constrained(z))

        lower_u = np.array([lower[0], lower[1], 0.0, lower[3]])
        upper_u = np.array([upper[0], upper[1], 0.98, upper[3]])
        z0 = np.array([x[0], x[1], 0.9, x[3]])
        z, _, errors_u, failure = _solve(residuals_u, z0, lower_u, upper_u, options.loss,
                                         0.05 * hover)
        if failure:
            return RegimeFit(None, failure)
        x = constrained(z)
        # Standard error of C8 from that of u, at the fitted C7 (first order).
        errors = [errors_u[0], errors_u[1], errors_u[2] * z[1] * scale, errors_u[3]]
        fitted = _vertical_part(x, base)
    return _accept(fitted, model(x), measured, dict(zip(('c6', 'c7', 'c8', 'c9'), errors)))


def fit_generic(samples: AlignedFlight, start: FittedCoefficients, options: FitOptions
                ) -> RegimeFit:
    """Fit C1..C5 and one C7..C9 of (B5) jointly on every airborne sample (C6 = C1 + C3)."""
    if len(samples) < options.min_samples:
        return RegimeFit(None, f'{len(samples)} samples, fewer than {options.min_samples}')
    samples = fit_subset(samples, options)
    h, v = samples.horizontal_speed_mps, samples.vertical_speed_mps
    measured = samples.measured_power_w
    ratio = samples.weight_n / start.reference_weight_n
    f, a = start.forward, start.ascent
    weight_half = 0.5 * start.reference_weight_n
    hover = float(np.median(measured))

    def unpack(x: FloatArray) -> Coefficients:
        return Coefficients(x[0], x[1], x[2], x[3], x[4], x[0] + x[2], x[5], x[6], x[7])

    def residuals(x: FloatArray) -> FloatArray:
        c = unpack(x)
        return predict_proposed(c, c, c, h, v, ratio, variant=options.variant) - measured

    lower = np.array([0.0, 0.0, 0.0, 0.05, 0.0, 0.25 * weight_half, 0.0, 1e-3])
    upper = np.array([10 * hover, 100.0, 10 * hover, 2000.0, 10.0, 4 * weight_half, 50.0,
                      100.0])
    x0 = np.array([f.c1, max(f.c2, 0.01), f.c3, f.c4, max(f.c5, 1e-3),
                   np.clip(a.c7, lower[5], upper[5]), max(a.c8, 1e-3), np.clip(a.c9, 0.01, 50)])
    x, _, errors, failure = _solve(residuals, x0, lower, upper, options.loss, 0.05 * hover)
    if failure:
        return RegimeFit(None, failure)
    return _accept(unpack(x), residuals(x) + measured, measured,
                   dict(zip(('c1', 'c2', 'c3', 'c4', 'c5', 'c7', 'c8', 'c9'), errors)))


_LIU_NAMES = ('k1', 'k2', 'c2', 'c3', 'c4', 'c5')


def fit_liu2017(samples: AlignedFlight, base: Liu2017Coefficients, options: FitOptions
                ) -> Tuple[Optional[Liu2017Coefficients], str]:
    """Fit the Liu 2017 coefficients, pulled weakly towards ``base`` in log space."""
    if len(samples) < options.min_samples:
        return None, f'{len(samples)} samples, fewer than {options.min_samples}'
    samples = fit_subset(samples, options)
    h, v = samples.horizontal_speed_mps, samples.vertical_speed_mps
    measured, weight = samples.measured_power_w, samples.weight_n
    x_base = np.array([max(getattr(base, n), 1e-4) for n in _LIU_NAMES])
    scale = float(np.median(measured))
    penalty = options.liu_regularisation * scale * np.sqrt(len(samples))

    def coefficients(log_x: FloatArray) -> Liu2017Coefficients:
        return Liu2017Coefficients(*np.exp(log_x))

    # Each evaluation starts the angle-of-attack iteration from the last solution: the
    # least-squares steps and finite differences move the coefficients little.
    last_angle: List[Optional[FloatArray]] = [None]

    def residuals(log_x: FloatArray) -> FloatArray:
        power, last_angle[0] = liu2017_power_and_angle(
            coefficients(log_x), weight, h, v, initial_angle_rad=last_angle[0])
        return np.concatenate((power - measured, penalty * (log_x - np.log(x_base))
                               / np.sqrt(len(samples))))

    # The hover power of the base is usually far off: start by rescaling k1 and c2.
    hover_base = float(np.median(liu2017_power(base, weight, np.zeros_like(h),
                                               np.zeros_like(v))))
    start = np.log(x_base)
    start[[0, 2]] += np.log(max(scale, 1.0) / max(hover_base, 1.0))
    # Within the ranges of the liu2017.* parameters, so that the written file loads.
    lower, upper = np.log(np.full(6, 1e-4)), np.log(np.full(6, 100.0))
    result = solver()(residuals, np.clip(start, lower + 1e-9, upper - 1e-9),
                      bounds=(lower, upper), loss=_loss(options.loss),
                      f_scale=0.05 * scale,
                      max_nfev=3000)
    if result.status <= 0:
        return None, (f'least squares did not converge (status {result.status}: '
                      f'{" ".join(str(result.message).split())})')
    fitted = coefficients(result.x)
    predicted = liu2017_power(fitted, weight, h, v)
    if not _plausible(predicted, measured):
        return None, 'the fitted curve leaves the plausible band (0.3 to 3 x median power)'
    return fitted, ''


def coefficient_dict(c: Coefficients, names: Sequence[str]) -> Dict[str, float]:
    """Return the named coefficients (``c1``...) of ``c`` as a dict."""
    values = asdict(c)
    return {name: float(values[name]) for name in names}


def liu_dict(c: Liu2017Coefficients) -> Dict[str, float]:
    """Return the Liu coefficients as a dict."""
    return {name: float(getattr(c, name)) for name in _LIU_NAMES}


def summarise(measured: FloatArray, predicted: FloatArray, extra: Dict[str, float]
              ) -> Dict[str, float]:
    """Return the point metrics plus ``extra`` (binned metrics)."""
    metrics = _metrics(measured, predicted)
    metrics.update(extra)
    return metrics


__all__: List[str] = [
    'FitOptions', 'fit_subset', 'RegimeFit', 'standard_errors', 'regime_power_model',
    'predict_proposed', 'predict_fitted', 'fit_forward', 'fit_vertical', 'fit_generic',
    'fit_liu2017', 'coefficient_dict', 'liu_dict', 'summarise']
