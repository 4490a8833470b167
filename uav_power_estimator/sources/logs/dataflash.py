"""
ArduPilot DataFlash logs (binary .bin and text .log) through pymavlink's DFReader.

DFReader parses the formats (FMT, FMTU), indexes the log and works out its clock. A
binary log with a time field is decoded straight from its index, the messages of each
type used at once (:mod:`.binary_columns`); a text log's lines of those types are split
straight from the index, which one scan makes for a clean log (:mod:`.text_index`).
Logs whose time comes from the GPS alone go through DFReader's ``recv_match`` loop.

- velocity: XKF1 (EKF3) or NKF1 (EKF2), core 0: ``VN``, ``VE``, ``VD``; else the GPS
  (``Spd``, ``GCrs``, ``VZ``, down positive);
- battery: BAT (instance 0), else CURR: ``Volt``, ``Curr`` (positive while
  discharging), ``CurrTot`` (mAh) against the ``BATT_CAPACITY`` parameter. Old logs
  (ArduCopter 3.2 and before) store CURR's volts and amps as integers in hundredths;
- pose: XKF1 or NKF1 ``PN``, ``PE``, ``PD``; else the height alone from CTUN (``Alt``,
  old logs ``BarAlt``) or BARO;
- global position: GPS with a 3-D fix;
- wind: XKF2 (EKF3) or NKF2 (EKF2), core 0: ``VWN``, ``VWE``, the air mass's velocity
  (the velocity through the air is the vehicle's less it: ``use_wind``);
- accelerometer: IMU, instance 0: ``AccX``, ``AccY``, ``AccZ`` (body frame, gravity
  included);
- in the air: the EV events armed (10), disarmed (11), land complete (18) and not
  landed (28).

Time: ``TimeUS`` (microseconds since boot) where the battery message has it, else
``TimeMS``; a log with neither (ArduCopter 3.1's CURR) takes DFReader's GPS-based time.
"""

import contextlib
import math
from pathlib import Path
import struct
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .binary_columns import columns as decoded_columns
from .flight_log import combine_states, FlightLog, LogError
from .quiet import Complaints, quiet
from .text_index import text_columns, text_index
from ...core.errors import one_line
from ...core.samples import (
    BatterySample, GeoSample, ImuSample, PoseSample, VelocitySample, WindSample)

NAN = math.nan
#: The message types read.
TYPES = ('BAT', 'CURR', 'XKF1', 'NKF1', 'XKF2', 'NKF2', 'GPS', 'CTUN', 'BARO', 'EV', 'MSG',
         'PARM', 'IMU')
#: EV ids: armed, disarmed, land complete, not landed.
EV_ARMED, EV_DISARMED, EV_LAND_COMPLETE, EV_NOT_LANDED = 10, 11, 18, 28
#: GPS Status of a 3-D fix.
GPS_FIX_3D = 3
#: Vehicles whose logs name them and whose flight the multi-rotor models do not describe.
NOT_MULTIROTOR = ('ArduPlane', 'Rover', 'ArduRover', 'ArduSub', 'AntennaTracker', 'Blimp')
_INSTANCE_COLUMNS = ('Inst', 'Instance', 'I', 'C')
#: GPS time zero (1980-01-06) in seconds since 1970, and the leap seconds since then.
GPS_EPOCH_S = 315964800.0
GPS_LEAP_S = 18.0
#: The table key holding each column's DataFlash format character.
FORMAT_KEY = '__format__'
#: DataFlash format characters of plain integers.
INTEGER_FORMATS = 'bBhHiIqQ'

Table = Dict[str, Any]


