"""
PX4 ULog (.ulg) files through pyulog: velocity, battery, position and the air/ground state.

pyulog parses the definitions (formats, info, the numpy layout of each topic); the data
section is then walked once, message headers only, and the messages of the topics used
are gathered and laid out with pyulog's own dtype, as pyulog lays them out. A log this
walk cannot follow (appended data, an unknown message type: corruption that pyulog
resynchronises over) is read by pyulog's full parser instead. The fields are converted
by :mod:`..px4_samples`, the conversion the live px4 profile uses.

- velocity: ``vehicle_local_position`` (``vx``, ``vy``, ``vz``, NED, with ``v_xy_valid``
  and ``v_z_valid``); without it, the GPS velocity of ``vehicle_gps_position`` (or
  ``sensor_gps``);
- battery: ``battery_status`` (instance 0);
- pose: ``vehicle_local_position`` (``x``, ``y``, ``z``);
- global position: ``vehicle_global_position``, else the GPS fix;
- wind: ``wind`` (``wind_estimate`` before v1.13);
- accelerometer: ``sensor_combined`` (``accelerometer_m_s2``, FRD, gravity included);
- in the air: ``vehicle_land_detected.landed`` and ``vehicle_status.arming_state``.
"""

import contextlib
import io
from pathlib import Path
import struct
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from .flight_log import combine_states, FlightLog, LogError
from .. import px4_samples as px4
from ...core.errors import one_line

#: The topics read, in pyulog's filter.
TOPICS = ('vehicle_local_position', 'battery_status', 'vehicle_gps_position', 'sensor_gps',
          'vehicle_global_position', 'vehicle_land_detected', 'vehicle_status', 'wind',
          'wind_estimate', 'sensor_combined')
#: The wind estimate's topic: ``wind`` from PX4 v1.13 on, ``wind_estimate`` before.
WIND_TOPICS = ('wind', 'wind_estimate')
#: vehicle_status.arming_state of an armed vehicle (PX4 before and after v1.14 alike).
ARMING_STATE_ARMED = 2


class _Fallback(Exception):
    """The fast walk cannot follow this log: let pyulog's full parser read it."""


#: Message types of the data section (ULog specification).
_DATA_TYPES = frozenset(b'ADLCROSIMPQ')
_HEAD = struct.Struct('<HB')
_MSG_ID = struct.Struct('<H')


Topics = Dict[str, Dict[str, np.ndarray]]


def _walk(path: Path, header: Any) -> Topics:
    """
    Return the columns of instance 0 of each topic of :data:`TOPICS` found in the log.

    :raises _Fallback: for what only pyulog's full parser follows.
    """
    ULog = type(header)
    if header.has_data_appended:
        raise _Fallback
    formats = header._message_formats  # noqa: SLF001  (pyulog's parsed definitions)
    with path.open('rb') as stream:
        data = stream.read()
    size = len(data)
    wanted: Dict[int, Any] = {}  # msg_id -> pyulog's _MessageAddLogged (its dtype)
    bodies: Dict[int, List[bytes]] = {}
    offset, unpack, msg_id_of = 16, _HEAD.unpack_from, _MSG_ID.unpack_from
    data_type, add_type = ord('D'), ord('A')
    while offset + 3 <= size:
        length, kind = unpack(data, offset)
        start, offset = offset + 3, offset + 3 + length
        if offset > size:
            break  # the last message is cut: the log ends there
        if kind == data_type:
            (msg_id,) = msg_id_of(data, start)
            parts = bodies.get(msg_id)
            if parts is not None:
                parts.append(data[start + 2:offset])
        elif kind == add_type:
            name_end = data.find(b'\0', start + 3, offset)
            name = data[start + 3:offset if name_end < 0 else name_end].decode(
                'latin-1')
            if name in TOPICS and data[start] == 0:  # instance 0
                try:
                    added = ULog._MessageAddLogged(data[start:offset], None, formats)
                except (KeyError, ValueError, struct.error):
                    raise _Fallback from None
                wanted[added.msg_id] = added
                bodies[added.msg_id] = []
        elif kind not in _DATA_TYPES and kind not in b'BF':
            raise _Fallback  # corruption: pyulog resynchronises
    topics: Topics = {}
    for msg_id, added in wanted.items():
        itemsize = added.dtype.itemsize
        parts = bodies[msg_id]
        if not parts:
            continue
        if any(len(part) < itemsize or len(part) > added.max_data_size for part in parts):
            raise _Fallback  # corrupt sizes: pyulog skips them one by one
        joined = b''.join(part[:itemsize] for part in parts)
        array = np.frombuffer(joined, dtype=added.dtype)
        topics[added.message_name] = {name: array[name] for name in array.dtype.names or ()}
    return topics


