"""
Writers of synthetic flight logs, for the edge cases no real file has.

- :func:`write_ulog`: a PX4 ULog (file format version 1, the message layout of the ULog
  specification: header, F format, I info, A add-logged, D data messages);
- :func:`write_dataflash_bin`: an ArduPilot DataFlash binary log (0xA3 0x95 headers, FMT
  messages defining the others);
- :func:`write_dataflash_text`: the text form of the same (``FMT, ...`` lines);
- :func:`dataflash_flight`: the rows of an ArduCopter flight (:data:`DF_TYPES`) whose power
  is a model's at the velocity flown, for either writer.
"""

from pathlib import Path
import struct
from typing import Any, Dict, List, Mapping, Sequence, Tuple

import numpy as np

ULOG_MAGIC = b'ULog\x01\x12\x35'

#: ULog field types: struct character and ULog name.
_ULOG_TYPES = {'uint64_t': 'Q', 'int64_t': 'q', 'float': 'f', 'double': 'd',
               'uint8_t': 'B', 'int8_t': 'b', 'uint16_t': 'H', 'int16_t': 'h',
               'uint32_t': 'I', 'int32_t': 'i', 'bool': '?'}

Topic = Tuple[str, Sequence[Tuple[str, str]], Sequence[Mapping[str, float]]]


def _ulog_message(kind: bytes, body: bytes) -> bytes:
    return struct.pack('<HB', len(body), kind[0]) + body


def write_ulog(path: Path, topics: Sequence[Topic], *, start_us: int = 1_000_000,
               info: Sequence[Tuple[str, str]] = (('sys_name', 'PX4'),)) -> Path:
    """
    Write a ULog holding ``topics``: ``(name, [(type, field), ...], rows)``.

    The first field must be ``('uint64_t', 'timestamp')``. Rows are written in timestamp
    order across topics, as PX4 logs them.
    """
    out = bytearray(ULOG_MAGIC + b'\x01' + struct.pack('<Q', start_us))
    # Flag bits (B): no incompatible flags, no appended data.
    out += _ulog_message(b'B', bytes(8) + bytes(8) + bytes(3 * 8))
    for key, value in dict(info).items():
        encoded = value.encode()
        label = f'char[{len(encoded)}] {key}'.encode()
        out += _ulog_message(b'I', struct.pack('<B', len(label)) + label + encoded)
    for name, fields, _rows in topics:
        text = name + ':' + ''.join(f'{kind} {field};' for kind, field in fields)
        out += _ulog_message(b'F', text.encode())
    records: List[Tuple[int, int, bytes]] = []
    for msg_id, (name, fields, rows) in enumerate(topics):
        out += _ulog_message(b'A', struct.pack('<BH', 0, msg_id) + name.encode())
        layout = '<' + ''.join(_ULOG_TYPES[kind] for kind, _field in fields)
        for row in rows:
            values = [row[field] for _kind, field in fields]
            records.append((int(row['timestamp']), msg_id,
                            struct.pack('<H', msg_id) + struct.pack(layout, *values)))
    for _stamp, _msg_id, body in sorted(records, key=lambda r: (r[0], r[1])):
        out += _ulog_message(b'D', body)
    path.write_bytes(bytes(out))
    return path


#: DataFlash format characters used here, with their struct character.
_DF_TYPES = {'Q': 'Q', 'I': 'I', 'f': 'f', 'B': 'B', 'h': 'h', 'H': 'H', 'i': 'i',
             'c': 'h', 'C': 'H', 'e': 'i', 'E': 'I', 'L': 'i', 'd': 'd', 'Z': '64s',
             'N': '16s', 'n': '4s'}
#: Multipliers DataFlash applies to its scaled format characters.
_DF_SCALE = {'c': 100.0, 'C': 100.0, 'e': 100.0, 'E': 100.0, 'L': 1e7}

DataFlashType = Tuple[str, int, str, Sequence[str]]


def _df_length(fmt: str) -> int:
    return 3 + struct.calcsize('<' + ''.join(_DF_TYPES[c] for c in fmt))


