"""
Replay a recorded flight (a bag, a ULog or a DataFlash log) through the node's estimator.

It writes a CSV and an optional output bag.

The same :class:`.core.estimator.Estimator` the live node runs is fed the same stamped
samples, in log order, with the log time as arrival time. So a bag replayed gives the
predicted and measured power the node gave live.
"""

import contextlib
import dataclasses
from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any, Callable, Dict, IO, List, Optional, Union

from rosbags.highlevel import AnyReader

from .bag_export import sample_message
from ..core.atomic import all_or_nothing, atomic_output
from ..core.config import ModelConfig, with_conventions
from ..core.diagnostics import DIAGNOSTIC_LEVELS
from ..core.estimator import Estimator
from ..core.learned_file import initial_state, save_learned
from ..core.mission.plan import Mission
from ..core.replay_rows import (  # noqa: F401  (the columns, imported from here too)
    ENDURANCE_COLUMNS, LEARNING_COLUMNS, MISSION_COLUMNS, PACK_COLUMNS, REPLAY_COLUMNS,
    replay_columns, ReplayRows, WIND_COLUMNS)
from ..core.samples import BatterySample, VelocitySample
from ..core.velocity_run import RunFeeder
from ..sources.bags.reader import (
    feed_in_runs, find_topics, guarded_messages, iter_records, jazzy_typestore, open_bag,
    ReadStats)
from ..sources.bags.writer import BagWriter, diagnostic_array, float64, open_bag_writer
from ..sources.flights import check_no_topics
from ..sources.logs import is_flight_log, read_log
from ..sources.logs.flight_log import KINDS, with_imu, with_wind
from ..sources.messages import Sample
from ..sources.progress import progress_bar
from ..sources.px4_samples import SAMPLE_CONVENTIONS
from ..sources.topics import TopicNames

#: Output topics written to ``--bag-out``, as the node publishes them.
OUTPUT_TOPICS = {'predicted': '/power/predicted', 'adapted': '/power/adapted',
                 'measured': '/power/measured',
                 'time': '/endurance/time_remaining', 'range': '/endurance/range_remaining',
                 'diagnostics': '/diagnostics',
                 'mission_remaining': '/mission/energy_remaining',
                 'return_energy': '/endurance/return_energy',
                 'return_margin': '/endurance/return_margin',
                 'state_of_charge': '/battery/state_of_charge',
                 'internal_resistance': '/battery/internal_resistance',
                 'voltage_at_landing': '/battery/voltage_at_landing'}
_FLOAT64 = 'std_msgs/msg/Float64'
_DIAGNOSTICS = 'diagnostic_msgs/msg/DiagnosticArray'


@dataclass
class ReplaySummary:
    """
    What a replay did.

    :ivar rows: battery rows written to the CSV.
    :ivar messages: samples read, per kind.
    :ivar rejected: rejected samples by ``topic.reason``.
    :ivar undecodable: messages that could not be decoded.
    :ivar measured_energy_j: integral of measured power over the rows in the air
        (measured above half the prediction; trapezoid over consecutive such rows).
    :ivar predicted_energy_j: integral of predicted power over the same rows.
    :ivar mape_pct: mean |predicted - measured| / measured over the rows in the air, in %.
    :ivar airborne_rows: the rows in the air.
    :ivar notes: what the reader of a log noticed (an unknown current, say).
    """

    rows: int = 0
    messages: Dict[str, int] = field(default_factory=dict)
    rejected: Dict[str, int] = field(default_factory=dict)
    undecodable: int = 0
    measured_energy_j: float = 0.0
    predicted_energy_j: float = 0.0
    mape_pct: float = math.nan
    airborne_rows: int = 0
    notes: List[str] = field(default_factory=list)


