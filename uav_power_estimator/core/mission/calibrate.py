"""
How an airframe flies its missions, estimated from recorded flights; and the plans' errors.

``uav-power fit`` writes these ``mission.*`` values into FITTED.yaml. Each is the median
over the flights of one statistic per flight, so that one odd flight moves nothing
(samples are the aligned battery samples, with the height of the pose; with
``mission.plan_frame_height``, the final descent's heights are the pose's less its offset
from the plan's level legs, :mod:`.height_offset`):

- ``climb_speed_mps``: the median vertical speed of the vertical climb (horizontal
  speed under 1 m/s, vertical over 0.5 m/s, more than 5 m above take-off and 5 m below
  the flight's top);
- ``descent_speed_mps``: the median descent speed of the final descent above
  ``land_slow_height_m`` + 5 m;
- ``land_slow_time_s``: the time to touchdown from the end of the final descent's last run
  of :data:`.landing_clock.FAST_RUN_S` or more faster down than halfway between the
  descent speed and the median between 1 m and the slow height less 1 m (flights with a
  fast descent only: :mod:`.landing_clock`);
- ``land_speed_mps``: the speed that makes the slow phase last as long as it did, from
  its height to the span's end (:data:`.simulate.AIRBORNE_HEIGHT_M`): from that slowing,
  or, for a final descent slow all the way (never above 30 m), from its start; else the
  median speed between 1 m and the slow height less 1 m;
- ``land_slow_height_m``: the height that makes a descent at those two speeds last as
  long as the flight's final descent did (from its top to touchdown); first with the
  speeds taken above 30 m and below 5 m;
- ``land_clock_weight``: the weight on that clock against the height, once the landing has
  slowed (:func:`.landing_clock.clock_weight`: not a median, the least square error over
  the flights);
- ``horizontal_acceleration_mps2`` and ``vertical_acceleration_mps2``: the median rate
  of change of the speed while it rises from 20 % to 80 % of the leg's (or the climb's)
  speed;
- ``stop_time_s``: the median over the flight's level legs (rest to rest at the cruise
  height, reaching 80 % of the cruise speed) of how much longer each took than a trapezoid
  at the flight's horizontal acceleration and the leg's own speed (its 90th percentile)
  over the distance it flew;
- ``speed_fraction``: the 90th percentile of the level cruise speed over the commanded
  speed, for flights whose bag records it (``commanded_speed_mps``).

:func:`cruise_speed_limit` then sets ``cruise_speed_limit_mps`` from the flights' plans:
the speed that makes the fastest plans last as long as flown.

:func:`energy_errors` sets each flight's plan against its measured energy from
take-off to touchdown; :func:`error_model` turns those into the mean and the 95th
percentile of the relative error.
"""

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from .landing_clock import FAST_RUN_S, slowing_threshold_mps
from .simulate import AIRBORNE_HEIGHT_M, trapezoid
from .touchdown import touchdown_span
from ..dataset import AlignedFlight
from ..integrals import cumulative_integral

FloatArray = NDArray[np.float64]

#: Fewer flights than this with a statistic leave its parameter as it was.
MIN_FLIGHTS = 3
#: The error model groups its percentile by day from this many days on.
MIN_DAYS = 3
#: The plans above the speed limit take an error model of their own when at least this
#: many fitting flights flew each kind (a 95th percentile needs flights to rest on).
MIN_CLASS_FLIGHTS = 10
#: The cruise speed limit is looked for in steps of this share of the fastest plan's speed,
#: down to :data:`LIMIT_FLOOR` of it.
LIMIT_STEP = 0.01
LIMIT_FLOOR = 0.7


