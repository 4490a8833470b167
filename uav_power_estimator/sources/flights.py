"""
Turn a recorded flight (a bag, a ULog or a DataFlash log) into aligned samples for fitting.

And read the power estimate the node's endurance used, per battery message.
"""

from array import array
import dataclasses
from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .bags.metadata import bag_payload_kg
from .bags.reader import feed_samples, find_topics, iter_samples, open_bag, ReadStats
from .logs import is_flight_log, LogError, read_log
from .logs.flight_log import with_imu, with_wind
from .messages import Sample
from .progress import progress_bar
from .px4_samples import SAMPLE_CONVENTIONS
from .topics import TopicNames
from ..core.config import apply_overrides, config_from_mapping, ModelConfig, with_conventions
from ..core.dataset import align, AlignedFlight, at_stamps
from ..core.estimator import Estimator
from ..core.learning import LearnedState
from ..core.samples import BatterySample, PoseSample, VelocitySample, WindSample


@dataclass(frozen=True)
class FlightData:
    """
    One bag's samples, aligned, with what reading met.

    :ivar path: the bag.
    :ivar samples: battery samples with the velocity of their interval.
    :ivar rejected: samples the estimator rejected, by ``topic.reason``.
    :ivar messages: samples read per kind.
    :ivar has_pose: whether a PoseStamped topic gave the height.
    :ivar battery_voltage: ``(stamps, volts)`` of the battery samples the estimator took
        (the stamps of ``samples`` among them), or None.
    :ivar battery_power_w: the measured power of those samples (NaN without a current).
    :ivar battery_percentage: the battery's state of charge of those samples, 0 to 1 (NaN
        where it gave none).
    """

    path: Path
    samples: AlignedFlight
    rejected: Dict[str, int]
    messages: Dict[str, int]
    has_pose: bool
    battery_voltage: Optional[Tuple[np.ndarray, np.ndarray]] = None
    battery_power_w: Optional[np.ndarray] = None
    battery_percentage: Optional[np.ndarray] = None

    def voltage_at(self, stamp_s: np.ndarray) -> np.ndarray:
        """Return the pack voltage at these battery stamps (NaN where none was taken)."""
        if self.battery_voltage is None:
            return np.full(np.shape(stamp_s), np.nan)
        return at_stamps(stamp_s, *self.battery_voltage)


def config_for_bag(values: Mapping[str, Any], bag: Union[str, Path],
                   overrides: Sequence[str] = (), *, source: str = '') -> ModelConfig:
    """
    Return the configuration one bag is read with.

    The bag's recorded payload (metadata ``payload_kg``) sets ``airframe.payload_kg``
    unless an override sets it.
    """
    merged = dict(values)
    payload = bag_payload_kg(bag)
    if payload is not None:
        merged['airframe.payload_kg'] = payload
    return config_from_mapping(apply_overrides(merged, overrides), source=source)


def read_flight(path: Union[str, Path], config: ModelConfig, *,
                topics: TopicNames = TopicNames()) -> FlightData:
    """
    Read a flight and align it; frames, signs and unknown values as the node handles them.

    The velocity is the one the model sees (air-relative with ``use_wind``). A ULog or
    DataFlash log (told by content) is read by :func:`..logs.read_log`; its own
    air/ground state then leaves out the samples on the ground.

    :param topics: the bag's topics to read (by message type where not named).

    :raises BagError: for unusable bags or topics.
    :raises LogError: for unusable logs, a log without measured current, or topic
        options given with a log.
    """
    if is_flight_log(Path(path)):
        check_no_topics(Path(path), topics)
        return _read_log_flight(Path(path), config)
    estimator = Estimator(config, predict=False)
    collect = _Collector(estimator)
    stats = ReadStats({})
    with open_bag(path) as reader:
        chosen = find_topics(reader, path, topics=topics)
        bar = progress_bar(sum(c.msgcount for c in chosen.connections()), Path(path).name)
        try:
            for _kind, sample in iter_samples(reader, chosen, path, stats=stats):
                if bar is not None:
                    bar.update(1)
                collect(sample)
        finally:
            if bar is not None:
                bar.close()
    return collect.flight(Path(path), config, dict(stats.messages))


def check_no_topics(path: Path, topics: TopicNames) -> None:
    """
    Refuse topic options for a log, which has no topics to choose.

    :raises LogError: naming the first option given.
    """
    given = topics.given()
    if given:
        option, topic = given[0]
        raise LogError(f'{path}: {option} {topic}: a flight log has no topics to choose '
                       '(the option is for bags)')


def _read_log_flight(path: Path, config: ModelConfig) -> FlightData:
    """Read a ULog or DataFlash log as :func:`read_flight` reads a bag."""
    log = read_log(path)
    if not log.current_known():
        raise LogError(f'{path}: {log.notes[-1]}; a fit needs it')
    collect = _Collector(Estimator(with_conventions(config, SAMPLE_CONVENTIONS),
                                   predict=False))
    for _kind, sample in log.stream(with_wind(('velocity', 'battery', 'pose'),
                                              config.estimator.use_wind)):
        collect(sample)
    flight = collect.flight(path, config, log.messages())
    if log.airborne is None:
        return flight
    # The log's own land detector leaves out the ground.
    return dataclasses.replace(flight, samples=flight.samples.select(
        log.in_the_air(flight.samples.stamp_s)))