def read_dataflash(path: Path, binary: bool) -> FlightLog:
    """
    Read one DataFlash log.

    :param binary: a .bin log (else text).
    :raises LogError: for a log DFReader cannot open or read (among them old variants
        whose clock it cannot work out), one of a vehicle that is not a multi-rotor, or
        one without battery or velocity data.
    """
    from pymavlink import DFReader  # only the commands that read DataFlash import it
    kind = 'dataflash-binary' if binary else 'dataflash-text'
    complaints = Complaints()
    # A clean text log is indexed in one scan; DFReader_text opens any other, and any
    # whose tables the scan cannot give (its errors are DFReader's then).
    index = None if binary else text_index(path, TYPES)
    try:
        tables = _indexed_text_tables(index) if index is not None else None
    except Exception:  # noqa: B902  (DFReader_text's path says what is wrong)
        tables = None
    try:
        with quiet(complaints):
            reader: Any = (DFReader.DFReader_binary(str(path)) if binary else index
                           if tables is not None else DFReader.DFReader_text(str(path)))
    except Exception as error:  # noqa: B902  (DFReader raises anything on old or damaged logs)
        hint = (' (an older DataFlash variant: a message lacks a field pymavlink expects, '
                'such as the GPS week)' if isinstance(error, TypeError) else '')
        said = f'; {complaints.summary()}' if complaints.lines else ''
        raise LogError(f'{path}: DFReader cannot open this DataFlash log: '
                       f'{one_line(error)}{hint}{said}') from None
    try:
        with quiet(complaints):
            tables = tables or ((_indexed_tables(reader) if binary
                                 else _indexed_text_tables(reader)) or _looped_tables(reader))
    except Exception as error:  # noqa: B902
        said = f'; {complaints.summary()}' if complaints.lines else ''
        raise LogError(f'{path}: cannot read this DataFlash log: {one_line(error)}'
                       f'{said}') from None
    finally:
        with quiet():
            reader.close()
    log = FlightLog(Path(path), kind)
    log.vehicle = _vehicle(tables.get('MSG'), path, binary)
    if any(log.vehicle.startswith(name) for name in NOT_MULTIROTOR):
        raise LogError(f'{path}: {log.vehicle} log, not a multi-rotor: the power models '
                       'are for multi-rotors (ArduCopter)')
    try:
        _fill(log, tables)
    except (KeyError, IndexError, TypeError, ValueError, OverflowError) as error:
        # A damaged FMT leaves a type without the columns it should have.
        raise LogError(f'{path}: damaged DataFlash log: {type(error).__name__} '
                       f'{one_line(error)}') from None
    log.finish()
    if complaints.lines:
        log.notes.append(complaints.summary())
    if not log.current_known():
        log.notes.append('the battery current is unknown throughout: no measured power')
    return log


# --- reading -----------------------------------------------------------------------------


def _time_column(columns: Sequence[str]) -> Optional[Tuple[str, float]]:
    for name, scale in (('TimeUS', 1e-6), ('TimeMS', 1e-3)):
        if name in columns:
            return name, scale
    return None


#: The columns used of each type (others are not decoded).
COLUMNS = {
    'BAT': ('Volt', 'Curr', 'CurrTot', 'RemPct'),
    'CURR': ('Volt', 'Curr', 'CurrTot'),
    'XKF1': ('VN', 'VE', 'VD', 'PN', 'PE', 'PD'),
    'NKF1': ('VN', 'VE', 'VD', 'PN', 'PE', 'PD'),
    'XKF2': ('VWN', 'VWE'),
    'NKF2': ('VWN', 'VWE'),
    'GPS': ('Status', 'Lat', 'Lng', 'Alt', 'Spd', 'GCrs', 'VZ', 'Week', 'GWk', 'GMS'),
    'CTUN': ('Alt', 'BarAlt'),
    'BARO': ('Alt',),
    'EV': ('Id',),
    'MSG': ('Message',),
    'PARM': ('Name', 'Value'),
    'IMU': ('AccX', 'AccY', 'AccZ'),
}
_CLOCK_COLUMNS = ('TimeUS', 'TimeMS') + _INSTANCE_COLUMNS
OFFSET_KEY = '__offset__'


def _used(name: str, columns: Sequence[str]) -> List[int]:
    """Return the indices of the columns of ``name`` that are read."""
    wanted = set(COLUMNS.get(name, ())) | set(_CLOCK_COLUMNS)
    return [i for i, column in enumerate(columns) if column in wanted]


def _battery_type(formats: Dict[str, Any], counts: Dict[str, int]) -> Optional[str]:
    return next((n for n in ('BAT', 'CURR') if counts.get(n) and n in formats), None)