def cruise_speed_limit(top_speeds_mps: Sequence[float], measured_s: Sequence[float],
                       planned_s: Callable[[int, float], float]) -> Tuple[float, int]:
    """
    Return ``mission.cruise_speed_limit_mps`` from flights' plans, and the flights it slows.

    Commanded near its top speed, a multirotor holds it with the wind behind and falls
    short into the wind, so its legs last longer than planned (docs/missions.md has the
    CMU Matrice 100's figures). The limit is the speed that puts the fastest flights'
    durations where the others' are. With r = measured / planned duration - 1 per flight,
    it is the highest speed, from the fastest plan's down in steps of :data:`LIMIT_STEP` of
    it, at which the median r of the flights it slows (those whose plan flies faster) is
    no longer above the median r of the others. There is none (0) when the fastest
    flights' median r, unslowed, is already not above the others', when no speed down to
    :data:`LIMIT_FLOOR` of the fastest gets it there, or when fewer than
    :data:`MIN_FLIGHTS` flights are on either side.

    :param top_speeds_mps: each flight's fastest planned horizontal speed, without a limit.
    :param measured_s: each flight's measured duration
        (:func:`.touchdown.touchdown_duration_s`).
    :param planned_s: flight ``i``'s planned duration under a limit (0: none), s.
    :returns: the limit (0: none) and the number of flights it slows.
    """
    top = np.asarray(top_speeds_mps, dtype=np.float64)
    measured = np.asarray(measured_s, dtype=np.float64)
    ok = np.isfinite(top) & (top > 0.0) & np.isfinite(measured) & (measured > 0.0)
    if np.count_nonzero(ok) < 2 * MIN_FLIGHTS:
        return 0.0, 0
    unlimited = np.full(top.size, np.nan)
    for i in np.flatnonzero(ok):
        unlimited[i] = measured[i] / planned_s(int(i), 0.0) - 1.0
    fastest = float(np.max(top[ok]))
    checked = False
    for k in range(1, int(round((1.0 - LIMIT_FLOOR) / LIMIT_STEP)) + 1):
        limit = fastest * (1.0 - k * LIMIT_STEP)
        slowed = ok & (top > limit)
        others = ok & ~slowed
        if np.count_nonzero(slowed) < MIN_FLIGHTS:
            continue
        if np.count_nonzero(others) < MIN_FLIGHTS:
            break
        target = float(np.median(unlimited[others]))
        if not checked:  # the fastest flights, unslowed, last no longer than planned
            checked = True
            if float(np.median(unlimited[slowed])) <= target:
                return 0.0, 0
        limited = [measured[i] / planned_s(int(i), limit) - 1.0 for i in np.flatnonzero(slowed)]
        if float(np.median(limited)) <= target:
            return limit, int(np.count_nonzero(slowed))
    return 0.0, 0


def _ramp_rate(speed: FloatArray, stamp: FloatArray, top: float) -> float:
    """Return the median rate of rise of ``speed`` between 20 % and 80 % of ``top``."""
    if not top > 0.0 or speed.size < 3:
        return math.nan
    rate = np.gradient(speed, stamp)
    rising = (speed > 0.2 * top) & (speed < 0.8 * top) & (rate > 0.0)
    return float(np.median(rate[rising])) if np.count_nonzero(rising) >= 2 else math.nan


@dataclass(frozen=True)
class FlightKinematics:
    """
    One flight's statistics (NaN where the flight does not show it).

    :ivar climb_mps: vertical climb speed.
    :ivar descent_mps: final descent speed, high.
    :ivar land_mps: final descent speed, low.
    :ivar slow_height_m: where the final descent slows.
    :ivar horizontal_accel_mps2: horizontal acceleration.
    :ivar vertical_accel_mps2: vertical acceleration.
    :ivar speed_fraction: cruise speed over commanded.
    :ivar stop_s: a level leg's time beyond its trapezoid.
    :ivar slow_time_s: the final landing's time from its slowing to touchdown.
    :ivar slowed_height_m: the height there (in the frame the descent is taken in).
    """

    climb_mps: float
    descent_mps: float
    land_mps: float
    slow_height_m: float
    horizontal_accel_mps2: float
    vertical_accel_mps2: float
    speed_fraction: float
    stop_s: float = math.nan
    slow_time_s: float = math.nan
    slowed_height_m: float = math.nan


#: A horizontal speed under this at the cruise height is at rest between legs, m/s.
REST_MPS = 0.5