class _Collector:
    """Feeds samples to an estimator and keeps what it accepted, in compact arrays."""

    def __init__(self, estimator: Estimator) -> None:
        self.estimator = estimator
        # 8 bytes a value: a 10-hour flight at 50 Hz holds 43 MB of velocity.
        self.velocity = (array('d'), array('d'), array('d'))
        # stamp, power, voltage, percentage
        self.battery = (array('d'), array('d'), array('d'), array('d'))
        self.pose = (array('d'), array('d'))

    def __call__(self, sample: Sample) -> None:
        estimator = self.estimator
        if isinstance(sample, VelocitySample):
            moved = estimator.add_velocity(sample)
            if moved is not None:
                self.velocity[0].append(sample.stamp_s)
                self.velocity[1].append(moved.air_horizontal_speed_mps)
                self.velocity[2].append(moved.air_vertical_speed_mps)
        elif isinstance(sample, BatterySample):
            measured = estimator.add_battery(sample)
            if measured is not None:
                self.battery[0].append(sample.stamp_s)
                self.battery[1].append(measured.measured_power_w)
                self.battery[2].append(sample.voltage_v)
                self.battery[3].append(sample.percentage)
        elif isinstance(sample, WindSample):
            estimator.add_wind(sample)
        elif isinstance(sample, PoseSample) and math.isfinite(sample.z) and \
                math.isfinite(sample.stamp_s):
            self.pose[0].append(sample.stamp_s)
            self.pose[1].append(sample.z)

    def flight(self, path: Path, config: ModelConfig, messages: Dict[str, int]
               ) -> FlightData:
        """Return the aligned flight of what was fed."""
        velocity, battery, pose = self.velocity, self.battery, self.pose
        has_pose = len(pose[0]) > 0
        samples = align(np.asarray(velocity[0]), np.asarray(velocity[1]),
                        np.asarray(velocity[2]), np.asarray(battery[0]), np.asarray(battery[1]),
                        weight_n=config.airframe.weight_n,
                        pose_stamp_s=np.asarray(pose[0]) if has_pose else None,
                        pose_z_m=np.asarray(pose[1]) if has_pose else None)
        return FlightData(path, samples, self.estimator.rejected_counts(), messages, has_pose,
                          (np.asarray(battery[0]), np.asarray(battery[2])),
                          np.asarray(battery[1]), np.asarray(battery[3]))


@dataclass(frozen=True)
class EnduranceTrace:
    """
    What the node published, per accepted battery message of a flight.

    The fields are those of the :class:`.BatteryUpdate` that the node publishes and the
    replay writes (``test/jobs/test_published_outputs.py`` holds them equal to the
    replay's CSV, row by row).

    :ivar stamp_s: battery header stamps.
    :ivar voltage_v: the pack voltage.
    :ivar power_estimate_w: the power the time remaining divided by (``power_estimate_w``).
    :ivar adapted_power_w: the learned model's power (``power/adapted``; NaN without a
        velocity).
    :ivar predicted_power_w: the feed-forward prediction at the latest velocity then.
    :ivar time_remaining_s: ``endurance/time_remaining``.
    :ivar learned: what the estimator had learned at the end.
    """

    stamp_s: np.ndarray
    voltage_v: np.ndarray
    power_estimate_w: np.ndarray
    adapted_power_w: np.ndarray
    predicted_power_w: np.ndarray
    time_remaining_s: np.ndarray
    learned: LearnedState


def read_endurance(path: Union[str, Path], config: ModelConfig, *,
                   learned: Optional[LearnedState] = None) -> EnduranceTrace:
    """
    Feed a bag to the estimator as ``uav-power replay`` does and trace what it publishes.

    :param learned: the learned state to start from (``learning.initial_file``; default
        the file's own).
    :raises BagError: for unusable bags or topics.
    :raises LogError: for unusable logs.
    """
    log = read_log(path) if is_flight_log(Path(path)) else None
    estimator = Estimator(with_conventions(config, SAMPLE_CONVENTIONS) if log else config)
    if learned is not None:
        estimator.set_learned(learned)
    rows = tuple(array('d') for _ in range(6))

    def battery(sample: BatterySample) -> None:
        update = estimator.add_battery(sample)
        if update is not None:
            latest = estimator.latest_velocity
            for row, value in zip(rows, (sample.stamp_s, sample.voltage_v,
                                         update.power_estimate_w, update.adapted_power_w,
                                         latest.predicted_power_w if latest else math.nan,
                                         update.time_remaining_s)):
                row.append(value)

    def trace() -> EnduranceTrace:
        stamp, voltage, estimate, adapted, predicted, time_s = (np.asarray(row)
                                                                for row in rows)
        return EnduranceTrace(stamp, voltage, estimate, adapted, predicted, time_s,
                              estimator.learned_state())

    if log is not None:
        for kind, sample in log.stream(with_imu(
                with_wind(('velocity', 'battery'), estimator.settings.use_wind),
                config.model.thrust_exponent)):
            if kind == 'velocity':
                estimator.add_velocity(sample)  # type: ignore[arg-type]
            elif kind == 'wind':
                estimator.add_wind(sample)  # type: ignore[arg-type]
            elif kind == 'imu':
                estimator.add_imu(sample)  # type: ignore[arg-type]
            else:
                battery(sample)  # type: ignore[arg-type]
        return trace()
    with open_bag(path) as reader:
        # The estimator does not use the height.
        topics = find_topics(reader, path, with_air=True,
                             with_imu=config.model.thrust_exponent > 0.0, with_pose=False)
        feed_samples(reader, topics, path, {
            'velocity': estimator.add_velocity, 'wind': estimator.add_wind, 'battery': battery,
            'static_pressure': estimator.add_static_pressure,
            'temperature': estimator.add_temperature, 'imu': estimator.add_imu})
    return trace()
