"""
Columns of a binary DataFlash log's messages of one type, decoded at once with numpy.

A message of a type is its 3-byte header and then the fields of the type's ``struct``
layout (pymavlink's ``DFFormat.msg_struct``, little-endian, unpadded). :func:`columns`
gathers every message of the type into one block and views it through the same layout
as a numpy record: the values are those ``struct.unpack_from`` gives, field for field
(``test_binary_columns.py`` holds them equal), at a fraction of the cost per message.
"""

import re
from typing import Any, List, Optional, Sequence

import numpy as np

#: struct's codes, as numpy's little-endian ones (``s`` strings are ``S<count>``).
_CODES = {'b': 'i1', 'B': 'u1', 'h': '<i2', 'H': '<u2', 'i': '<i4', 'I': '<u4',
          'q': '<i8', 'Q': '<u8', 'f': '<f4', 'd': '<f8', '?': '?'}
_ITEM = re.compile(r'(\d*)([a-zA-Z?])')
#: The bytes before a message's fields: two sync bytes and its type.
HEADER_BYTES = 3


def record_type(layout: str) -> Optional[np.dtype]:
    """
    Return the numpy record of a ``struct`` layout (one field per value), or None.

    None for a layout this does not know (not little-endian, or a code besides those of
    :data:`_CODES` and strings).
    """
    if not layout.startswith('<'):
        return None
    fields = []
    for count, code in _ITEM.findall(layout[1:]):
        if code == 's':
            fields.append(f'S{int(count or 1)}')
        elif code in _CODES:
            fields += [_CODES[code]] * int(count or 1)
        else:
            return None
    if ''.join(count + code for count, code in _ITEM.findall(layout[1:])) != layout[1:]:
        return None
    return np.dtype([(f'f{k}', code) for k, code in enumerate(fields)])


def columns(data: Any, offsets: Sequence[int], layout: str, indices: Sequence[int]
            ) -> Optional[List[List[Any]]]:
    """
    Return, per index, the values of that field over the messages at ``offsets``.

    As ``struct.unpack_from(layout, data, offset + 3)`` gives them: Python ints and
    floats, and bytes (without their trailing NULs). None for a layout
    :func:`record_type` does not know, an index beyond its fields, or a message that
    ``data`` cuts short (``struct`` then says what it says of them).

    :param offsets: where each message starts (its header).
    """
    record = record_type(layout)
    if record is None or any(not 0 <= index < len(record.names or ()) for index in indices):
        return None
    if not len(offsets):
        return [[] for _ in indices]
    starts = np.asarray(offsets, dtype=np.int64) + HEADER_BYTES
    if int(starts.max()) + record.itemsize > len(data) or int(starts.min()) < 0:
        return None
    # A view of the log's own buffer, released before returning: the reader closes it.
    buffer = np.frombuffer(data, dtype=np.uint8)
    try:
        block = buffer[starts[:, None] + np.arange(record.itemsize)]
    finally:
        del buffer
    rows = block.view(record).reshape(-1)
    return [rows[f'f{index}'].tolist() for index in indices]


__all__ = ['columns', 'HEADER_BYTES', 'record_type']
