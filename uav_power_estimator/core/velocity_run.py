"""
The estimator's velocity path over a run of samples at once: replay's hot loop.

The node takes one velocity sample at a time (:meth:`.estimator.Estimator.add_velocity`).
A replay holds thousands of them, with a battery sample after every few. A
:class:`VelocityRun` computes a run of consecutive velocity samples with numpy: the checks,
(B5), the dynamic terms and the speed average. It then applies them to the estimator up
to any sample (:meth:`VelocityRun.advance`), so that each battery sample is taken at the
point of the run where it came. It does the same floating-point operations as the
one-sample path, in the same order, so the floats are the same:
``test_velocity_run`` holds a replay through runs byte for byte equal to one sample at a
time, on a real flight and on samples that are rejected, stale, windy and far apart.

Where a run cannot be computed at once, the samples go one at a time through
``add_velocity``: a speed average due to be rescaled (or restarted after a long gap), an
estimator that does not predict, a run too short to gain. When the estimator is reconfigured in
the middle of a run (the air density, say), the rest of the run is computed again.

:class:`RunFeeder` holds samples back into runs: velocity samples, with the samples of
other kinds between them, until a run is full or a wind sample comes.
"""

import bisect
import math
from typing import Any, Callable, Dict, List, Mapping, Sequence, Tuple

import numpy as np

from .estimator import Estimator
from .samples import VelocitySample, VelocityUpdate

#: Runs shorter than this go one sample at a time (numpy's cost per call would outweigh).
MIN_RUN = 16
#: The velocity samples a :class:`RunFeeder` holds back before it computes them.
RUN_LENGTH = 4096
#: A growth exponent of the speed average beyond which it rescales (:mod:`.speed_mix`).
_RESCALE_EXPONENT = 300.0
_new_tuple = tuple.__new__
_isfinite = math.isfinite


