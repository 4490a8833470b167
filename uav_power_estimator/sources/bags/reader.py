"""
Read recorded flights with rosbags: rosbag2 (sqlite3, mcap) and ROS 1 bags, no ROS needed.

Topics are found by type (TwistStamped velocity, BatteryState battery, optional PoseStamped
pose, and a Vector3Stamped wind whose topic's name holds ``wind``: the type carries
anything, an airspeed or a magnetic field among them; the air sensors' and the IMU's,
mavros's topic or the only one); options choose among several.
Messages stream in log order and are decoded by :mod:`.decode`, so memory stays flat
whatever the bag's length.
"""

import contextlib
from dataclasses import dataclass
import functools
import importlib
from pathlib import Path
import sqlite3
import struct
from typing import (
    Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Type, Union)
import zlib

from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Connection
from rosbags.rosbag1 import ReaderError as Rosbag1ReaderError
from rosbags.rosbag2 import ReaderError as Rosbag2ReaderError
from rosbags.serde import SerdeError
from rosbags.typesys import get_typestore, Stores, TypesysError
from rosbags.typesys.store import Typestore

from .decode import DECODERS, OtherEncoding, velocity_rows
from ..messages import Sample, SAMPLE_OF
from ..topics import (
    MAVROS_BATTERY, MAVROS_IMU, MAVROS_POSE, MAVROS_STATIC_PRESSURE, MAVROS_TEMPERATURE,
    MAVROS_VELOCITY, TopicNames)
from ...core.errors import InputError, one_line
from ...core.velocity_run import RunFeeder


VELOCITY_TYPE = 'geometry_msgs/msg/TwistStamped'


BATTERY_TYPE = 'sensor_msgs/msg/BatteryState'


POSE_TYPE = 'geometry_msgs/msg/PoseStamped'


WIND_TYPE = 'geometry_msgs/msg/Vector3Stamped'


GLOBAL_TYPE = 'sensor_msgs/msg/NavSatFix'


PRESSURE_TYPE = 'sensor_msgs/msg/FluidPressure'


TEMPERATURE_TYPE = 'sensor_msgs/msg/Temperature'


IMU_TYPE = 'sensor_msgs/msg/Imu'


@functools.lru_cache(maxsize=None)
def jazzy_typestore() -> Typestore:
    """
    Return the ROS 2 Jazzy typestore, built on first use.

    It serves bags that carry no message definitions, and writing. Building it costs about
    0.1 s of start-up, which a replay of a bag with its definitions (rosbag2 from Humble
    on, mcap, ROS 1) does not pay.
    """
    return get_typestore(Stores.ROS2_JAZZY)


class BagError(InputError):
    """A bag cannot be used; the message is one line naming the bag and the cause."""


@dataclass(frozen=True)
class FlightTopics:
    """The connections chosen in one bag."""

    velocity: Connection
    battery: Connection
    pose: Optional[Connection] = None
    wind: Optional[Connection] = None
    global_position: Optional[Connection] = None
    static_pressure: Optional[Connection] = None
    temperature: Optional[Connection] = None
    imu: Optional[Connection] = None

    def connections(self) -> List[Connection]:
        """Return the chosen connections."""
        return [c for c in (self.velocity, self.battery, self.pose, self.wind,
                            self.global_position, self.static_pressure, self.temperature,
                            self.imu)
                if c]


def is_bag_folder(path: Path) -> bool:
    """Return whether a folder is a rosbag2 bag: metadata.yaml, or mcap or db3 files."""
    return path.is_dir() and ((path / 'metadata.yaml').exists() or any(path.glob('*.mcap'))
                              or any(path.glob('*.db3')))


