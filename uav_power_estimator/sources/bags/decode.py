"""
The few fields used, straight from little-endian CDR; the generic deserializer else.

The velocity, battery, pose, wind and IMU messages are decoded from their serialized bytes
for the fields the estimator reads (the hot path of a replay). ROS 1 and big-endian data
raise :class:`OtherEncoding` and go to rosbags' deserializer.
"""

from collections import Counter
import struct
from typing import Any, Callable, List, Optional, Tuple

import numpy as np


from ...core.samples import BatterySample, ImuSample, PoseSample, VelocitySample, WindSample


#: Encapsulation (0x0001, little-endian CDR, reads 256 here), options, stamp, frame_id length.
_HEAD = struct.Struct('<H2xiII')


_LITTLE_ENDIAN_CDR = 0x0100


#: Builds a NamedTuple from a tuple without its Python-level __new__ (the hot path).
_new_tuple = tuple.__new__


_VEC3 = struct.Struct('<3d')


_BATTERY = struct.Struct('<7f')


_UINT32 = struct.Struct('<I')


_SHORT = 'message shorter than its type'


class OtherEncoding(Exception):
    """The message is not little-endian CDR (encapsulation 0x0001): decode it generically."""


def _header(raw: memoryview) -> Tuple[float, int]:
    """Return (stamp in s, payload offset after the header) of little-endian CDR."""
    encapsulation, sec, nanosec, length = _HEAD.unpack_from(raw)
    if encapsulation != _LITTLE_ENDIAN_CDR:
        raise OtherEncoding
    return sec + nanosec * 1e-9, 16 + length


def _aligned(offset: int, size: int) -> int:
    return offset + (-(offset - 4)) % size


def decode_velocity(raw: memoryview, received_s: float) -> VelocitySample:
    """Decode a TwistStamped's stamp and linear velocity from little-endian CDR."""
    # The hot path of replay and fit: one unpack for the encapsulation, the stamp and the
    # frame_id length.
    encapsulation, sec, nanosec, length = _HEAD.unpack_from(raw)
    if encapsulation != _LITTLE_ENDIAN_CDR:
        raise OtherEncoding
    offset = 16 + length
    start = offset + (4 - offset) % 8
    if len(raw) < start + 48:  # linear and angular: a shorter message is damaged
        raise struct.error(_SHORT)
    x, y, z = _VEC3.unpack_from(raw, start)
    return _new_tuple(VelocitySample, (sec + nanosec * 1e-9, x, y, z, received_s))


def decode_battery(raw: memoryview, received_s: float) -> BatterySample:
    """Decode a BatteryState's stamp and seven float fields from little-endian CDR."""
    stamp, offset = _header(raw)
    start = _aligned(offset, 4)
    voltage, _temperature, current, charge, capacity, design, percentage = \
        _BATTERY.unpack_from(raw, start)
    if len(raw) < _battery_end(raw, start + 28):
        raise struct.error(_SHORT)
    return BatterySample(stamp, voltage, current, charge, capacity, design, percentage,
                         received_s)


def _battery_end(raw: memoryview, offset: int) -> int:
    """
    Return where a BatteryState ends, from the offset after its seven floats.

    Four single bytes (status, health, technology, present), two float32 sequences and two
    strings follow, each with a uint32 length: so a truncated message is caught here, as
    rosbags' deserialiser would catch it.
    """
    offset += 4
    for item in (4, 4, 1, 1):  # cell_voltage, cell_temperature, location, serial_number
        (count,) = _UINT32.unpack_from(raw, _aligned(offset, 4))
        offset = _aligned(offset, 4) + 4 + item * count
    return offset


def decode_pose(raw: memoryview, received_s: float) -> PoseSample:
    """Decode a PoseStamped's stamp and position from little-endian CDR."""
    stamp, offset = _header(raw)
    start = _aligned(offset, 8)
    if len(raw) < start + 56:  # position and orientation
        raise struct.error(_SHORT)
    x, y, z = _VEC3.unpack_from(raw, start)
    return PoseSample(stamp, x, y, z, received_s)


def decode_wind(raw: memoryview, received_s: float) -> WindSample:
    """Decode a Vector3Stamped wind estimate from little-endian CDR."""
    stamp, offset = _header(raw)
    start = _aligned(offset, 8)
    if len(raw) < start + 24:
        raise struct.error(_SHORT)
    x, y, z = _VEC3.unpack_from(raw, start)
    return WindSample(stamp, x, y, z, received_s)


#: An Imu's orientation, angular velocity and their covariances before its acceleration.
_IMU_SKIP = (4 + 9 + 3 + 9) * 8


def decode_imu(raw: memoryview, received_s: float) -> ImuSample:
    """Decode a sensor_msgs/Imu's stamp and linear acceleration from little-endian CDR."""
    stamp, offset = _header(raw)
    start = _aligned(offset, 8) + _IMU_SKIP
    if len(raw) < start + 24 + 72:  # the acceleration and its covariance
        raise struct.error(_SHORT)
    x, y, z = _VEC3.unpack_from(raw, start)
    return ImuSample(stamp, x, y, z, received_s)