def replay_bag(path: Union[str, Path], config: ModelConfig, csv_path: Union[str, Path], *,
               bag_out: Optional[Union[str, Path]] = None, storage: str = 'sqlite3',
               topics: TopicNames = TopicNames(), diagnostics_period_s: Optional[float] = None,
               mission: Optional[Mission] = None) -> ReplaySummary:
    """
    Replay one bag; write the CSV (and the output bag) atomically.

    :param mission: a mission to follow: the pose (and a NavSatFix) are fed to the
        estimator, and the rows carry :data:`MISSION_COLUMNS`.
    :param topics: the bag's topics to read (by message type where not named; the pose is
        read with a mission only).
    :raises BagError: for unusable bags or topics.
    """
    period = diagnostics_period_s or 1.0 / config.estimator.diagnostics_rate_hz
    if is_flight_log(Path(path)):
        check_no_topics(Path(path), topics)
        return _replay_log(Path(path), config, csv_path, bag_out=bag_out, storage=storage,
                           period_s=period, mission=mission)
    summary = ReplaySummary()
    estimator = _estimator(config)
    if mission is not None:
        estimator.set_mission(mission)
    with contextlib.ExitStack() as stack:
        stack.enter_context(all_or_nothing())
        reader = stack.enter_context(open_bag(path))
        chosen = find_topics(reader, path, topics=topics, with_global=mission is not None,
                             with_air=True, with_imu=config.model.thrust_exponent > 0.0,
                             with_pose=mission is not None)
        if mission is None:
            # Without a mission the estimator needs no position; --bag-out copies the pose.
            chosen = dataclasses.replace(chosen, pose=None)
        stream = stack.enter_context(atomic_output(csv_path, option='--csv'))
        out = (stack.enter_context(open_bag_writer(bag_out, storage=storage))
               if bag_out is not None else None)
        pack, wind = config.battery.circuit() is not None, config.learning.wind_sd_mps > 0.0
        stream.write(','.join(replay_columns(mission=mission is not None, pack=pack,
                                             wind=wind)) + '\n')
        bar = progress_bar(sum(c.msgcount for c in chosen.connections()), Path(path).name)
        if bar is not None:
            stack.callback(bar.close)
        if out is not None:
            _copy_other_topics(reader, chosen, out, path)
        state = _ReplayState(estimator, stream, out, summary, period,
                             mission=mission is not None, pack=pack, wind=wind)
        stats = ReadStats({})
        if out is None:
            # The hot loop of a plain replay: no output bag.
            feed_in_runs(reader, chosen, path, state.handlers, estimator=estimator,
                         stats=stats, progress=bar.update if bar is not None else None)
        else:
            for kind, sample, connection, log_ns, raw in iter_records(reader, chosen, path,
                                                                      stats=stats):
                if out is not None:
                    out.write_raw(connection.topic, connection.msgtype, log_ns,
                                  _as_cdr(reader, raw, connection.msgtype))
                if sample is not None:
                    state.feed(kind, sample)
                if bar is not None:
                    bar.update(1)
        state.finish()
        _save_learned(estimator)
    summary.messages = dict(stats.messages)
    summary.undecodable = stats.undecodable
    summary.rejected = estimator.rejected_counts()
    return summary


def _replay_log(path: Path, config: ModelConfig, csv_path: Union[str, Path], *,
                bag_out: Optional[Union[str, Path]], storage: str, period_s: float,
                mission: Optional[Mission]) -> ReplaySummary:
    """Replay a ULog or DataFlash log as :func:`replay_bag` replays a bag."""
    log = read_log(path)
    summary = ReplaySummary(notes=list(log.notes))
    estimator = _estimator(with_conventions(config, SAMPLE_CONVENTIONS))
    if mission is not None:
        estimator.set_mission(mission)
    with contextlib.ExitStack() as stack:
        stack.enter_context(all_or_nothing())
        stream = stack.enter_context(atomic_output(csv_path, option='--csv'))
        out = (stack.enter_context(open_bag_writer(bag_out, storage=storage))
               if bag_out is not None else None)
        pack, wind = config.battery.circuit() is not None, config.learning.wind_sd_mps > 0.0
        stream.write(','.join(replay_columns(mission=mission is not None, pack=pack,
                                             wind=wind)) + '\n')
        state = _ReplayState(estimator, stream, out, summary, period_s,
                             mission=mission is not None, pack=pack, wind=wind)
        # The position is fed to a mission; an output bag carries every input.
        kinds = (KINDS if mission is not None or out is not None else
                 with_imu(with_wind(('velocity', 'battery'), config.estimator.use_wind),
                          config.model.thrust_exponent))
        if out is None:  # the hot loop: velocity samples in runs
            feeder = RunFeeder(estimator, state.handlers)
            for kind, sample in log.stream(kinds):
                feeder.feed(kind, sample)
            feeder.finish()
        else:
            for kind, sample in log.stream(kinds):
                out.write(*sample_message(kind, sample, source=log.path))
                state.feed(kind, sample)
        state.finish()
        _save_learned(estimator)
    summary.messages = log.messages()
    summary.rejected = estimator.rejected_counts()
    return summary


def _estimator(config: ModelConfig) -> Estimator:
    """Return the estimator of a replay, learning from ``learning.initial_file`` if set."""
    estimator = Estimator(config)
    initial = initial_state(config)
    if initial is not None:
        estimator.set_learned(initial)
    return estimator


def _save_learned(estimator: Estimator) -> None:
    """Write the learned file to ``learning.output_file`` as the node does at shutdown."""
    save_learned(estimator.config, estimator.learned_state())


def _as_cdr(reader: AnyReader, raw: bytes, msgtype: str) -> Union[bytes, memoryview]:
    if reader.is2:
        return raw
    return jazzy_typestore().serialize_cdr(reader.deserialize(raw, msgtype), msgtype)


def _copy_other_topics(reader, topics, out, path) -> None:
    """Copy the input bag's other topics (those the estimator does not read) unchanged."""
    used = {c.id for c in topics.connections()}
    others = [c for c in reader.connections if c.id not in used
              and c.msgtype in jazzy_typestore().types]
    if not others:
        return
    for connection, log_ns, raw in guarded_messages(reader, path, others):
        out.write_raw(connection.topic, connection.msgtype, log_ns,
                      _as_cdr(reader, raw, connection.msgtype))