@contextlib.contextmanager
def open_bag(path: Union[str, Path]) -> Iterator[AnyReader]:
    """
    Open a bag for reading, as a context manager that closes it.

    :raises BagError: for a missing, empty, truncated or corrupt bag, or unknown storage.
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f'{path}: no such bag')
    if path.is_dir() and not is_bag_folder(path):
        raise BagError(f'{path}: not a rosbag2 folder (no metadata.yaml)')
    if not path.is_dir() and not path.is_file():  # a FIFO or a device would block a read
        raise BagError(f'{path}: not a regular file or a bag folder')
    try:
        reader = _open_any_reader(path)
    except BAG_ERRORS as error:
        raise BagError(f'{path}: cannot open bag: {one_line(error)}') from None
    try:
        yield reader
    finally:
        reader.close()


def _open_any_reader(path: Path) -> AnyReader:
    """Open a bag with the message definitions it carries, else with Jazzy's."""
    reader = AnyReader([path])
    try:
        reader.open()
    except AnyReaderError:
        # No definitions in the bag (or a bag that does not open at all: the second try
        # then reports why).
        reader = AnyReader([path], default_typestore=jazzy_typestore())
        reader.open()
    return reader


def _choose(reader: AnyReader, path: Path, msgtype: str, topic: Optional[str],
            option: str, required: bool, *, named_like: str = '',
            mavros: str = '') -> Optional[Connection]:
    """
    Return the connection named ``topic``, else the only one of its type.

    Among several, ``mavros`` (mavros's topic of the kind) when every other is mavros's
    too: mavros records its body-frame velocity, its setpoints and a vision pose with the
    same types, and its local position is the one meant. Any other mix needs ``option``.
    """
    candidates = [c for c in reader.connections if c.msgtype == msgtype
                  and named_like in c.topic.rsplit('/', 1)[-1].lower()]
    if topic is not None:
        named = [c for c in reader.connections if c.topic == topic]
        if not named:
            raise BagError(f'{path}: {option} {topic}: no such topic; {_listing(reader)}')
        if named[0].msgtype != msgtype:
            raise BagError(f'{path}: {option} {topic} is {named[0].msgtype}, '
                           f'expected {msgtype}')
        return named[0]
    topics = sorted({c.topic for c in candidates})
    if len(topics) > 1 and mavros in topics and all(t.startswith('/mavros/') for t in topics):
        return next(c for c in candidates if c.topic == mavros)
    if len(topics) > 1:
        raise BagError(f'{path}: several {msgtype} topics ({", ".join(topics)}); '
                       f'choose one with {option}')
    if not topics:
        if required:
            raise BagError(f'{path}: no {msgtype} topic; {_listing(reader)}')
        return None
    return candidates[0]


def _air_topic(reader: AnyReader, msgtype: str, preferred: str) -> Optional[Connection]:
    """
    Return the connection of an air sensor or the IMU: the mavros topic, else the only one.

    Several others (mavros publishes temperature_imu beside temperature_baro) and none of
    them the preferred one: None, since guessing the wrong sensor would skew the density.
    """
    candidates = [c for c in reader.connections if c.msgtype == msgtype]
    for connection in candidates:
        if connection.topic == preferred:
            return connection
    return candidates[0] if len({c.topic for c in candidates}) == 1 else None


def _listing(reader: AnyReader) -> str:
    found = sorted({(c.topic, c.msgtype) for c in reader.connections})
    if not found:
        return 'the bag holds no topics'
    return 'the bag holds ' + ', '.join(f'{topic} ({msgtype})' for topic, msgtype in found)