class VelocityRun:
    """A run of velocity samples computed at once, applied to an estimator in order."""

    def __init__(self, estimator: Estimator, table: np.ndarray) -> None:
        """
        Compute the run from the estimator's state now; nothing is applied yet.

        :param estimator: the estimator the samples are for.
        :param table: consecutive velocity samples, one row each with the fields of
            :class:`.samples.VelocitySample` (n x 5), with nothing else between them but
            battery samples (which leave the velocity path alone).
        """
        self._estimator = estimator
        self._all = table
        self._count = len(table)
        self._applied = 0
        #: Each time the run was computed (at the start, and again after a change of the
        #: estimator): True at once, False where it went one sample at a time.
        self.computed: List[bool] = []
        self._start(0)

    def _start(self, first: int) -> None:
        """Compute the samples from ``first`` on, from the estimator's state now."""
        est = self._estimator
        self._offset = first
        self._generation = est._generation
        self._owner = est._speeds.columns_owner if est._speeds is not None else None
        rest = self._all[first:]
        self._batched = False
        if len(rest) >= MIN_RUN and est._predict:
            self._batched = self._compute(rest)
            self.computed.append(self._batched)

    def advance(self, upto: int) -> None:
        """Apply the run's samples before index ``upto`` (those not applied yet)."""
        est = self._estimator
        if self._applied < self._count and self._changed():
            if self._batched and est._generation == self._generation:
                self._leave_history()  # only the speed average's columns changed
            self._start(self._applied)  # the rest from the new state
        if not self._batched:
            add = est.add_velocity
            for row in self._all[self._applied:upto].tolist():
                add(_new_tuple(VelocitySample, row))
        elif upto > self._applied:
            self._apply(self._applied - self._offset, upto - self._offset)
            if upto == self._count:
                self._applied = upto
                self._leave_history()
        self._applied = max(self._applied, upto)

    def _changed(self) -> bool:
        """Return whether the estimator changed what the run was computed with."""
        est = self._estimator
        mix = est._speeds
        return est._generation != self._generation or (
            mix is not None and mix.columns_owner is not self._owner)

    # --- computing ----------------------------------------------------------------------

    def _compute(self, table: np.ndarray) -> bool:
        """Compute every output of the run; False where it must go one sample at a time."""
        est = self._estimator
        stamp, x, y = table[:, 0], table[:, 1], table[:, 2]
        up = table[:, 3] * est._up_sign
        speed2 = x * x + y * y + up * up
        valid = (stamp < math.inf) & (stamp > 0.0) & (speed2 <= est._max_speed2)
        # The last accepted stamp before each sample: a valid sample that is not after it is
        # rejected and cannot raise it, so the running maximum of the valid ones is it.
        last = np.maximum.accumulate(np.concatenate(
            ([est._last_velocity_stamp], np.where(valid, stamp, -math.inf))))
        accepted = valid & (stamp > last[:-1])
        taken = np.flatnonzero(accepted)
        t, xa, ya, ua = stamp[taken], x[taken], y[taken], up[taken]
        ground = np.array(list(map(math.hypot, xa.tolist(), ya.tolist())))
        air, air_up = ground, ua
        wind, s = est._wind, est.settings
        if wind is not None and s.use_wind:
            fresh = np.abs(t - wind.stamp_s) <= s.stale_timeout_s
            windless = np.array(list(map(math.hypot, (xa - wind.x).tolist(),
                                         (ya - wind.y).tolist())))
            air = np.where(fresh, windless, ground)
            air_up = np.where(fresh, ua - wind.z * est._up_sign, ua)
        steady, inside = est.model.power_array(air, air_up)
        steady = steady.reshape(-1)
        power = steady
        if est._dynamic.active and len(t):
            power = self._dynamic(t, xa, ya, ua, steady)
        mix = est._speeds
        if mix is not None and len(t) and not self._mix(mix, t, air):
            return False
        self._last = last
        self._accepted = accepted.tolist()
        self._rejected = np.flatnonzero(~accepted).tolist()
        self._before = np.concatenate(([0], np.cumsum(accepted))).tolist()
        self._outside = np.concatenate(([0], np.cumsum(~inside.reshape(-1)))).tolist()
        self._table, self._up = table, up
        self._columns = [power.tolist(), ground.tolist(), ua.tolist(),
                         inside.reshape(-1).tolist(), air.tolist(), air_up.tolist(),
                         steady.tolist(), xa.tolist(), ya.tolist()]
        self._stamps, self._received = t.tolist(), table[taken, 4].tolist()
        return True

    def _dynamic(self, t: np.ndarray, x: np.ndarray, y: np.ndarray, up: np.ndarray,
                 steady: np.ndarray) -> np.ndarray:
        """Return the power with the dynamic terms, as :class:`.dynamic_terms.DynamicTerms`."""
        terms = self._estimator._dynamic
        history = list(terms._history)
        held = len(history)
        columns = np.array(history, dtype=np.float64).reshape(-1, 5).T
        times = np.concatenate((columns[0], t))
        xs, ys, ups = [np.concatenate((c, v)) for c, v in zip(columns[1:4], (x, y, up))]
        # Each sample's first history entry: the newest at least a window old (else the
        # oldest). Stamps rise, so it is the count of those not after the threshold, less 1.
        index = np.arange(held, held + len(t))
        count = np.minimum(np.searchsorted(times, t - terms._window_s, side='right'), index)
        first = np.maximum(count - 1, 0)
        has = index > 0
        first_t = times[first]
        dt = np.where(has, t - first_t, 0.0)
        step = np.where(has, dt, 1.0)
        a_dot_v = ((x - xs[first]) * x + (y - ys[first]) * y + (up - ups[first]) * up) / step
        kept = np.where(has, steady + terms._gain * terms._mass_kg * a_dot_v, steady)
        powers = np.concatenate((columns[4], kept))
        led = kept + terms._lead_s * (kept - powers[first]) / step
        self._history = (times, xs, ys, ups, powers, first.tolist(), held)
        return np.where(has, led, steady)

    def _mix(self, mix: Any, t: np.ndarray, air: np.ndarray) -> bool:
        """Compute the speed average's growths and sums; False where it must rescale."""
        # With no sample yet, the first one resets the mix: its bin holds 1 at growth 1.
        self._mix_fresh = fresh = not mix._stamp_s == mix._stamp_s
        if fresh:
            reference, growth_before = float(t[0]), 1.0
        elif t[0] > mix._stamp_s:
            reference, growth_before = mix._reference_s, mix._growth
        else:
            return False
        exponent = (t - reference) * mix._rate
        if exponent[-1] > _RESCALE_EXPONENT:
            return False
        growth = np.array(list(map(math.exp, exponent.tolist())))
        delta = growth - np.concatenate(([growth_before], growth[:-1]))
        index = (air * mix._per_bin + 0.5).astype(np.int64)
        index = np.minimum(index, mix._last)
        rows = np.array(mix._rows, dtype=np.float64)[index]
        before = mix._sums
        if fresh:  # after the first sample, its bin's row and a total of 1
            sums = [np.concatenate(([total], np.cumsum(np.concatenate(
                ([column[0]], delta[1:] * column[1:])))))
                for total, column in zip(before[:3], rows.T)]
            sums.append(np.concatenate(([before[3]], np.cumsum(np.concatenate(
                ([1.0], delta[1:]))))))
        else:
            sums = [np.cumsum(np.concatenate(([total], delta * column)))
                    for total, column in zip(before[:3], rows.T)]
            sums.append(np.cumsum(np.concatenate(([before[3]], delta))))
        self._mix_sums = [column.tolist() for column in sums]
        self._mix_delta, self._mix_index = delta.tolist(), index.tolist()
        self._growths = growth.tolist()
        return True

    # --- applying -----------------------------------------------------------------------

    def _apply(self, a: int, b: int) -> None:
        """Apply the run's samples a..b-1 (indices into the computed run)."""
        est = self._estimator
        rejected = self._rejected
        if rejected:
            self._reject(rejected[bisect.bisect_left(rejected, a):
                                  bisect.bisect_left(rejected, b)])
        est._velocity_last_rejected = not self._accepted[b - 1]
        first, end = self._before[a], self._before[b]
        if end == first:
            return
        k = end - 1
        power, ground, up, inside, air, air_up, steady, x, y = self._columns
        est._last_update = _new_tuple(VelocityUpdate, (
            power[k], ground[k], up[k], inside[k], air[k], air_up[k], steady[k], x[k], y[k]))
        stamp = self._stamps[k]
        est._last_velocity_stamp = stamp
        est._ground_xy = (x[k], y[k])
        received = self._received[k]
        est._velocity_received = received if _isfinite(received) else stamp
        total = est._interval_power_sum
        for value in power[first:end]:
            total += value
        est._interval_power_sum = total
        est._interval_count += end - first
        est._velocity_accepted += end - first
        est._outside_domain += self._outside[end] - self._outside[first]
        mix = est._speeds
        if mix is not None:
            grown, delta, index = mix._grown, self._mix_delta, self._mix_index
            start = first
            if first == 0 and self._mix_fresh:  # the mix's own reset, at the first sample
                mix.add(self._stamps[0], air[0])
                start = 1
            for j in range(start, end):
                grown[index[j]] += delta[j]
            s0, s1, s2, s3 = self._mix_sums
            mix._sums = [s0[end], s1[end], s2[end], s3[end]]
            mix._growth, mix._stamp_s = self._growths[k], stamp

    def _reject(self, indices: Sequence[int]) -> None:
        """Count the rejected samples at these indices, as ``add_velocity`` counts them."""
        reject = self._estimator._reject_velocity
        table, up, last = self._table, self._up, self._last
        for i in indices:
            stamp, x, y = [float(value) for value in table[i, :3]]
            speed2 = x * x + y * y + float(up[i]) * float(up[i])
            reject(stamp, x, y, float(up[i]), speed2, float(last[i]))

    def _leave_history(self) -> None:
        """Leave the dynamic terms' history as the last sample applied left it."""
        est = self._estimator
        applied = self._before[self._applied - self._offset]  # accepted samples applied
        if not (est._dynamic.active and applied):
            return  # none applied: the history is still the one the run started from
        times, xs, ys, ups, powers, first, held = self._history
        start, end = first[applied - 1], held + applied
        history = est._dynamic._history
        history.clear()
        history.extend(zip(times[start:end].tolist(), xs[start:end].tolist(),
                           ys[start:end].tolist(), ups[start:end].tolist(),
                           powers[start:end].tolist()))