#: The wind cells of a replay without the wind's columns (never written).
_NO_WIND = (math.nan, math.nan)


class _ReplayState:
    """Feeds the estimator, writes rows and output messages, accumulates the summary."""

    def __init__(self, estimator: Estimator, stream: IO[str], out: Optional[BagWriter],
                 summary: ReplaySummary, period_s: float, *, mission: bool = False,
                 pack: bool = False, wind: bool = False) -> None:
        self.estimator = estimator
        self.write_line = stream.write
        self.out = out
        self.summary = summary
        self.period_s = period_s
        self.next_diagnostics = math.nan
        self.rows = ReplayRows(mission=mission, pack=pack, wind=wind)
        self.mission = mission
        self.pack = pack
        self.wind = wind
        self.handlers: Dict[str, Callable[[Any], Any]] = {
            'velocity': self._velocity, 'battery': self._battery,
            'wind': self.estimator.add_wind, 'pose': self.estimator.add_pose,
            'global_position': self.estimator.add_global,
            'static_pressure': self.estimator.add_static_pressure,
            'temperature': self.estimator.add_temperature, 'imu': self.estimator.add_imu}

    def feed(self, kind: str, sample: Sample) -> None:
        if self.out is not None:
            self._diagnostics_until(sample.received_s)
        if self.mission or kind not in ('pose', 'global_position'):
            self.handlers[kind](sample)

    def _velocity(self, sample: VelocitySample) -> None:
        update = self.estimator.add_velocity(sample)
        if update is None:
            return
        if self.out is not None:
            self.out.write(OUTPUT_TOPICS['predicted'], _FLOAT64,
                           int(sample.received_s * 1e9), float64(update.predicted_power_w))

    def _battery(self, sample: BatterySample) -> None:
        estimator = self.estimator
        update = estimator.add_battery(sample)
        if update is None:
            return
        self.write_line(self.rows.line(sample.stamp_s, estimator.latest_velocity, update,
                                       estimator.learned_wind_enu() if self.wind else _NO_WIND))
        if self.out is not None:
            log_ns = int(sample.received_s * 1e9)
            self.out.write(OUTPUT_TOPICS['measured'], _FLOAT64, log_ns,
                           float64(update.measured_power_w))
            self.out.write(OUTPUT_TOPICS['adapted'], _FLOAT64, log_ns,
                           float64(update.adapted_power_w))
            self.out.write(OUTPUT_TOPICS['time'], _FLOAT64, log_ns,
                           float64(update.time_remaining_s))
            self.out.write(OUTPUT_TOPICS['range'], _FLOAT64, log_ns,
                           float64(update.range_remaining_m))
            if self.pack:
                for key, value in (('state_of_charge', update.state_of_charge),
                                   ('internal_resistance', update.internal_resistance_ohm),
                                   ('voltage_at_landing', update.voltage_at_landing_v)):
                    self.out.write(OUTPUT_TOPICS[key], _FLOAT64, log_ns, float64(value))
            if self.mission:
                for key, joules in (('mission_remaining', update.mission_energy_remaining_j),
                                    ('return_energy', update.return_energy_j),
                                    ('return_margin', update.return_margin_j)):
                    self.out.write(OUTPUT_TOPICS[key], _FLOAT64, log_ns,
                                   float64(joules / 3600.0))

    def _diagnostics_until(self, log_s: float) -> None:
        """
        Write the diagnostics due by ``log_s``: at most two per message, whatever the gap.

        The status of the first tick due is written, and after a gap the status at the
        last tick before ``log_s`` too (stale, as the node would have said); the ticks in
        between are not written. So the written bag grows with the messages, never with
        the gaps of the log time between them.
        """
        if not math.isfinite(self.next_diagnostics):
            self.next_diagnostics = log_s + self.period_s
            return
        if log_s < self.next_diagnostics:
            return
        self._write_diagnostics(self.next_diagnostics)
        missed = math.floor((log_s - self.next_diagnostics) / self.period_s)
        if missed >= 1:
            self._write_diagnostics(self.next_diagnostics + missed * self.period_s)
        self.next_diagnostics += (missed + 1) * self.period_s

    def _write_diagnostics(self, stamp_s: float) -> None:
        if self.out is None:
            return
        status = self.estimator.status(stamp_s)
        message = diagnostic_array(
            stamp_s, level=DIAGNOSTIC_LEVELS[status.level],
            name='power_estimator: power and endurance',
            message=status.message, hardware_id='power_estimator (replay)',
            values=status.values)
        self.out.write(OUTPUT_TOPICS['diagnostics'], _DIAGNOSTICS, int(stamp_s * 1e9), message)

    def finish(self) -> None:
        rows, summary = self.rows, self.summary
        summary.rows, summary.airborne_rows = rows.rows, rows.airborne_rows
        summary.measured_energy_j = rows.measured_energy_j
        summary.predicted_energy_j = rows.predicted_energy_j
        if rows.airborne_rows:
            summary.mape_pct = 100.0 * rows.ape_sum / rows.airborne_rows