def find_topics(reader: AnyReader, path: Union[str, Path], *,
                topics: TopicNames = TopicNames(),
                global_topic: Optional[str] = None, with_global: bool = False,
                with_air: bool = False, with_imu: bool = False,
                with_pose: bool = True) -> FlightTopics:
    """
    Choose the velocity, battery, pose and wind connections, by type unless named.

    Each topic ``topics`` names is taken; the others are picked by their message type.

    With ``with_global`` (or a ``global_topic``), the NavSatFix too; with ``with_air``,
    the static pressure and the temperature when the bag has them (:func:`_air_topic`);
    with ``with_imu``, the IMU (sensor_msgs/Imu) the same way. Without ``with_pose`` (a
    reader that needs no height) the pose is only chosen when ``topics`` names it:
    a bag of several PoseStamped topics (mavros's local position, its setpoints, a
    vision pose) needs no choice then.

    :raises BagError: when a required topic is missing or ambiguous, listing what the bag
        holds.
    """
    path = Path(path)
    velocity = _choose(reader, path, VELOCITY_TYPE, topics.velocity, '--velocity-topic', False,
                       mavros=MAVROS_VELOCITY)
    battery = _choose(reader, path, BATTERY_TYPE, topics.battery, '--battery-topic', False,
                      mavros=MAVROS_BATTERY)
    if velocity is None or battery is None:
        wanted = (('velocity (TwistStamped)', velocity), ('battery (BatteryState)', battery))
        missing = ' and '.join(name for name, conn in wanted if conn is None)
        raise BagError(f'{path}: no {missing} topic; {_listing(reader)}')
    pose = (_choose(reader, path, POSE_TYPE, topics.pose, '--pose-topic', False,
                    mavros=MAVROS_POSE) if with_pose or topics.pose is not None else None)
    # By type only for a topic named like a wind: CMU's /cmu/airspeed is a Vector3Stamped
    # in the body frame, and so are magnetic fields and accelerations.
    wind = _choose(reader, path, WIND_TYPE, topics.wind, '--wind-topic', False,
                   named_like='wind')
    fix = (_choose(reader, path, GLOBAL_TYPE, global_topic, '--global-topic', False)
           if with_global or global_topic else None)
    imu = _air_topic(reader, IMU_TYPE, MAVROS_IMU) if with_imu else None
    if not with_air:
        return FlightTopics(velocity, battery, pose, wind, fix, imu=imu)
    return FlightTopics(velocity, battery, pose, wind, fix,
                        _air_topic(reader, PRESSURE_TYPE, MAVROS_STATIC_PRESSURE),
                        _air_topic(reader, TEMPERATURE_TYPE, MAVROS_TEMPERATURE), imu)


@dataclass
class ReadStats:
    """What reading a bag met: messages per kind and undecodable ones."""

    messages: Dict[str, int]
    undecodable: int = 0


#: What a field decoder or the generic deserialiser raises on a malformed message.
DECODE_ERRORS = (struct.error, ValueError, IndexError, AssertionError, TypeError, KeyError,
                 AnyReaderError, SerdeError, OverflowError, MemoryError, RecursionError)


def _optional_errors(*names: Tuple[str, str]) -> Tuple[Type[BaseException], ...]:
    """Return the exception classes of the storage libraries that are installed."""
    found = []
    for module, name in names:
        try:
            found.append(getattr(importlib.import_module(module), name))
        except (ImportError, AttributeError):
            continue
    return tuple(found)


#: What rosbags raises, or lets through from the layers below it, on a truncated or damaged
#: bag: its own errors, and what a corrupt length, offset or compressed chunk causes in the
#: standard library (a length of 2^60 bytes is a MemoryError or an OverflowError).
BAG_ERRORS: Tuple[Type[BaseException], ...] = (
    AnyReaderError, Rosbag1ReaderError, Rosbag2ReaderError, SerdeError, TypesysError,
    OSError, ValueError, KeyError, IndexError, struct.error, OverflowError, MemoryError,
    EOFError, AssertionError, RecursionError, zlib.error, sqlite3.Error,
    RuntimeError,  # lz4's error on a damaged compressed chunk
    *_optional_errors(('apsw', 'Error'), ('compression.zstd', 'ZstdError'),
                      ('backports.zstd', 'ZstdError')))


def guarded_messages(reader: AnyReader, path: Union[str, Path],
                     connections: Sequence[Connection]) -> Iterator[Tuple[Connection, int, Any]]:
    """
    Yield ``reader.messages(connections=...)``; a damaged bag ends in one BagError.

    :raises BagError: naming the bag, when it turns out truncated or corrupt while reading.
    """
    try:
        yield from reader.messages(connections=connections)
    except BAG_ERRORS as error:
        raise BagError(f'{path}: cannot read bag: {one_line(error)}') from None