def _parse_all(path: Path) -> Any:
    from pyulog import ULog  # only the commands that read ULogs import pyulog
    return ULog(str(path), message_name_filter_list=list(TOPICS),
                disable_str_exceptions=True)


def _read_topics(path: Path) -> Tuple[Topics, Dict[str, Any]]:
    """Return the columns of each topic used (instance 0) and the log's info."""
    from pyulog import ULog
    header = ULog(str(path), parse_header_only=True)
    try:
        return _walk(path, header), dict(header.msg_info_dict)
    except _Fallback:
        ulog = _parse_all(path)
    topics: Topics = {}
    for data in sorted(ulog.data_list, key=lambda d: d.multi_id, reverse=True):
        if len(data.data['timestamp']):
            topics[data.name] = data.data
    return topics, dict(ulog.msg_info_dict)


def _column(data: Dict[str, np.ndarray], name: str, default: float = np.nan) -> List[Any]:
    """Return a column as a list (a constant column where the log's version lacks it)."""
    if name in data:
        return data[name].tolist()  # type: ignore[no-any-return]
    return [default] * len(data['timestamp'])


def read_ulog(path: Path) -> FlightLog:
    """
    Read one ULog.

    :raises LogError: for a file pyulog cannot parse, or one without battery or velocity.
    """
    try:
        # pyulog prints its complaints about damaged files; they become our one line.
        with contextlib.redirect_stdout(io.StringIO()), \
                contextlib.redirect_stderr(io.StringIO()):
            topics, info = _read_topics(path)
    except Exception as error:  # noqa: B902  (pyulog raises anything on a damaged file)
        raise LogError(f'{path}: not a readable ULog: {one_line(error)}') from None
    log = FlightLog(Path(path), 'ulog')
    try:
        _fill(log, topics, info)
    except (KeyError, IndexError, TypeError, ValueError, OverflowError) as error:
        raise LogError(f'{path}: damaged ULog: {type(error).__name__} '
                       f'{one_line(error)}') from None
    log.finish()
    if not log.current_known():
        log.notes.append('battery_status.current_a is -1 (unknown) throughout: no measured '
                         'power')
    return log


def _fill(log: FlightLog, topics: Topics, info: Dict[str, Any]) -> None:
    """Convert the topics' columns into the log's samples."""
    local = topics.get('vehicle_local_position')
    if local is not None:
        stamps = local['timestamp'].tolist()
        seconds = (local['timestamp'] * 1e-6).tolist()  # arrival time: the log's clock
        log.velocity = list(map(px4.local_velocity_sample, stamps, _column(local, 'vx'),
                                _column(local, 'vy'), _column(local, 'vz'),
                                _column(local, 'v_xy_valid', 1),
                                _column(local, 'v_z_valid', 1), seconds))
        log.pose = list(map(px4.local_pose_sample, stamps, _column(local, 'x'),
                            _column(local, 'y'), _column(local, 'z'),
                            _column(local, 'xy_valid', 1), _column(local, 'z_valid', 1),
                            seconds))
        log.sources['velocity'] = log.sources['pose'] = 'vehicle_local_position'
    gps_name = 'vehicle_gps_position' if topics.get('vehicle_gps_position') else 'sensor_gps'
    gps = topics.get(gps_name)
    if gps is not None and not log.velocity:
        log.velocity = list(map(
            px4.local_velocity_sample, gps['timestamp'].tolist(), _column(gps, 'vel_n_m_s'),
            _column(gps, 'vel_e_m_s'), _column(gps, 'vel_d_m_s'),
            _column(gps, 'vel_ned_valid', 1), _column(gps, 'vel_ned_valid', 1),
            (gps['timestamp'] * 1e-6).tolist()))
        log.sources['velocity'] = f'{gps_name} (GPS velocity)'
    _read_global(topics, gps, gps_name, log)
    battery = topics.get('battery_status')
    if battery is not None:
        log.battery = list(map(
            px4.battery_sample, battery['timestamp'].tolist(), _column(battery, 'voltage_v'),
            _column(battery, 'current_a'), _column(battery, 'remaining'),
            _column(battery, 'discharged_mah'), _column(battery, 'capacity', 0),
            _column(battery, 'time_remaining_s'), _column(battery, 'connected', 1),
            (battery['timestamp'] * 1e-6).tolist()))
        log.sources['battery'] = 'battery_status'
    _read_wind(topics, log)
    _read_imu(topics, log)
    log.airborne = _airborne(topics)
    log.vehicle = _vehicle(info)


