"""
A flight controller's log as samples: what the ULog and DataFlash readers return.

A :class:`FlightLog` holds one flight's samples per kind, each list in time order, in the
conventions of :data:`..px4_samples.SAMPLE_CONVENTIONS` (ENU, ROS current sign), and
when the log tells it, when the vehicle was in the air. :meth:`FlightLog.stream` merges
the kinds into log order, as a bag reader yields its messages, so the estimator, the fit
and the replay never know which format a flight came from.
"""

from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from ..messages import Sample
from ...core.errors import InputError
from ...core.samples import (
    BatterySample, GeoSample, ImuSample, PoseSample, VelocitySample, WindSample)

#: The kinds of samples a log gives, in the order :meth:`FlightLog.stream` breaks ties.
KINDS = ('velocity', 'battery', 'pose', 'global_position', 'wind', 'imu')


def with_wind(kinds: Tuple[str, ...], use_wind: bool) -> Tuple[str, ...]:
    """Return ``kinds`` and, with ``use_wind``, the wind: a log's wind is fed only then."""
    return kinds + ('wind',) if use_wind else kinds


def with_imu(kinds: Tuple[str, ...], thrust_exponent: float) -> Tuple[str, ...]:
    """Return ``kinds`` and, with ``model.thrust_exponent`` above 0, the accelerometer."""
    return kinds + ('imu',) if thrust_exponent > 0.0 else kinds


class LogError(InputError):
    """A log cannot be used; the message is one line naming the log and the cause."""


@dataclass
class FlightLog:
    """
    One log's samples.

    :ivar path: the log file.
    :ivar format: ``ulog``, ``dataflash-binary`` or ``dataflash-text``.
    :ivar velocity: velocity samples (ENU), in time order.
    :ivar battery: battery samples (ROS current sign), in time order.
    :ivar pose: position samples (ENU, origin at the estimator's), in time order.
    :ivar global_position: geodetic fixes, in time order.
    :ivar wind: the flight controller's wind estimate (ENU, the air mass's velocity:
        the velocity through the air is the velocity less it), in time order.
    :ivar imu: the accelerometer's specific force (gravity included, body frame: only its
        magnitude is used), in time order.
    :ivar airborne: ``(stamps, flags)``: from each stamp on, whether the vehicle was in
        the air (armed and not landed); None when the log does not tell.
    :ivar sources: what each kind was read from (``vehicle_local_position``, ``XKF1``).
    :ivar notes: what the reader noticed, for the user (for example an unknown current).
    :ivar vehicle: the vehicle the log names (``ArduCopter V3.1``), or ''.
    """

    path: Path
    format: str  # noqa: A003  (the log's format, as the readers name it)
    velocity: List[VelocitySample] = field(default_factory=list)
    battery: List[BatterySample] = field(default_factory=list)
    pose: List[PoseSample] = field(default_factory=list)
    global_position: List[GeoSample] = field(default_factory=list)
    wind: List[WindSample] = field(default_factory=list)
    imu: List[ImuSample] = field(default_factory=list)
    airborne: Optional[Tuple[np.ndarray, np.ndarray]] = None
    sources: Dict[str, str] = field(default_factory=dict)
    notes: List[str] = field(default_factory=list)
    vehicle: str = ''

    def samples(self, kind: str) -> Sequence[Sample]:
        """Return the samples of one kind."""
        return getattr(self, kind)  # type: ignore[no-any-return]

    def messages(self) -> Dict[str, int]:
        """Return the number of samples per kind (the kinds the log has)."""
        return {kind: len(self.samples(kind)) for kind in KINDS if self.samples(kind)}

    def stream(self, kinds: Iterable[str] = KINDS) -> Iterator[Tuple[str, Sample]]:
        """Yield ``(kind, sample)`` of the chosen kinds in time order (stable by kind)."""
        wanted = set(kinds)
        chosen = [kind for kind in KINDS if kind in wanted and self.samples(kind)]
        lists = [self.samples(kind) for kind in chosen]
        if not lists:
            return iter(())
        stamps = np.concatenate([np.fromiter((s[0] for s in samples), np.float64,
                                             len(samples)) for samples in lists])
        ranks = np.concatenate([np.full(len(samples), rank, dtype=np.int8)
                                for rank, samples in enumerate(lists)])
        order = np.lexsort((ranks, stamps))  # by stamp, then kind; stable
        every = [sample for samples in lists for sample in samples]
        return zip([chosen[rank] for rank in ranks[order].tolist()],
                   [every[index] for index in order.tolist()])

    def in_the_air(self, stamp_s: np.ndarray) -> np.ndarray:
        """
        Return, per stamp, whether the log says the vehicle was in the air then.

        Before the first state the log gives, the first state holds (a log that starts in
        the air). Without any state, every stamp counts as in the air.
        """
        stamps = np.asarray(stamp_s, dtype=np.float64)
        if self.airborne is None or not len(self.airborne[0]):
            return np.ones(stamps.shape, dtype=bool)
        times, flags = self.airborne
        index = np.searchsorted(times, stamps, side='right') - 1
        return np.asarray(flags, dtype=bool)[np.clip(index, 0, None)]

    def duration_s(self) -> float:
        """Return the span of the battery samples, s (0 for fewer than two)."""
        if len(self.battery) < 2:
            return 0.0
        return self.battery[-1].stamp_s - self.battery[0].stamp_s

    def finish(self) -> 'FlightLog':
        """
        Complete a log its reader has filled, or refuse it in one line.

        The arrival time of every sample is its stamp (the log's clock, as a bag's log
        time is a bag replay's), and a log without velocity or battery samples is refused.

        :raises LogError: naming what is missing.
        """
        for kind in KINDS:
            samples = self.samples(kind)
            if any(s.received_s != s.received_s for s in samples):  # NaN: not given
                setattr(self, kind, [s if s.received_s == s.received_s
                                     else s._replace(received_s=s.stamp_s) for s in samples])
        missing = [what for what, samples in (('velocity', self.velocity),
                                              ('battery', self.battery)) if not samples]
        if missing:
            raise LogError(f'{self.path}: no {" and no ".join(missing)} data '
                           f'({self.format}; {self.what_it_holds()})')
        return self

    def what_it_holds(self) -> str:
        """Return what was read, for a message: ``velocity 315 (vehicle_local_position)``."""
        parts = [f'{kind} {count} ({self.sources.get(kind, "?")})'
                 for kind, count in self.messages().items()]
        return 'read ' + ', '.join(parts) if parts else 'nothing read'

    def current_known(self) -> bool:
        """Return whether any battery sample has a known current."""
        return any(math.isfinite(sample.current_a) for sample in self.battery)