def _kinds(topics: FlightTopics) -> Dict[int, str]:
    """Return the kind (velocity, battery, pose, wind) of each chosen connection id."""
    kinds = {topics.velocity.id: 'velocity', topics.battery.id: 'battery'}
    if topics.pose is not None:
        kinds[topics.pose.id] = 'pose'
    if topics.wind is not None:
        kinds[topics.wind.id] = 'wind'
    for kind in ('global_position', 'static_pressure', 'temperature', 'imu'):
        connection = getattr(topics, kind)
        if connection is not None:
            kinds[connection.id] = kind
    return kinds


def _decoders(reader: AnyReader, topics: FlightTopics
              ) -> Dict[int, Tuple[str, Callable, Callable]]:
    """
    Return ``(kind, decode, generic)`` for each chosen connection id.

    ``decode(raw, received_s)`` is the field decoder above for rosbag2, which raises
    ``OtherEncoding`` on anything but little-endian CDR; ``generic`` goes through rosbags'
    deserialiser, and is ``decode`` itself for ROS 1 bags.
    """
    msgtypes = {c.id: c.msgtype for c in topics.connections()}
    table = {}
    for cid, kind in _kinds(topics).items():
        def generic(raw: bytes, received_s: float, kind: str = kind,
                    msgtype: str = msgtypes[cid]) -> Any:
            return SAMPLE_OF[kind](reader.deserialize(raw, msgtype), received_s)
        table[cid] = (kind, DECODERS[kind] if reader.is2 else generic, generic)
    return table


def _add_stats(stats: Optional[ReadStats], counts: Dict[str, int], undecodable: int) -> None:
    if stats is not None:
        for kind, count in counts.items():
            if count:
                stats.messages[kind] = stats.messages.get(kind, 0) + count
        stats.undecodable += undecodable


def iter_records(reader: AnyReader, topics: FlightTopics, path: Union[str, Path], *,
                 stats: Optional[ReadStats] = None
                 ) -> Iterator[Tuple[str, Optional[Sample], Connection, int, bytes]]:
    """
    Yield ``(kind, sample, connection, log time ns, raw)`` in log order.

    kind is velocity, battery, pose or wind; ``received_s`` of each sample is the log
    time. A message that cannot be decoded comes with sample None and is counted in
    ``stats.undecodable``.

    :raises BagError: when the bag turns out truncated or corrupt while reading.
    """
    decoders = _decoders(reader, topics)
    counts: Dict[str, int] = dict.fromkeys((entry[0] for entry in decoders.values()), 0)
    undecodable = 0
    try:
        for connection, timestamp, raw in reader.messages(connections=topics.connections()):
            kind, decode, generic = decoders[connection.id]
            received = timestamp * 1e-9
            try:
                try:
                    sample = decode(raw, received)
                except OtherEncoding:
                    sample = generic(raw, received)
                counts[kind] += 1
            except DECODE_ERRORS:
                sample = None
                undecodable += 1
            yield kind, sample, connection, timestamp, raw
    except BAG_ERRORS as error:
        raise BagError(f'{path}: cannot read bag: {one_line(error)}') from None
    finally:
        _add_stats(stats, counts, undecodable)