def _stop_time(stamp: FloatArray, horizontal: FloatArray, cruising: NDArray[np.bool_],
               top_mps: float, accel: float) -> float:
    """
    Return the median of how much longer a level leg took than its trapezoid, s.

    A leg runs from one sample at rest (under :data:`REST_MPS`) to the next, every sample
    between ``cruising``, and reaches 80 % of ``top_mps``. Its trapezoid flies the
    distance it flew at its own speed (the 90th percentile of its samples) and ``accel``
    (:func:`.simulate.trapezoid`, the profile the plan flies: a leg too short for its
    speed peaks below it), less the time the trapezoid spends under :data:`REST_MPS` at
    its two ends.
    """
    if not (top_mps > 0.0 and accel > 0.0):
        return math.nan
    rest = np.flatnonzero(cruising & (horizontal < REST_MPS))
    extra = []
    for i, j in zip(rest[:-1], rest[1:]):
        leg = slice(int(i), int(j) + 1)
        if j - i < 3 or not np.all(cruising[leg]) or \
                not np.max(horizontal[leg]) > 0.8 * top_mps:
            continue
        speed = float(np.percentile(horizontal[leg], 90))
        distance = float(np.sum(0.5 * (horizontal[leg][1:] + horizontal[leg][:-1])
                                * np.diff(stamp[leg])))
        trapezoid_s = trapezoid((0.0, 0.0, 0.0), (distance, 0.0, 0.0), peak=speed,
                                accel=accel).duration_s - 2.0 * REST_MPS / accel
        extra.append(float(stamp[j] - stamp[i]) - trapezoid_s)
    return float(np.median(extra)) if extra else math.nan


def _final_descending(height: FloatArray, horizontal: FloatArray, vertical: FloatArray
                      ) -> NDArray[np.bool_]:
    """
    Return which samples of a take-off-to-touchdown span are its final descent.

    Those after the last time the flight was within 5 m of its top, descending faster
    than 0.2 m/s at under 1 m/s horizontally.
    """
    top = float(np.nanmax(height))
    final = np.arange(height.size) >= int(np.flatnonzero(height > top - 5.0)[-1])
    return np.asarray(final & (horizontal < 1.0) & (vertical < -0.2), dtype=np.bool_)