def velocity_rows(items: List[Tuple[Any, int]],
                  decode_one: Callable[[Any, float], Optional[VelocitySample]]
                  ) -> Tuple[np.ndarray, List[int]]:
    """
    Decode raw TwistStamped messages at once into the rows of a velocity run.

    :param items: ``(raw CDR, log time ns)`` of each message, in log order.
    :param decode_one: decodes one message (:func:`decode_velocity`, or the generic
        deserializer for another encoding); None for one that cannot be decoded.
    :returns: the table (a row of :class:`.samples.VelocitySample`'s fields per decoded
        message) and, for each message, the rows before it. The messages of the common
        layout (the most frequent length, little-endian CDR, one frame_id length) are
        decoded with numpy, with the same floats as :func:`decode_velocity`; the others
        one by one by ``decode_one``, and those that fail are left out.
    """
    raws = [raw for raw, _ in items]
    lengths = [len(raw) for raw in raws]
    size = Counter(lengths).most_common(1)[0][0]
    common = np.flatnonzero(np.asarray(lengths) == size)
    block = np.frombuffer(b''.join([raws[i] for i in common.tolist()]),
                          dtype=np.uint8).reshape(-1, size)
    fast = np.zeros(len(items), dtype=bool)
    if size >= 16:
        frame = block[:, 12:16].copy().view('<u4')[:, 0]
        start = 16 + int(frame[0]) if len(frame) else 0
        start += (4 - start) % 8
        good = ((block[:, 0:2].copy().view('<u2')[:, 0] == _LITTLE_ENDIAN_CDR)
                & (frame == frame[0]))
        if size >= start + 48:
            fast[common[good]] = True
    table = np.empty((len(items), 5), dtype=np.float64)
    rows = block[fast[common]]
    if len(rows):
        seconds = rows[:, 4:8].copy().view('<i4')[:, 0].astype(np.float64)
        nanoseconds = rows[:, 8:12].copy().view('<u4')[:, 0].astype(np.float64)
        table[fast, 0] = seconds + nanoseconds * 1e-9
        table[fast, 1:4] = rows[:, start:start + 24].copy().view('<f8')
    received = np.array([log_ns for _, log_ns in items], dtype=np.int64)
    table[:, 4] = received.astype(np.float64) * 1e-9
    kept = fast.copy()
    for i in np.flatnonzero(~fast).tolist():
        sample = decode_one(raws[i], float(table[i, 4]))
        if sample is not None:
            table[i] = sample
            kept[i] = True
    before = np.concatenate(([0], np.cumsum(kept))).tolist()
    return table[kept], before


#: A pose's stamp and frame_id length in a sequence (after the sequence's alignment).
_POSE_HEAD = struct.Struct('<iII')


class PathTooLong(ValueError):
    """A nav_msgs/Path with more poses than the node follows."""


def decode_path_points(raw: bytes, *, max_points: int) -> List[Tuple[float, float, float]]:
    """
    Return the positions of a nav_msgs/Path from little-endian CDR, counted first.

    The node takes ``mission/path`` raw: rclpy's own conversion of a 100,000-pose path
    takes seconds, before any callback could refuse it. Here the pose count is read
    first, so a path longer than ``max_points`` costs nothing.

    :raises PathTooLong: more than ``max_points`` poses (the count in its message).
    :raises OtherEncoding: not little-endian CDR.
    :raises struct.error: a message shorter than its type.
    """
    view = memoryview(raw)
    encapsulation, _sec, _nanosec, length = _HEAD.unpack_from(view)
    if encapsulation != _LITTLE_ENDIAN_CDR:
        raise OtherEncoding
    offset = _aligned(16 + length, 4)
    (count,) = _UINT32.unpack_from(view, offset)
    if count > max_points:
        raise PathTooLong(f'{count} poses, more than {max_points}')
    offset += 4
    points = []
    for _ in range(count):
        offset = _aligned(offset, 4)
        _sec, _nanosec, length = _POSE_HEAD.unpack_from(view, offset)
        offset = _aligned(offset + 12 + length, 8)
        points.append(_VEC3.unpack_from(view, offset))
        offset += 56  # position and orientation
    if len(view) < offset:
        raise struct.error(_SHORT)
    return points


def decode_generically(raw: memoryview, received_s: float) -> Any:
    """Send a message to the generic path (a type without a field decoder: NavSatFix)."""
    raise OtherEncoding


DECODERS = {'velocity': decode_velocity, 'battery': decode_battery, 'pose': decode_pose,
            'wind': decode_wind, 'imu': decode_imu, 'global_position': decode_generically,
            'static_pressure': decode_generically, 'temperature': decode_generically}