#: Turns the velocity items a feeder held into the run's table and, for each item, the
#: rows before it (items that cannot be decoded have none).
Rows = Callable[[List[Any]], Tuple[np.ndarray, List[int]]]


def sample_rows(samples: List[Any]) -> Tuple[np.ndarray, List[int]]:
    """Return the table of velocity samples (every one a row) and the rows before each."""
    return (np.array(samples, dtype=np.float64).reshape(-1, 5),
            list(range(len(samples) + 1)))


class RunFeeder:
    """
    Feeds samples of every kind to an estimator's handlers, velocity samples in runs.

    Velocity samples are held back, with the samples of other kinds between them, until
    :data:`RUN_LENGTH` of them have come or a wind sample does (the wind changes what the
    velocity samples give). Then the run is computed at once, and each sample held is
    handled at its place in it. Call :meth:`finish` after the last sample.
    """

    def __init__(self, estimator: Estimator, handlers: Mapping[str, Callable[[Any], Any]], *,
                 rows: Rows = sample_rows, run_length: int = RUN_LENGTH) -> None:
        """
        Feed ``estimator``, whose ``add_velocity`` takes the velocity samples.

        :param handlers: callables by kind for the other kinds. Each is called at its
            place in the run; it must leave the estimator's velocity path alone, as the
            battery, position and air samples do (an air sample may reconfigure the
            estimator: the run then computes its rest again), but for ``wind``'s.
        :param rows: turns the items held into the run's table (:data:`Rows`): by
            default the items are :class:`.samples.VelocitySample`; a bag's reader holds
            raw messages and decodes them at once.
        """
        self._estimator = estimator
        self._rows = rows
        self._run_length = run_length
        self._velocities: List[Any] = []
        self._held: List[Tuple[int, Callable[[Any], Any], Any]] = []
        #: What each run's :attr:`VelocityRun.computed` said, in order.
        self.computed_at_once: List[bool] = []
        self.handlers: Dict[str, Callable[[Any], Any]] = {
            kind: (self._flushing(handler) if kind == 'wind' else self._holding(handler))
            for kind, handler in handlers.items() if kind != 'velocity'}
        self.handlers['velocity'] = self.add_velocity

    def _flushing(self, handler: Callable[[Any], Any]) -> Callable[[Any], Any]:
        def handle(sample: Any) -> None:
            self.flush()
            handler(sample)
        return handle

    def _holding(self, handler: Callable[[Any], Any]) -> Callable[[Any], Any]:
        def handle(sample: Any) -> None:
            if self._velocities:
                self._held.append((len(self._velocities), handler, sample))
            else:
                handler(sample)
        return handle

    def add_velocity(self, item: Any) -> None:
        """Hold a velocity item back (and compute the run once it is full)."""
        velocities = self._velocities
        velocities.append(item)
        if len(velocities) >= self._run_length:
            self.flush()

    def feed(self, kind: str, sample: Any) -> None:
        """Feed one sample of any kind (kinds without a handler are dropped)."""
        handler = self.handlers.get(kind)
        if handler is not None:
            handler(sample)

    def flush(self) -> None:
        """Compute the items held back and handle each other sample at its place."""
        velocities, held = self._velocities, self._held
        if not velocities:
            return
        self._velocities, self._held = [], []
        table, before = self._rows(velocities)
        run = VelocityRun(self._estimator, table)
        for place, handler, sample in held:
            run.advance(before[place])
            handler(sample)
        run.advance(len(table))
        self.computed_at_once.extend(run.computed)

    def finish(self) -> None:
        """Handle what is held back: call after the last sample."""
        self.flush()


__all__ = ['MIN_RUN', 'Rows', 'RUN_LENGTH', 'RunFeeder', 'sample_rows', 'VelocityRun']