def flight_kinematics(samples: AlignedFlight, *, commanded_speed_mps: float = math.nan,
                      height_offset_m: float = 0.0) -> FlightKinematics:
    """
    Return the statistics of one flight (see the module's rules).

    :param height_offset_m: the pose's height less the plan's on the flight's level legs
        (:func:`.height_offset.level_offset_m`): the final descent's heights are taken
        less it, in the plan's frame (``mission.plan_frame_height``); 0: the pose's.
    """
    span = samples.select(touchdown_span(samples))
    nan = math.nan
    if len(span) < 10 or not np.any(np.isfinite(span.height_m)):
        return FlightKinematics(nan, nan, nan, nan, nan, nan, nan)
    z = span.height_m
    h, v, t = span.horizontal_speed_mps, span.vertical_speed_mps, span.stamp_s
    top = float(np.nanmax(z))
    top_index = int(np.nanargmax(z))
    vertical = h < 1.0
    climbing = vertical & (v > 0.5) & (z > 5.0) & (z < top - 5.0)
    climb = float(np.median(v[climbing])) if np.count_nonzero(climbing) >= 5 else nan
    vertical_accel = _ramp_rate(np.where(vertical, v, 0.0)[:top_index + 1],
                                t[:top_index + 1], climb)
    descending = _final_descending(z, h, v)
    descent = land = slow = slow_time = slowed = nan
    up = z - height_offset_m  # the final descent's heights, in the frame asked for
    if np.count_nonzero(descending) >= 10:
        fast_rows = descending & (up > 30.0)
        low_rows = descending & (up > 1.0) & (up < 5.0)
        start = int(np.flatnonzero(descending)[0])
        height, duration = float(up[start]), float(t[-1] - t[start])
        if np.count_nonzero(fast_rows) >= 5 and np.count_nonzero(low_rows) >= 3:
            fast, low = float(np.median(-v[fast_rows])), float(np.median(-v[low_rows]))
            if fast > low > 0.0 and duration > 0.0:
                slow = _slow_height(height, duration, fast, low)
                descent_rows = descending & (up > slow + 5.0)
                land_rows = descending & (up > 1.0) & (up < slow - 1.0)
                descent = float(np.median(-v[descent_rows])) \
                    if np.count_nonzero(descent_rows) >= 5 else fast
                land = float(np.median(-v[land_rows])) \
                    if np.count_nonzero(land_rows) >= 3 else low
                slow_time = _slow_time(t, v, descending, descent, land)
                if math.isfinite(slow_time):
                    slowed = float(np.interp(t[-1] - slow_time, t, up))
                    # The landing speed that makes the slow phase last as long as it did
                    # from its height, and the slow height again with it.
                    if slow_time > 0.0 and slowed > AIRBORNE_HEIGHT_M:
                        land = (slowed - AIRBORNE_HEIGHT_M) / slow_time
                        if fast > land:
                            slow = _slow_height(height, duration, fast, land)
        elif np.count_nonzero(fast_rows) == 0:
            # A slow descent all the way (from below 30 m): its speed from its height and
            # its time, as above.
            if duration > 0.0 and height > AIRBORNE_HEIGHT_M:
                land = (height - AIRBORNE_HEIGHT_M) / duration
    level = (np.abs(v) < 0.3) & (z > top - 10.0)
    cruise = float(np.percentile(h[level], 90)) if np.count_nonzero(level) >= 10 else nan
    fraction = (cruise / commanded_speed_mps
                if math.isfinite(commanded_speed_mps) and commanded_speed_mps > 0.0
                and math.isfinite(cruise) else nan)
    horizontal_accel = _ramp_rate(np.where(level, h, 0.0), t, cruise)
    stop = _stop_time(t, h, np.asarray(z > top - 10.0, dtype=np.bool_), cruise,
                      horizontal_accel)
    return FlightKinematics(climb, descent, land, slow, horizontal_accel, vertical_accel,
                            fraction, stop, slow_time, slowed)


def _slow_height(height: float, duration: float, fast: float, slow: float) -> float:
    """
    Return the slow height that makes a descent last as long as the measured one, m.

    From the top of the final descent, ``height``, down in ``duration``: ``height`` - c at
    the ``fast`` speed and c at the ``slow`` one, c within 0 and ``height``.
    """
    corner = (duration - height / fast) / (1.0 / slow - 1.0 / fast)
    return float(min(max(corner, 0.0), height))


def _slow_time(stamp: FloatArray, vertical: FloatArray, descending: NDArray[np.bool_],
               fast_mps: float, slow_mps: float) -> float:
    """
    Return the time from the final descent's slowing to touchdown (the span's end), s.

    The slowing is the last sample of its last run of :data:`.landing_clock.FAST_RUN_S`
    or more faster down than :func:`.landing_clock.slowing_threshold_mps` of its two speeds
    (:class:`.landing_clock.LandingClock`'s rule); NaN without a slow phase.
    """
    fast = descending & (-vertical > slowing_threshold_mps(fast_mps, slow_mps))
    edges = np.flatnonzero(np.diff(np.concatenate([[0], fast.astype(np.int8), [0]])))
    for start, end in reversed(list(zip(edges[0::2], edges[1::2] - 1))):
        if stamp[end] - stamp[start] >= FAST_RUN_S:
            return float(stamp[-1] - stamp[end])
    return math.nan


#: The parameter each statistic estimates.
PARAMETER_OF = {
    'climb_mps': 'mission.climb_speed_mps',
    'descent_mps': 'mission.descent_speed_mps',
    'land_mps': 'mission.land_speed_mps',
    'slow_height_m': 'mission.land_slow_height_m',
    'horizontal_accel_mps2': 'mission.horizontal_acceleration_mps2',
    'vertical_accel_mps2': 'mission.vertical_acceleration_mps2',
    'speed_fraction': 'mission.speed_fraction',
    'stop_s': 'mission.stop_time_s',
    'slow_time_s': 'mission.land_slow_time_s',
}