Steps = Tuple[np.ndarray, np.ndarray]


def airborne_steps(stamps: Any, flags: Any) -> Steps:
    """Return ``(stamps, flags)`` sorted by stamp, as :attr:`FlightLog.airborne` holds."""
    times = np.asarray(stamps, dtype=np.float64)
    order = np.argsort(times, kind='stable')
    return times[order], np.asarray(flags, dtype=bool)[order]


def combine_states(first: Tuple[Any, Any], second: Tuple[Any, Any]) -> Steps:
    """
    Return the steps where both step functions hold (for example armed and not landed).

    Either may be empty: the other alone then decides.
    """
    a_times, a_flags = (np.asarray(v) for v in first)
    b_times, b_flags = (np.asarray(v) for v in second)
    if not a_times.size:
        return airborne_steps(b_times, b_flags)
    if not b_times.size:
        return airborne_steps(a_times, a_flags)
    times = np.union1d(a_times, b_times)

    def at(steps_t: np.ndarray, steps_f: np.ndarray) -> np.ndarray:
        order = np.argsort(steps_t, kind='stable')
        index = np.searchsorted(steps_t[order], times, side='right') - 1
        return np.asarray(steps_f, dtype=bool)[order][np.clip(index, 0, None)]

    return times, at(a_times, a_flags) & at(b_times, b_flags)


def log_format(path: Path) -> Optional[str]:
    """
    Tell a flight log by its first bytes: ``ulog``, ``dataflash-binary``, ``dataflash-text``.

    None for anything else (a bag, a folder). The extension is not looked at.
    """
    if not path.is_file():
        return None
    try:
        with path.open('rb') as stream:
            head = stream.read(4096)
    except OSError:
        return None
    if head.startswith(b'ULog\x01\x12\x35'):
        return 'ulog'
    if head[:3] == b'\xa3\x95\x80':  # a DataFlash message header, then FMT's type
        return 'dataflash-binary'
    text = head.decode('latin-1')
    if any(line.startswith('FMT,') for line in text.splitlines()[:64]):
        return 'dataflash-text'
    return None


def is_flight_log(path: Path) -> bool:
    """Return whether ``path`` is a ULog or DataFlash log (by content)."""
    return log_format(Path(path)) is not None
