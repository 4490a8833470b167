"""
Write rosbag2 bags (sqlite3 or mcap) with rosbags, atomically.

The bag is written into a temporary folder beside the target and renamed when complete,
so a failed run leaves nothing half-written, and an existing target is never touched.
"""

import contextlib
import math
from pathlib import Path
import shutil
import struct
from typing import Any, Dict, Iterator, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from rosbags.interfaces import Connection
from rosbags.rosbag2 import StoragePlugin, Writer

from .reader import BagError, jazzy_typestore
from ...core.atomic import publish_folder, scratch_name
from ...core.errors import one_line

STORAGES = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}
#: A ROS time's seconds are a signed 32-bit integer (builtin_interfaces/Time).
TIME_SECONDS_RANGE = (-2 ** 31, 2 ** 31 - 1)
#: A bag's log time is a signed 64-bit count of nanoseconds, not before the epoch.
LOG_TIME_NS_RANGE = (0, 2 ** 63 - 1)


def _type(msgtype: str) -> Any:
    """Return the Jazzy message class of a type name."""
    return jazzy_typestore().types[msgtype]


def _time(stamp_s: float) -> object:
    low, high = TIME_SECONDS_RANGE
    if not (math.isfinite(stamp_s) and low <= stamp_s < high + 1):
        raise BagError(f'a header stamp of {stamp_s!r} s does not fit a ROS time (32-bit '
                       'seconds)')
    sec = math.floor(stamp_s)
    nanosec = int(round((stamp_s - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return _type('builtin_interfaces/msg/Time')(sec=int(sec), nanosec=nanosec)


def header(stamp_s: float, frame_id: str = '') -> object:
    """Return a std_msgs/Header."""
    return _type('std_msgs/msg/Header')(stamp=_time(stamp_s), frame_id=frame_id)


def _vector(x: float, y: float, z: float) -> object:
    return _type('geometry_msgs/msg/Vector3')(x=float(x), y=float(y), z=float(z))


def twist_stamped(stamp_s: float, x: float, y: float, z: float, *,
                  frame_id: str = 'map') -> object:
    """Return a geometry_msgs/TwistStamped with linear velocity (x, y, z)."""
    return _type('geometry_msgs/msg/TwistStamped')(
        header=header(stamp_s, frame_id),
        twist=_type('geometry_msgs/msg/Twist')(linear=_vector(x, y, z),
                                               angular=_vector(0.0, 0.0, 0.0)))


def vector3_stamped(stamp_s: float, x: float, y: float, z: float, *,
                    frame_id: str = 'map') -> object:
    """Return a geometry_msgs/Vector3Stamped."""
    return _type('geometry_msgs/msg/Vector3Stamped')(header=header(stamp_s, frame_id),
                                                     vector=_vector(x, y, z))


def imu(stamp_s: float, acceleration: Tuple[float, float, float], *,
        orientation: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
        angular_velocity: Tuple[float, float, float] = (0.0, 0.0, 0.0),
        frame_id: str = 'base_link') -> object:
    """
    Return a sensor_msgs/Imu: the linear acceleration (gravity included, REP 145).

    Its covariances are unknown (all zero), the orientation an (x, y, z, w) quaternion.
    """
    qx, qy, qz, qw = orientation
    unknown = np.zeros(9, dtype=np.float64)
    return _type('sensor_msgs/msg/Imu')(
        header=header(stamp_s, frame_id),
        orientation=_type('geometry_msgs/msg/Quaternion')(x=float(qx), y=float(qy),
                                                          z=float(qz), w=float(qw)),
        orientation_covariance=unknown, angular_velocity=_vector(*angular_velocity),
        angular_velocity_covariance=unknown, linear_acceleration=_vector(*acceleration),
        linear_acceleration_covariance=unknown)


def pose_stamped(stamp_s: float, x: float, y: float, z: float, *,
                 orientation: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
                 frame_id: str = 'map') -> object:
    """Return a geometry_msgs/PoseStamped at (x, y, z) with an (x, y, z, w) quaternion."""
    qx, qy, qz, qw = orientation
    return _type('geometry_msgs/msg/PoseStamped')(
        header=header(stamp_s, frame_id),
        pose=_type('geometry_msgs/msg/Pose')(
            position=_type('geometry_msgs/msg/Point')(x=float(x), y=float(y), z=float(z)),
            orientation=_type('geometry_msgs/msg/Quaternion')(x=float(qx), y=float(qy),
                                                              z=float(qz), w=float(qw))))


def battery_state(stamp_s: float, voltage: float, current: float, *,
                  charge: float = math.nan, capacity: float = math.nan,
                  design_capacity: float = math.nan, percentage: float = math.nan,
                  frame_id: str = '') -> object:
    """Return a sensor_msgs/BatteryState; unmeasured fields default to NaN."""
    cls = _type('sensor_msgs/msg/BatteryState')
    return cls(header=header(stamp_s, frame_id), voltage=float(voltage),
               temperature=math.nan, current=float(current), charge=float(charge),
               capacity=float(capacity), design_capacity=float(design_capacity),
               percentage=float(percentage),
               power_supply_status=cls.POWER_SUPPLY_STATUS_DISCHARGING,
               power_supply_health=cls.POWER_SUPPLY_HEALTH_UNKNOWN,
               power_supply_technology=cls.POWER_SUPPLY_TECHNOLOGY_LIPO, present=True,
               cell_voltage=np.zeros(0, dtype=np.float32),
               cell_temperature=np.zeros(0, dtype=np.float32), location='', serial_number='')


def nav_sat_fix(stamp_s: float, latitude_deg: float, longitude_deg: float,
                altitude_m: float, *, frame_id: str = 'gps') -> object:
    """Return a sensor_msgs/NavSatFix with a GPS fix and an unknown covariance."""
    status = _type('sensor_msgs/msg/NavSatStatus')
    return _type('sensor_msgs/msg/NavSatFix')(
        header=header(stamp_s, frame_id),
        status=status(status=status.STATUS_FIX, service=status.SERVICE_GPS),
        latitude=float(latitude_deg), longitude=float(longitude_deg),
        altitude=float(altitude_m), position_covariance=np.zeros(9, dtype=np.float64),
        position_covariance_type=0)


def fluid_pressure(stamp_s: float, pressure_pa: float, *, frame_id: str = 'baro') -> object:
    """Return a sensor_msgs/FluidPressure (Pa) with an unknown variance."""
    return _type('sensor_msgs/msg/FluidPressure')(
        header=header(stamp_s, frame_id), fluid_pressure=float(pressure_pa), variance=0.0)


def temperature(stamp_s: float, temperature_c: float, *, frame_id: str = 'baro') -> object:
    """Return a sensor_msgs/Temperature (degC) with an unknown variance."""
    return _type('sensor_msgs/msg/Temperature')(
        header=header(stamp_s, frame_id), temperature=float(temperature_c), variance=0.0)


def path_message(stamp_s: float, points: Sequence[Tuple[float, float, float]], *,
                 frame_id: str = 'map') -> object:
    """Return a nav_msgs/Path through ``points`` (x, y, z), one PoseStamped each."""
    return _type('nav_msgs/msg/Path')(header=header(stamp_s, frame_id),
                                      poses=[pose_stamped(stamp_s, *p, frame_id=frame_id)
                                             for p in points])


def float64(value: float) -> object:
    """Return a std_msgs/Float64."""
    return _type('std_msgs/msg/Float64')(data=float(value))


def diagnostic_array(stamp_s: float, *, level: int, name: str, message: str,
                     hardware_id: str, values: Mapping[str, str]) -> object:
    """Return a diagnostic_msgs/DiagnosticArray with one status."""
    key_value = _type('diagnostic_msgs/msg/KeyValue')
    status = _type('diagnostic_msgs/msg/DiagnosticStatus')(
        level=level, name=name, message=message, hardware_id=hardware_id,
        values=[key_value(key=k, value=v) for k, v in values.items()])
    return _type('diagnostic_msgs/msg/DiagnosticArray')(header=header(stamp_s), status=[status])


class BagWriter:
    """A rosbag2 writer whose output appears only when it closes without error."""

    def __init__(self, writer: Writer, target: Union[str, Path] = '') -> None:
        """
        Wrap an open rosbags writer (see :func:`open_bag_writer`).

        :param target: the bag being written, for messages.
        """
        self._writer = writer
        self._target = str(target)
        self._connections: Dict[Tuple[str, str], Connection] = {}

    def connection(self, topic: str, msgtype: str, *, msgdef: Optional[str] = None,
                   rihs01: Optional[str] = None) -> Connection:
        """Return the connection of a topic, adding it on first use."""
        key = (topic, msgtype)
        if key not in self._connections:
            kwargs = {'typestore': jazzy_typestore()} if msgdef is None else {
                'msgdef': msgdef, 'rihs01': rihs01}
            self._connections[key] = self._writer.add_connection(topic, msgtype, **kwargs)
        return self._connections[key]

    def write(self, topic: str, msgtype: str, log_time_ns: int, message: object) -> None:
        """
        Serialize and write one message.

        :raises BagError: one line naming the bag, the topic and the time, for a message
            or a log time a bag cannot hold (a stamp beyond 32-bit seconds, say).
        """
        self._check_log_time(topic, log_time_ns)
        try:
            data = jazzy_typestore().serialize_cdr(message, msgtype)
        except (struct.error, OverflowError, ValueError) as error:
            raise BagError(f'{self._target}: {topic} at log time {log_time_ns} ns: cannot '
                           f'be written to a bag: {one_line(error)}') from None
        self._write(self.connection(topic, msgtype), int(log_time_ns), data)

    def _write(self, connection: Connection, log_time_ns: int,
               data: Union[bytes, memoryview]) -> None:
        try:
            self._writer.write(connection, log_time_ns, data)
        except OSError as error:  # a full disk, a file-size limit
            raise BagError(_cannot_write(self._target, error)) from None

    def _check_log_time(self, topic: str, log_time_ns: int) -> None:
        low, high = LOG_TIME_NS_RANGE
        if not low <= log_time_ns <= high:
            raise BagError(f'{self._target}: {topic} at log time {log_time_ns} ns: beyond '
                           'the 64-bit nanoseconds of a bag')

    def write_raw(self, topic: str, msgtype: str, log_time_ns: int,
                  raw: Union[bytes, memoryview], *,
                  msgdef: Optional[str] = None, rihs01: Optional[str] = None) -> None:
        """Write one message already serialized as CDR (the log time checked as above)."""
        self._check_log_time(topic, log_time_ns)
        self._write(self.connection(topic, msgtype, msgdef=msgdef, rihs01=rihs01),
                    int(log_time_ns), raw)


def _cannot_write(target: Union[str, Path], error: OSError) -> str:
    return f'{target}: cannot write: {error.strerror or error}'


@contextlib.contextmanager
def open_bag_writer(path: Union[str, Path], *, storage: str = 'sqlite3',
                    custom_data: Optional[Mapping[str, str]] = None) -> Iterator[BagWriter]:
    """
    Write a new rosbag2 bag at ``path``, atomically.

    :param storage: ``sqlite3`` or ``mcap``.
    :param custom_data: strings for the bag's metadata (for example the payload).
    :raises BagError: when ``path`` exists, its folder is missing, or storage is unknown.
    """
    target = Path(path)
    if storage not in STORAGES:
        raise BagError(f'{target}: unknown storage {storage!r} (sqlite3 or mcap)')
    if target.exists() or target.is_symlink():
        raise BagError(f'{target}: already exists; the output bag must be new')
    if not target.parent.resolve().is_dir():
        raise BagError(f'{target}: folder {target.parent} does not exist')
    scratch = scratch_name(target.parent, f'.{target.name}.')
    temporary, made = scratch / target.name, True  # an interrupt from here on removes it
    try:
        try:
            scratch.mkdir(mode=0o700)
        except OSError as error:
            made = False  # nothing of this command's to remove
            raise BagError(_cannot_write(target, error)) from None
        writer = Writer(temporary, version=9, storage_plugin=STORAGES[storage])
        for key, value in (custom_data or {}).items():
            writer.set_custom_data(key, str(value))
        try:
            writer.open()
        except OSError as error:
            raise BagError(_cannot_write(target, error)) from None
        try:
            yield BagWriter(writer, target)
        finally:
            try:
                writer.close()  # the last of the data, and the metadata
            except OSError as error:
                raise BagError(_cannot_write(target, error)) from None
        # Renamed into place now, or with the other outputs of the command
        # (all_or_nothing), which then owns the scratch.
        publish_folder(temporary, target, cleanup=scratch)
    except BaseException:
        if made:
            shutil.rmtree(scratch, ignore_errors=True)
        raise


def write_messages(path: Union[str, Path], messages: Sequence[Tuple[str, str, int, object]],
                   *, storage: str = 'sqlite3',
                   custom_data: Optional[Mapping[str, str]] = None) -> None:
    """Write ``(topic, msgtype, log time ns, message)`` tuples to a new bag."""
    with open_bag_writer(path, storage=storage, custom_data=custom_data) as bag:
        for topic, msgtype, log_time_ns, message in messages:
            bag.write(topic, msgtype, log_time_ns, message)