def _read_wind(topics: Topics, log: FlightLog) -> None:
    """Read the wind estimate (NED ``windspeed_north``, ``windspeed_east``) as ENU."""
    name = next((n for n in WIND_TOPICS if topics.get(n)), None)
    if name is None:
        return
    wind = topics[name]
    if 'windspeed_north' not in wind or 'windspeed_east' not in wind:
        return
    log.wind = list(map(px4.wind_sample, wind['timestamp'].tolist(),
                        _column(wind, 'windspeed_north'), _column(wind, 'windspeed_east'),
                        (wind['timestamp'] * 1e-6).tolist()))
    log.sources['wind'] = name


def _read_imu(topics: Topics, log: FlightLog) -> None:
    """Read the accelerometer (``sensor_combined``, FRD, gravity included, m/s^2)."""
    combined = topics.get('sensor_combined')
    names = [f'accelerometer_m_s2[{i}]' for i in range(3)]
    if combined is None or any(name not in combined for name in names):
        return
    log.imu = list(map(px4.imu_sample, combined['timestamp'].tolist(),
                       *(combined[name].tolist() for name in names),
                       (combined['timestamp'] * 1e-6).tolist()))
    log.sources['imu'] = 'sensor_combined'


def _read_global(topics: Topics, gps: Optional[Dict[str, np.ndarray]], gps_name: str,
                 log: FlightLog) -> None:
    fused = topics.get('vehicle_global_position')
    if fused is not None:
        log.global_position = [px4.global_sample(*row) for row in zip(
            fused['timestamp'].tolist(), _column(fused, 'lat'), _column(fused, 'lon'),
            _column(fused, 'alt'))]
        log.sources['global_position'] = 'vehicle_global_position'
    elif gps is not None:
        if 'latitude_deg' in gps:
            lat, lon = _column(gps, 'latitude_deg'), _column(gps, 'longitude_deg')
            alt = _column(gps, 'altitude_msl_m')
        else:  # before PX4 v1.14: degrees x 1e7 and millimetres
            lat = (gps['lat'] * 1e-7).tolist() if 'lat' in gps else _column(gps, 'lat')
            lon = (gps['lon'] * 1e-7).tolist() if 'lon' in gps else _column(gps, 'lon')
            alt = (gps['alt'] * 1e-3).tolist() if 'alt' in gps else _column(gps, 'alt')
        fix = _column(gps, 'fix_type', 3)
        log.global_position = [px4.global_sample(t, la, lo, al) for t, la, lo, al, f in zip(
            gps['timestamp'].tolist(), lat, lon, alt, fix) if f >= 3]
        log.sources['global_position'] = gps_name


def _airborne(topics: Topics) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """Return the armed-and-not-landed steps, or None when the log has neither topic."""
    land = topics.get('vehicle_land_detected')
    status = topics.get('vehicle_status')
    if land is None and status is None:
        return None
    flying = (px4.seconds_array(land['timestamp']), ~land['landed'].astype(bool)) \
        if land is not None and 'landed' in land else ((), ())
    armed = (px4.seconds_array(status['timestamp']),
             status['arming_state'] == ARMING_STATE_ARMED) \
        if status is not None and 'arming_state' in status else ((), ())
    if not len(flying[0]) and not len(armed[0]):
        return None
    return combine_states(flying, armed)


def _vehicle(info: Dict[str, Any]) -> str:
    """Return ``PX4 v1.9.0`` from the log's ``ver_sw_release`` (0xAABBCCTT), or ``PX4``."""
    release = info.get('ver_sw_release')
    if isinstance(release, int) and release > 0:
        return f'PX4 v{release >> 24}.{(release >> 16) & 0xff}.{(release >> 8) & 0xff}'
    return 'PX4'