def feed_samples(reader: AnyReader, topics: FlightTopics, path: Union[str, Path],
                 handlers: Mapping[str, Callable[[Any], Any]], *,
                 stats: Optional[ReadStats] = None,
                 raw: Optional[Tuple[int, Callable[[Tuple[Any, int]], Any]]] = None,
                 progress: Optional[Callable[[int], Any]] = None) -> None:
    """
    Decode the chosen topics in log order and pass each sample to ``handlers[kind]``.

    The same decoding as :func:`iter_records`, without a generator in between: the hot
    loop of a plain replay. Kinds without a handler are decoded and counted only.
    Undecodable messages are counted in ``stats.undecodable`` and skipped. An exception
    of a handler propagates unchanged.

    :param reader: an open bag.
    :param topics: the chosen connections.
    :param path: the bag, for error messages.
    :param handlers: callables by kind (velocity, battery, pose, wind).
    :param stats: counts of what was read.
    :param raw: ``(connection id, take)``: that connection's messages go to ``take`` as
        ``(raw CDR, log time ns)``, neither decoded nor counted here.
    :param progress: called with the count of messages read since its last call, every
        :data:`PROGRESS_EVERY` messages and at the end (a progress bar's ``update``).
    :raises BagError: when the bag turns out truncated or corrupt while reading.
    """
    raw_id, take = raw if raw is not None else (None, None)
    table = {cid: (kind, decode, generic, handlers.get(kind))
             for cid, (kind, decode, generic) in _decoders(reader, topics).items()}
    counts: Dict[str, int] = dict.fromkeys((entry[0] for entry in table.values()), 0)
    undecodable = 0
    messages = reader.messages(connections=topics.connections())
    read, tick = 0, PROGRESS_EVERY if progress is not None else -1
    try:
        while True:
            # Only the reading is guarded: a handler's exception propagates unchanged.
            try:
                connection, timestamp, data = next(messages)
            except StopIteration:
                break
            except BAG_ERRORS as error:
                raise BagError(f'{path}: cannot read bag: {one_line(error)}') from None
            read += 1
            if read == tick:
                progress(PROGRESS_EVERY)  # type: ignore[misc]
                tick += PROGRESS_EVERY
            if connection.id == raw_id:
                take((data, timestamp))  # type: ignore[misc]
                continue
            kind, decode, generic, handler = table[connection.id]
            received = timestamp * 1e-9
            try:
                try:
                    sample = decode(data, received)
                except OtherEncoding:
                    sample = generic(data, received)
            except DECODE_ERRORS:
                undecodable += 1
                continue
            counts[kind] += 1
            if handler is not None:
                handler(sample)
        if progress is not None:
            progress(read % PROGRESS_EVERY)
    finally:
        _add_stats(stats, counts, undecodable)


#: :func:`feed_samples` tells its progress every this many messages.
PROGRESS_EVERY = 4096


def feed_in_runs(reader: AnyReader, topics: FlightTopics, path: Union[str, Path],
                 handlers: Mapping[str, Callable[[Any], Any]], *, estimator: Any,
                 stats: Optional[ReadStats] = None,
                 progress: Optional[Callable[[int], Any]] = None) -> None:
    """
    Feed an estimator as :func:`feed_samples` does, its velocity messages in runs.

    The velocity messages are held back raw, with the samples between them, and each run
    is decoded at once (:func:`.decode.velocity_rows`) and computed at once
    (:class:`...core.velocity_run.RunFeeder`): the same floats as one message at a time,
    at a fraction of the cost. ``handlers`` are for the other kinds; the velocity
    messages go to ``estimator``. A ROS 1 bag goes one message at a time. ``progress``:
    as :func:`feed_samples`'s.

    :raises BagError: when the bag turns out truncated or corrupt while reading.
    """
    if not reader.is2:
        feed_samples(reader, topics, path, dict(handlers, velocity=estimator.add_velocity),
                     stats=stats, progress=progress)
        return
    velocity_id = topics.velocity.id
    _kind, decode, generic = _decoders(reader, topics)[velocity_id]
    read = ReadStats({'velocity': 0})

    def decode_one(data: Any, received: float) -> Any:
        try:
            try:
                return decode(data, received)
            except OtherEncoding:
                return generic(data, received)
        except DECODE_ERRORS:
            read.undecodable += 1
            return None

    def rows(items: List[Any]) -> Any:
        decoded, before = velocity_rows(items, decode_one)
        read.messages['velocity'] += len(decoded)
        return decoded, before

    feeder = RunFeeder(estimator, handlers, rows=rows)
    try:
        feed_samples(reader, topics, path, feeder.handlers, stats=stats,
                     raw=(velocity_id, feeder.add_velocity), progress=progress)
        feeder.finish()
    finally:
        _add_stats(stats, read.messages, read.undecodable)


def iter_samples(reader: AnyReader, topics: FlightTopics, path: Union[str, Path], *,
                 stats: Optional[ReadStats] = None) -> Iterator[Tuple[str, Sample]]:
    """Yield ``(kind, sample)`` in log order, skipping undecodable messages."""
    for kind, sample, _connection, _log_ns, _raw in iter_records(reader, topics, path,
                                                                 stats=stats):
        if sample is not None:
            yield kind, sample