def mission_values(flights: Sequence[AlignedFlight],
                   commanded_speeds_mps: Optional[Sequence[float]] = None
                   ) -> Dict[str, Dict[str, float]]:
    """
    Return the estimated ``mission.*`` values with the number of flights behind each.

    :param flights: the flights' aligned samples, with heights.
    :param commanded_speeds_mps: each flight's commanded speed (NaN when unknown).
    :returns: as :func:`median_values`.
    """
    speeds = list(commanded_speeds_mps or [math.nan] * len(flights))
    return median_values([flight_kinematics(f, commanded_speed_mps=s)
                          for f, s in zip(flights, speeds)])


def median_values(stats: Sequence[FlightKinematics]) -> Dict[str, Dict[str, float]]:
    """
    Return the ``mission.*`` values of flights' statistics: the median of each.

    :returns: per parameter name, ``value`` (the median) and ``flights``; a statistic
        shown by fewer than :data:`MIN_FLIGHTS` flights is left out.
    """
    out: Dict[str, Dict[str, float]] = {}
    for field_name, parameter in PARAMETER_OF.items():
        values = np.array([getattr(s, field_name) for s in stats], dtype=np.float64)
        values = values[np.isfinite(values)]
        if values.size >= MIN_FLIGHTS:
            out[parameter] = {'value': float(np.median(values)), 'flights': int(values.size)}
    return out


def error_model(planned_j: Sequence[float], measured_j: Sequence[float], *,
                days: Optional[Sequence[str]] = None) -> Dict[str, Any]:
    """
    Return the mean and 95th percentile of measured / planned - 1 over flights.

    Flights of one day share their weather, and so a part of their error. With ``days``
    (one label per flight) and at least :data:`MIN_DAYS` days, the 95th percentile is that
    of a new flight on a new day (:func:`day_grouped_p95`), not that of the flights pooled,
    which averages a bad day away.

    :param days: each flight's day (its date), or None: the flights are pooled.
    :returns: ``mean``, ``p95``, ``flights``, ``days`` (the days the percentile is grouped
        by, 0 when pooled) and ``day_sd`` (the spread of the days' means, NaN when
        pooled); NaN values when fewer than :data:`MIN_FLIGHTS` flights have both
        energies.
    """
    planned = np.asarray(planned_j, dtype=np.float64)
    measured = np.asarray(measured_j, dtype=np.float64)
    ok = np.isfinite(planned) & np.isfinite(measured) & (planned > 0.0)
    errors = measured[ok] / planned[ok] - 1.0
    if errors.size < MIN_FLIGHTS:
        return {'mean': math.nan, 'p95': math.nan, 'flights': int(errors.size), 'days': 0,
                'day_sd': math.nan}
    model: Dict[str, Any] = {'mean': float(np.mean(errors)),
                             'p95': float(np.quantile(errors, 0.95, method='higher')),
                             'flights': int(errors.size), 'days': 0, 'day_sd': math.nan}
    if days is not None:
        labels = [day for day, keep in zip(days, ok) if keep]
        if len(set(labels)) >= MIN_DAYS:
            p95, day_sd = day_grouped_p95(errors, labels)
            model.update(p95=p95, days=len(set(labels)), day_sd=day_sd)
    return model


