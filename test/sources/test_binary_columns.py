"""
The messages of a binary DataFlash log, decoded at once, are those struct decodes one by one.

On a real ArduPlane log (every type it holds, strings and arrays among them) and on a
synthetic ArduCopter 4 log: :func:`columns` gives, for every field of every type, the
values of ``struct.unpack_from`` at each message's offset, NUL-padded strings without
their padding; layouts it does not know, and messages the data cuts short, give None.
"""

import struct

from pymavlink import DFReader
import pytest

from support.shared_logs import shared_log
from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.sources.bags.synthetic import standard_segments
from uav_power_estimator.sources.logs.binary_columns import columns, record_type
from uav_power_estimator.sources.logs.synthetic import (
    dataflash_flight, DF_TYPES, write_dataflash_bin)


def _same_as_struct(path) -> int:
    reader = DFReader.DFReader_binary(str(path))
    data, compared = reader.data_map, 0
    for type_id, fmt in reader.formats.items():
        offsets = [o for o in reader.offsets[type_id] if o + fmt.len <= reader.data_len]
        width = struct.calcsize(fmt.msg_struct)
        decoded = columns(data, offsets, fmt.msg_struct, list(range(len(
            struct.unpack_from(fmt.msg_struct, bytes(width))))))
        assert decoded is not None, fmt.msg_struct
        for k, offset in enumerate(offsets):
            row = struct.unpack_from(fmt.msg_struct, data, offset + 3)
            mine = tuple(column[k] for column in decoded)
            expected = tuple(v.rstrip(b'\0') if isinstance(v, bytes) else v for v in row)
            assert repr(mine) == repr(expected), (fmt.name, offset)
            compared += 1
    return compared


def test_a_real_arduplane_log_decodes_at_once_as_struct_decodes_it():
    assert _same_as_struct(shared_log('arduplane_short.BIN')) > 1000


def test_a_synthetic_arducopter_log_decodes_at_once_as_struct_decodes_it(repo_root, tmp_path):
    model = build_power_model(load_config(repo_root / 'config' / 'dji_matrice100.yaml'))
    rows = dataflash_flight(model, standard_segments())
    log = write_dataflash_bin(tmp_path / 'flight.bin', DF_TYPES, rows)
    assert _same_as_struct(log) >= len(rows)


@pytest.mark.parametrize('layout', ['>QB', 'QB', '<Qx', '<Q2', '<QP'])
def test_a_layout_it_does_not_know_is_left_to_struct(layout):
    assert record_type(layout) is None
    assert columns(bytes(64), [0], layout, [0]) is None


def test_a_message_the_data_cuts_short_is_left_to_struct():
    assert record_type('<32hQ4sf').itemsize == struct.calcsize('<32hQ4sf')
    assert columns(bytes(20), [0, 8], '<QI', [0, 1]) is None
    assert columns(bytes(20), [0, 5], '<QI', [0, 1]) == [[0, 0], [0, 0]]
    assert columns(bytes(20), [], '<QI', [1]) == [[]]


def test_an_index_beyond_the_fields_is_left_to_struct_and_the_data_is_let_go():
    import mmap
    with open(__file__, 'rb') as handle, mmap.mmap(handle.fileno(), 0,
                                                   access=mmap.ACCESS_READ) as data:
        assert columns(data, [0], '<QI', [2]) is None
        assert columns(data, [0, 16], '<QI', [0, 1]) is not None
        data.close()  # no view of it is left behind (DFReader closes its own)
