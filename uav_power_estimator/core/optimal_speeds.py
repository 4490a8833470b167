"""
Energy per metre and the optimal speeds of each flight regime.

The maximum-endurance speed minimises power (J/s); the maximum-range speed minimises
energy per metre travelled, E' = P(V) / V (J/m), the quantity of the paper's Fig. 9.
"""

from dataclasses import dataclass
from typing import Callable, Dict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .airframe import Airframe
from .gong import max_valid_descent_speed, total_power

FloatArray = NDArray[np.float64]
PowerCurve = Callable[[FloatArray], FloatArray]


def energy_per_metre(power_w: ArrayLike, speed_mps: ArrayLike) -> FloatArray:
    """Energy per metre P / |V| in J/m; NaN where the speed is 0 (undefined there)."""
    power = np.asarray(power_w, dtype=np.float64)
    speed = np.abs(np.asarray(speed_mps, dtype=np.float64))
    with np.errstate(divide='ignore', invalid='ignore'):
        return np.where(speed > 0.0, power / np.where(speed > 0.0, speed, 1.0), np.nan)


@dataclass(frozen=True)
class OptimalSpeeds:
    """
    Optimal speeds of one regime within [0, upper bound].

    :ivar max_endurance_speed_mps: speed of least power.
    :ivar max_endurance_power_w: that power.
    :ivar max_range_speed_mps: speed of least energy per metre.
    :ivar max_range_energy_per_metre_j: that energy per metre.
    :ivar max_range_power_w: the power at the maximum-range speed.
    :ivar upper_bound_mps: the highest speed searched.
    """

    max_endurance_speed_mps: float
    max_endurance_power_w: float
    max_range_speed_mps: float
    max_range_energy_per_metre_j: float
    max_range_power_w: float
    upper_bound_mps: float


def _refine(objective: Callable[[FloatArray], FloatArray], grid: FloatArray,
            values: FloatArray, *, tolerance: float = 1e-7, points: int = 41) -> float:
    """
    Return the minimiser of ``objective`` near the best grid point, by repeated zooming.

    Each round evaluates ``points`` speeds (vectorised) across the two grid cells beside
    the best point and keeps the cells around the new best, until they are narrower than
    ``tolerance``. Vectorised zooming keeps scipy.optimize (0.4 s to import) off the
    estimator's start-up path.
    """
    best = int(np.nanargmin(values))
    best_x, best_value = float(grid[best]), float(values[best])
    low = float(grid[max(best - 1, 0)])
    high = float(grid[min(best + 1, grid.size - 1)])
    while high - low > tolerance:
        xs = np.linspace(low, high, points)
        ys = objective(xs)
        if not np.any(np.isfinite(ys)):
            break
        i = int(np.nanargmin(ys))
        if ys[i] <= best_value:
            best_x, best_value = float(xs[i]), float(ys[i])
        step = xs[1] - xs[0]
        low, high = max(low, best_x - step), min(high, best_x + step)
    return best_x


def optimal_speeds(power_curve: PowerCurve, upper_bound_mps: float, *,
                   samples: int = 2001) -> OptimalSpeeds:
    """
    Minimise power and energy per metre of ``power_curve`` over [0, upper bound].

    A dense grid finds the basin, then vectorised zooming refines it to 1e-7 m/s, so a
    minimum at either end of the interval is found too.
    """
    grid = np.linspace(0.0, upper_bound_mps, samples)
    power = np.asarray(power_curve(grid), dtype=np.float64)

    def power_of(v: FloatArray) -> FloatArray:
        return np.asarray(power_curve(np.asarray(v, dtype=np.float64)), dtype=np.float64)

    def epm_of(v: FloatArray) -> FloatArray:
        v = np.asarray(v, dtype=np.float64)
        with np.errstate(divide='ignore', invalid='ignore'):
            return np.where(v > 0.0, power_of(v) / np.where(v > 0.0, v, 1.0), np.inf)

    def power_at(v: float) -> float:
        return float(power_of(np.asarray([v]))[0])

    endurance_speed = _refine(power_of, grid, power)
    moving = grid[1:]
    range_speed = _refine(epm_of, moving, power[1:] / moving)
    return OptimalSpeeds(
        max_endurance_speed_mps=endurance_speed,
        max_endurance_power_w=power_at(endurance_speed),
        max_range_speed_mps=range_speed,
        max_range_energy_per_metre_j=power_at(range_speed) / range_speed,
        max_range_power_w=power_at(range_speed),
        upper_bound_mps=float(upper_bound_mps),
    )


def regime_optimal_speeds(airframe: Airframe, *, variant: str) -> Dict[str, OptimalSpeeds]:
    """
    Optimal speeds of forward flight (J), ascent (N) and descent (O).

    The curves come from the generic model (B5), so that speed 0 is hover (A3) in both
    vertical variants.

    Each regime is searched up to the airframe's maximum speed for it; descent also stops
    short of :func:`max_valid_descent_speed`, where (O) stops holding.
    """
    descent_bound = min(airframe.max_descent_speed_mps,
                        0.999 * max_valid_descent_speed(airframe))

    def curve(horizontal: float, vertical: float) -> PowerCurve:
        return lambda v: total_power(airframe, horizontal * v, vertical * v, variant=variant)

    return {
        'forward': optimal_speeds(curve(1.0, 0.0), airframe.max_forward_speed_mps),
        'ascent': optimal_speeds(curve(0.0, 1.0), airframe.max_ascent_speed_mps),
        'descent': optimal_speeds(curve(0.0, -1.0), descent_bound),
    }