def day_grouped_p95(errors: NDArray[np.float64], days: Sequence[str]) -> Tuple[float, float]:
    """
    Return the 95th percentile of a new flight's error on a new day, and the days' spread.

    A new flight's error is the mean, plus a day's share, plus the flight's own. The
    flights' own shares are their residuals about their own day's mean, each scaled by
    sqrt(n / (n - 1)) for the mean it was taken from (days of one flight give none), and
    they are taken as they are: a flight that hovered a minute and a half before it
    landed is one residual, not a spread that widens every flight's. The days' share is
    normal, with
    s_d^2 = max(0, var(day means) - s_w^2 / n) (s_w^2 the residuals' variance, n the days'
    harmonic mean of flights) times 1 + 1 / D, D the days, and it is widened by
    t(0.95, D - 1) / z(0.95) for the few days it rests on (Student's t at the 95th
    percentile). The percentile is that of the sum: of the mixture, over the residuals, of
    the normal day share about each. It is never below the pooled flights' own 95th
    percentile.

    :returns: the percentile, and the standard deviation of the days' means.
    """
    labels = np.asarray(days)
    day_means, sizes, residuals, squares, freedom = [], [], [], 0.0, 0
    for day in sorted(set(days)):
        own = errors[labels == day]
        day_means.append(float(np.mean(own)))
        sizes.append(own.size)
        squares += float(np.sum((own - own.mean()) ** 2))
        freedom += own.size - 1
        if own.size > 1:
            residuals.append((own - own.mean()) * math.sqrt(own.size / (own.size - 1)))
    count = len(day_means)
    day_variance = float(np.var(day_means, ddof=1))
    within = squares / freedom if freedom else 0.0
    harmonic = count / float(np.sum(1.0 / np.asarray(sizes, dtype=np.float64)))
    shared = max(0.0, day_variance - within / harmonic)
    day_sd = math.sqrt(shared * (1.0 + 1.0 / count)) * student_t95(count - 1) / Z95
    own_shares = np.concatenate(residuals) if residuals else np.zeros(1)
    p95 = float(np.mean(errors)) + _mixture_p95(own_shares, day_sd)
    return (max(p95, float(np.quantile(errors, 0.95, method='higher'))),
            math.sqrt(day_variance))


#: The standard normal's 95th percentile.
Z95 = 1.6448536269514722


def _mixture_p95(shares: NDArray[np.float64], sd: float) -> float:
    """Return the 95th percentile of a residual drawn from ``shares`` plus N(0, sd^2)."""
    if not sd > 0.0:
        return float(np.quantile(shares, 0.95, method='higher'))
    low, high = float(shares.min()) - 10.0 * sd, float(shares.max()) + 10.0 * sd
    for _ in range(80):  # bisection to well below a millionth
        middle = 0.5 * (low + high)
        below = np.mean([0.5 * (1.0 + math.erf((middle - w) / (sd * math.sqrt(2.0))))
                         for w in shares])
        if below < 0.95:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


def student_t95(freedom: int) -> float:
    """
    Return Student's t 95th percentile for ``freedom`` >= 1 degrees of freedom.

    The Cornish-Fisher series in 1 / freedom about the normal's 1.6449 (Abramowitz and
    Stegun 26.7.5): within 0.001 of the exact value from 5 degrees of freedom on, and
    the exact values (to 4 decimals) below.
    """
    if freedom < 5:
        return (6.3138, 2.9200, 2.3534, 2.1318)[freedom - 1]
    z = Z95
    n = float(freedom)
    return (z + (z ** 3 + z) / (4.0 * n) + (5.0 * z ** 5 + 16.0 * z ** 3 + 3.0 * z)
            / (96.0 * n ** 2) + (3.0 * z ** 7 + 19.0 * z ** 5 + 17.0 * z ** 3 - 15.0 * z)
            / (384.0 * n ** 3))


def descent_energies(samples: AlignedFlight) -> Tuple[float, float]:
    """
    Return (height at its start, measured energy) of the final descent, to touchdown.

    The final descent is the first sample, after the last time the flight was within 5 m
    of its top, descending faster than 0.2 m/s at under 1 m/s horizontally, on to the end
    of the take-off-to-touchdown span; NaN for both without one.
    """
    span = np.flatnonzero(touchdown_span(samples))
    if span.size < 10 or not np.any(np.isfinite(samples.height_m[span])):
        return math.nan, math.nan
    rows = np.flatnonzero(_final_descending(samples.height_m[span],
                                            samples.horizontal_speed_mps[span],
                                            samples.vertical_speed_mps[span]))
    if not rows.size:
        return math.nan, math.nan
    start, end = int(span[rows[0]]), int(span[-1])
    energy = cumulative_integral(samples.stamp_s[start:end + 1],
                                 samples.measured_power_w[start:end + 1])[-1]
    return float(samples.height_m[start]), float(energy)