def _indexed_tables(reader: Any) -> Optional[Dict[str, Table]]:
    """
    Decode the types used straight from DFReader_binary's index, each type at once.

    Each table holds the columns used by name (multipliers applied, strings decoded),
    their format characters, the messages' file offsets and ``stamp`` in seconds (see
    :func:`_place_in_time`). None when DFReader's own loop must read the log.
    """
    names = getattr(reader, 'name_to_id', {})
    formats = {name: reader.formats[type_id] for name, type_id in names.items()
               if type_id in reader.formats}
    counts = {name: reader.counts[type_id] for name, type_id in names.items()}
    if _battery_type(formats, counts) is None:
        return None
    data, size = reader.data_map, reader.data_len
    tables: Dict[str, Table] = {}
    for name in TYPES:
        fmt = formats.get(name)
        if fmt is None or not counts.get(name):
            continue
        offsets = [o for o in reader.offsets[names[name]] if o + fmt.len <= size]
        used = _used(name, fmt.columns)
        decoded = decoded_columns(data, offsets, fmt.msg_struct, used)  # else one by one
        if decoded is None:
            unpack = struct.Struct(fmt.msg_struct).unpack_from
            rows = [unpack(data, offset + 3) for offset in offsets]
            decoded = [[row[index] for row in rows] for index in used]
        table: Table = {}
        for index, values in zip(used, decoded):
            if values and isinstance(values[0], bytes):
                values = [v.split(b'\0', 1)[0].decode('latin-1') for v in values]
            else:
                mult = fmt.msg_mults[index]
                if mult is not None:
                    values = [v * mult for v in values]
            table[fmt.columns[index]] = values
        table[FORMAT_KEY] = dict(zip(fmt.columns, fmt.format))
        table[OFFSET_KEY] = offsets
        tables[name] = table
    return _place_in_time(tables, formats, counts)


def _indexed_text_tables(reader: Any) -> Optional[Dict[str, Table]]:
    """
    Split the lines of the types used straight from DFReader_text's index.

    A text log states its values in physical units (no multipliers). The tables are as
    :func:`_indexed_tables` makes them; None when DFReader's own loop must read the log.
    """
    counts = dict(getattr(reader, 'counts', {}))
    formats = {name: fmt for name, fmt in reader.formats.items() if isinstance(name, str)}
    if _battery_type(formats, counts) is None:
        return None
    data = reader.data_map
    tables: Dict[str, Table] = {}
    for name in TYPES:
        fmt = formats.get(name)
        if fmt is None or not counts.get(name):
            continue
        used = _used(name, fmt.columns)
        values, offsets = text_columns(data, reader.offsets[name], len(fmt.columns), used,
                                       [fmt.format[i] not in 'nNZaM' for i in used])
        table: Table = {fmt.columns[i]: column for i, column in zip(used, values)}
        table[FORMAT_KEY] = dict(zip(fmt.columns, fmt.format))
        table[OFFSET_KEY] = offsets
        tables[name] = table
    return _place_in_time(tables, formats, counts)


def _gps_seconds(week: float, milliseconds: float) -> float:
    """Return a GPS week and time of week as seconds since 1970 (UTC, 18 leap seconds)."""
    return GPS_EPOCH_S + week * 604800.0 + milliseconds * 1e-3 - GPS_LEAP_S


def _place_in_time(tables: Dict[str, Table], formats: Dict[str, Any],
                   counts: Dict[str, int]) -> Optional[Dict[str, Table]]:
    """
    Give each table its ``stamp``: the log's own clock, or the GPS's where it has none.

    When the battery message has ``TimeUS`` (or ``TimeMS``), every type takes its own
    time field (a type without one is dropped, but PARM and MSG). Otherwise (ArduCopter
    3.1: no time on CURR) each message is placed between the GPS fixes around it in the
    file, by its offset, from the fixes' week and time of week; None when the GPS gives
    no week either (ArduCopter 3.0), for DFReader to try.
    """
    battery = _battery_type(formats, counts)
    assert battery is not None
    if _time_column(formats[battery].columns) is not None:
        for name, table in list(tables.items()):
            timing = _time_column(list(table[FORMAT_KEY]))
            if timing is not None:
                table['stamp'] = [v * timing[1] for v in table[timing[0]]]
            elif name not in ('PARM', 'MSG'):
                del tables[name]  # a type without time cannot be placed
        return tables
    gps = tables.get('GPS')
    if not gps:
        return None
    week = gps.get('Week', gps.get('GWk'))
    tow = gps.get('TimeMS') if 'Week' in gps else gps.get('GMS')
    if week is None or tow is None:
        return None
    fix_s = np.array([_gps_seconds(w, ms) for w, ms in zip(week, tow)])
    fix_offset = np.asarray(gps[OFFSET_KEY], dtype=np.float64)
    rising = np.concatenate(([True], np.diff(fix_s) > 0.0))
    fix_s, fix_offset = fix_s[rising], fix_offset[rising]
    if fix_s.size < 2:
        return None
    rate = (fix_s[-1] - fix_s[0]) / (fix_offset[-1] - fix_offset[0])  # s per byte
    for table in tables.values():
        where = np.asarray(table[OFFSET_KEY], dtype=np.float64)
        stamp = np.interp(where, fix_offset, fix_s)
        before, after = where < fix_offset[0], where > fix_offset[-1]
        stamp[before] = fix_s[0] - (fix_offset[0] - where[before]) * rate
        stamp[after] = fix_s[-1] + (where[after] - fix_offset[-1]) * rate
        table['stamp'] = stamp.tolist()
    return tables


