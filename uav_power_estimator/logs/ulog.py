"""
PX4 ULog (.ulg) files through pyulog: velocity, battery, position and the air/ground state.

Only the topics used are parsed (pyulog's name filter), so reading costs a fraction of a
full parse. The fields are converted by :mod:`..px4_samples`, the conversion the live
px4 profile uses.

- velocity: ``vehicle_local_position`` (``vx``, ``vy``, ``vz``, NED, with ``v_xy_valid``
  and ``v_z_valid``); without it, the GPS velocity of ``vehicle_gps_position`` (or
  ``sensor_gps``);
- battery: ``battery_status`` (instance 0);
- pose: ``vehicle_local_position`` (``x``, ``y``, ``z``);
- global position: ``vehicle_global_position``, else the GPS fix;
- in the air: ``vehicle_land_detected.landed`` and ``vehicle_status.arming_state``.
"""

import contextlib
import io
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from .flight_log import combine_states, FlightLog, LogError, one_line
from .. import px4_samples as px4

#: The topics read, in pyulog's filter.
TOPICS = ('vehicle_local_position', 'battery_status', 'vehicle_gps_position', 'sensor_gps',
          'vehicle_global_position', 'vehicle_land_detected', 'vehicle_status')
#: vehicle_status.arming_state of an armed vehicle (PX4 before and after v1.14 alike).
ARMING_STATE_ARMED = 2


def _topic(ulog: Any, name: str) -> Optional[Dict[str, np.ndarray]]:
    """Return the columns of instance 0 of a topic (the one with most rows), or None."""
    found = [d for d in ulog.data_list if d.name == name]
    if not found:
        return None
    found.sort(key=lambda d: (d.multi_id, -len(d.data['timestamp'])))
    data: Dict[str, np.ndarray] = found[0].data
    return data if len(data['timestamp']) else None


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
    from pyulog import ULog  # only the commands that read ULogs import pyulog
    try:
        # pyulog prints its complaints about damaged files; they become our one line.
        with contextlib.redirect_stdout(io.StringIO()), \
                contextlib.redirect_stderr(io.StringIO()):
            ulog = ULog(str(path), message_name_filter_list=list(TOPICS),
                        disable_str_exceptions=True)
    except Exception as error:  # noqa: B902  (pyulog raises anything on a damaged file)
        raise LogError(f'{path}: not a readable ULog: {one_line(error)}') from None
    log = FlightLog(Path(path), 'ulog')
    local = _topic(ulog, 'vehicle_local_position')
    if local is not None:
        stamps = local['timestamp'].tolist()
        log.velocity = [px4.local_velocity_sample(*row) for row in zip(
            stamps, _column(local, 'vx'), _column(local, 'vy'), _column(local, 'vz'),
            _column(local, 'v_xy_valid', 1), _column(local, 'v_z_valid', 1))]
        log.pose = [px4.local_pose_sample(*row) for row in zip(
            stamps, _column(local, 'x'), _column(local, 'y'), _column(local, 'z'),
            _column(local, 'xy_valid', 1), _column(local, 'z_valid', 1))]
        log.sources['velocity'] = log.sources['pose'] = 'vehicle_local_position'
    gps_name = 'vehicle_gps_position' if _topic(ulog, 'vehicle_gps_position') else 'sensor_gps'
    gps = _topic(ulog, gps_name)
    if gps is not None and not log.velocity:
        log.velocity = [px4.local_velocity_sample(*row) for row in zip(
            gps['timestamp'].tolist(), _column(gps, 'vel_n_m_s'), _column(gps, 'vel_e_m_s'),
            _column(gps, 'vel_d_m_s'), _column(gps, 'vel_ned_valid', 1),
            _column(gps, 'vel_ned_valid', 1))]
        log.sources['velocity'] = f'{gps_name} (GPS velocity)'
    _read_global(ulog, gps, gps_name, log)
    battery = _topic(ulog, 'battery_status')
    if battery is not None:
        log.battery = [px4.battery_sample(*row[:7], connected=bool(row[7])) for row in zip(
            battery['timestamp'].tolist(), _column(battery, 'voltage_v'),
            _column(battery, 'current_a'), _column(battery, 'remaining'),
            _column(battery, 'discharged_mah'), _column(battery, 'capacity', 0),
            _column(battery, 'time_remaining_s'), _column(battery, 'connected', 1))]
        log.sources['battery'] = 'battery_status'
    log.airborne = _airborne(ulog)
    log.vehicle = _vehicle(ulog.msg_info_dict)
    log.finish()
    if not log.current_known():
        log.notes.append('battery_status.current_a is -1 (unknown) throughout: no measured '
                         'power')
    return log


def _read_global(ulog: Any, gps: Optional[Dict[str, np.ndarray]], gps_name: str,
                 log: FlightLog) -> None:
    fused = _topic(ulog, 'vehicle_global_position')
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


def _airborne(ulog: Any) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """Return the armed-and-not-landed steps, or None when the log has neither topic."""
    land = _topic(ulog, 'vehicle_land_detected')
    status = _topic(ulog, 'vehicle_status')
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