def write_dataflash_bin(path: Path, types: Sequence[DataFlashType],
                        rows: Sequence[Tuple[str, Sequence[object]]]) -> Path:
    """
    Write a binary DataFlash log: ``types`` as ``(name, id, format, columns)``, then rows.

    Row values are in physical units: scaled characters (c, e, L) are scaled here.
    """
    out = bytearray()
    fmt_layout = struct.Struct('<BB4s16s64s')
    out += b'\xa3\x95\x80' + fmt_layout.pack(0x80, 89, b'FMT', b'BBnNZ',
                                             b'Type,Length,Name,Format,Columns')
    by_name: Dict[str, Tuple[int, str]] = {}
    for name, type_id, fmt, columns in types:
        out += b'\xa3\x95\x80' + fmt_layout.pack(type_id, _df_length(fmt), name.encode(),
                                                 fmt.encode(), ','.join(columns).encode())
        by_name[name] = (type_id, fmt)
    for name, values in rows:
        type_id, fmt = by_name[name]
        packed = []
        for char, value in zip(fmt, values):
            if char in _DF_SCALE:
                value = int(round(float(value) * _DF_SCALE[char]))  # type: ignore[arg-type]
            elif isinstance(value, str):
                value = value.encode()
            packed.append(value)
        out += bytes([0xA3, 0x95, type_id]) + struct.pack(
            '<' + ''.join(_DF_TYPES[c] for c in fmt), *packed)
    path.write_bytes(bytes(out))
    return path


def write_dataflash_text(path: Path, types: Sequence[DataFlashType],
                         rows: Sequence[Tuple[str, Sequence[object]]], *,
                         preamble: Sequence[str] = ()) -> Path:
    """Write the text form of a DataFlash log (ArduPilot's ``.log``)."""
    lines = list(preamble)
    lines.append('FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns')
    for name, type_id, fmt, columns in types:
        lines.append(f'FMT, {type_id}, {_df_length(fmt)}, {name}, {fmt}, {",".join(columns)}')
    for name, values in rows:
        lines.append(', '.join([name] + [str(v) for v in values]))
    path.write_text('\n'.join(lines) + '\n')
    return path


#: The DataFlash messages of an ArduCopter 4 log that the reader uses.
DF_TYPES: Sequence[DataFlashType] = [
    ('PARM', 64, 'QNf', ['TimeUS', 'Name', 'Value']),
    ('BAT', 65, 'QBfffB', ['TimeUS', 'Inst', 'Volt', 'Curr', 'CurrTot', 'RemPct']),
    ('XKF1', 66, 'QBccCfffffff', ['TimeUS', 'C', 'Roll', 'Pitch', 'Yaw', 'VN', 'VE', 'VD',
                                  'dPD', 'PN', 'PE', 'PD']),
    ('EV', 67, 'QB', ['TimeUS', 'Id']),
    ('MSG', 68, 'QZ', ['TimeUS', 'Message']),
]


def dataflash_flight(model: Any, segments: Sequence[Any], *, seed: int = 0,
                     noise_w: float = 3.0, voltage_v: float = 22.2,
                     rate_hz: float = 10.0) -> List[Tuple[str, Sequence[object]]]:
    """
    Return the :data:`DF_TYPES` rows of a copter flying ``segments`` east, in time order.

    ``segments`` are :class:`uav_power_estimator.sources.bags.synthetic.Segment`; the battery
    (BAT) draws ``model.power`` at the velocity (XKF1, core 0) plus Gaussian noise. EV
    events arm it at the start, and land it and disarm it at the end of the ground
    segments around the flight.
    """
    rng = np.random.default_rng(seed)
    rows: List[Tuple[str, Sequence[object]]] = [
        ('MSG', [0, 'ArduCopter V4.5.7 (2a3dc4b7)']), ('PARM', [0, 'BATT_CAPACITY', 5200.0])]
    dt_us = int(round(1e6 / rate_hz))
    t_us, up_m, east_m, charge_mah = 1_000, 0.0, 0.0, 0.0
    flown = [i for i, segment in enumerate(segments) if not segment.ground]
    for index, segment in enumerate(segments):
        if flown and index == flown[0]:
            rows += [('EV', [t_us - 500, 10]), ('EV', [t_us, 28])]
        if flown and index == flown[-1] + 1:
            rows.append(('EV', [t_us, 18]))
        h = 0.0 if segment.ground else segment.horizontal_mps
        v = 0.0 if segment.ground else segment.vertical_mps
        for _ in range(int(round(segment.duration_s * rate_hz))):
            power = (20.0 if segment.ground else model.power(h, v)[0]) + \
                rng.normal(0.0, noise_w)
            current = power / voltage_v
            charge_mah += current * 1000.0 * dt_us / 3.6e9
            rows.append(('XKF1', [t_us, 0, 0.0, 0.0, 90.0, 0.0, h, -v, 0.0, 0.0, east_m,
                                  -up_m]))
            rows.append(('BAT', [t_us + 1, 0, voltage_v, current, charge_mah,
                                 max(0, 100 - int(charge_mah / 52.0))]))
            up_m += v * dt_us / 1e6
            east_m += h * dt_us / 1e6
            t_us += dt_us
    rows.append(('EV', [t_us, 11]))
    return rows