def _looped_tables(reader: Any) -> Dict[str, Table]:
    """Read the types used through DFReader's ``recv_match`` loop (text logs, old clocks)."""
    tables: Dict[str, Table] = {}
    rows: Dict[str, List[Any]] = {}
    while True:
        message = reader.recv_match(type=list(TYPES))
        if message is None:
            break
        rows.setdefault(message.get_type(), []).append(message)
    battery = next((n for n in ('BAT', 'CURR') if rows.get(n)), None)
    timing = _time_column(rows[battery][0].get_fieldnames()) if battery else None
    for name, messages in rows.items():
        columns = messages[0].get_fieldnames()
        table: Table = {column: [getattr(m, column) for m in messages] for column in columns}
        table[FORMAT_KEY] = dict(zip(columns, messages[0].fmt.format))
        if timing is not None and timing[0] in columns:
            table['stamp'] = [v * timing[1] for v in table[timing[0]]]
        else:
            table['stamp'] = [m._timestamp for m in messages]
        tables[name] = table
    return tables


def _vehicle(messages: Optional[Table], path: Path, binary: bool) -> str:
    """Return the vehicle the log names in MSG (or a text log's first lines), or ''."""
    texts = list(messages.get('Message', [])) if messages else []
    if not binary:
        with contextlib.suppress(OSError):
            with path.open('r', encoding='latin-1') as stream:
                texts += [stream.readline().strip() for _ in range(8)]
    for text in texts:
        for word in ('ArduCopter', 'ArduPlane', 'ArduRover', 'Rover', 'ArduSub',
                     'AntennaTracker', 'Blimp', 'ArduHeli'):
            if str(text).startswith(word):
                return ' '.join(str(text).split()[:2])
    return ''


# --- conversion --------------------------------------------------------------------------


def _instance_zero(table: Table) -> List[int]:
    """Return the row indices of instance (or core) 0, or every row without such a column."""
    count = len(table['stamp'])
    for column in _INSTANCE_COLUMNS:
        if column in table:
            return [i for i, value in enumerate(table[column]) if value == 0]
    return list(range(count))


def _ordered(samples: List[Any]) -> List[Any]:
    """Return samples sorted by stamp (several instances interleave in a log)."""
    return sorted(samples, key=lambda sample: sample.stamp_s)


def _fill(log: FlightLog, tables: Dict[str, Table]) -> None:
    ekf = next((n for n in ('XKF1', 'NKF1') if tables.get(n, {}).get('stamp')), None)
    if ekf is not None:
        table = tables[ekf]
        rows = _instance_zero(table)
        t, vn, ve, vd = (table[c] for c in ('stamp', 'VN', 'VE', 'VD'))
        log.velocity = _ordered([VelocitySample(t[i], ve[i], vn[i], -vd[i], t[i]) for i in rows])
        log.sources['velocity'] = ekf
        if all(c in table for c in ('PN', 'PE', 'PD')):
            pn, pe, pd = table['PN'], table['PE'], table['PD']
            log.pose = _ordered([PoseSample(t[i], pe[i], pn[i], -pd[i], t[i]) for i in rows])
            log.sources['pose'] = ekf
    gps = tables.get('GPS')
    if gps is not None and gps.get('stamp'):
        rows = _instance_zero(gps)
        t = gps['stamp']
        if not log.velocity and all(c in gps for c in ('Spd', 'GCrs', 'VZ')):
            speed, course, vz = gps['Spd'], gps['GCrs'], gps['VZ']
            log.velocity = _ordered([VelocitySample(
                t[i], speed[i] * math.sin(math.radians(course[i])),
                speed[i] * math.cos(math.radians(course[i])), -vz[i], t[i]) for i in rows])
            log.sources['velocity'] = 'GPS (Spd, GCrs, VZ)'
        if all(c in gps for c in ('Status', 'Lat', 'Lng', 'Alt')):
            status, lat, lng, alt = gps['Status'], gps['Lat'], gps['Lng'], gps['Alt']
            log.global_position = _ordered([GeoSample(t[i], lat[i], lng[i], alt[i], True, t[i])
                                            for i in rows if status[i] >= GPS_FIX_3D])
            log.sources['global_position'] = 'GPS'
    if not log.pose:
        _height(log, tables)
    _wind(log, tables)
    _imu(log, tables)
    _battery(log, tables)
    log.airborne = _airborne(tables.get('EV'))


def _wind(log: FlightLog, tables: Dict[str, Table]) -> None:
    name = next((n for n in ('XKF2', 'NKF2') if tables.get(n, {}).get('stamp')
                 and 'VWN' in tables[n] and 'VWE' in tables[n]), None)
    if name is None:
        return
    table = tables[name]
    t, north, east = table['stamp'], table['VWN'], table['VWE']
    log.wind = _ordered([WindSample(t[i], east[i], north[i], 0.0, t[i])
                         for i in _instance_zero(table)])
    log.sources['wind'] = name


def _imu(log: FlightLog, tables: Dict[str, Table]) -> None:
    table = tables.get('IMU', {})
    if not table.get('stamp') or any(c not in table for c in ('AccX', 'AccY', 'AccZ')):
        return
    t, x, y, z = (table[c] for c in ('stamp', 'AccX', 'AccY', 'AccZ'))
    log.imu = _ordered([ImuSample(t[i], x[i], y[i], z[i], t[i]) for i in _instance_zero(table)])
    log.sources['imu'] = 'IMU'


def _height(log: FlightLog, tables: Dict[str, Table]) -> None:
    for name, columns in (('CTUN', ('Alt', 'BarAlt')), ('BARO', ('Alt',))):
        table = tables.get(name)
        if not table or not table.get('stamp'):
            continue
        column = next((c for c in columns if c in table), None)
        if column is None:
            continue
        rows = _instance_zero(table)
        t, z = table['stamp'], table[column]
        log.pose = _ordered([PoseSample(t[i], NAN, NAN, z[i], t[i]) for i in rows])
        log.sources['pose'] = f'{name}.{column} (height only)'
        return


def _parameter(tables: Dict[str, Table], name: str) -> float:
    table = tables.get('PARM') or {}
    value = NAN
    for key, number in zip(table.get('Name', []), table.get('Value', [])):
        if key == name:
            value = float(number)
    return value


def _battery(log: FlightLog, tables: Dict[str, Table]) -> None:
    name = next((n for n in ('BAT', 'CURR') if tables.get(n, {}).get('stamp')), None)
    if name is None:
        return
    table = tables[name]
    if not all(c in table for c in ('Volt', 'Curr')):
        return
    rows = _instance_zero(table)
    volts, amps = table['Volt'], table['Curr']
    scale = 1.0
    if table[FORMAT_KEY].get('Volt', 'f') in INTEGER_FORMATS:
        scale = 0.01  # ArduCopter 3.2 and before: centivolts and centiamps in integers
    used = table.get('CurrTot', [NAN] * len(volts))
    percent = table.get('RemPct')
    capacity_mah = _parameter(tables, 'BATT_CAPACITY')
    capacity_ah = capacity_mah / 1000.0 if capacity_mah > 0.0 else NAN
    t = table['stamp']
    samples = []
    for i in range(len(volts)) if not rows else rows:
        charge = capacity_ah - used[i] / 1000.0 if math.isfinite(capacity_ah) else NAN
        fraction = percent[i] / 100.0 if percent is not None else NAN
        samples.append(BatterySample(
            t[i], volts[i] * scale, -amps[i] * scale, charge if charge >= 0.0 else NAN,
            capacity_ah, NAN, fraction if 0.0 <= fraction <= 1.0 else NAN, t[i]))
    log.battery = _ordered(samples)
    log.sources['battery'] = name + (' (centi-units)' if scale != 1.0 else '')


def _airborne(events: Optional[Table]) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """Return the armed-and-not-landed steps of the EV events, or None without any."""
    if not events or not events.get('stamp') or 'Id' not in events:
        return None
    armed: Tuple[List[float], List[bool]] = ([], [])
    flying: Tuple[List[float], List[bool]] = ([], [])
    for stamp, event in zip(events['stamp'], events['Id']):
        if event in (EV_ARMED, EV_DISARMED):
            armed[0].append(stamp)
            armed[1].append(event == EV_ARMED)
        elif event in (EV_LAND_COMPLETE, EV_NOT_LANDED):
            flying[0].append(stamp)
            flying[1].append(event == EV_NOT_LANDED)
    for steps in (armed, flying):
        if steps[0]:  # before the first event, the opposite of what it changes to
            steps[0].insert(0, -math.inf)
            steps[1].insert(0, not steps[1][0])
    if not armed[0] and not flying[0]:
        return None
    return combine_states(armed, flying)
