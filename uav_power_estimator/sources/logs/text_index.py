"""
The index of a text DataFlash log that the reader uses, in one scan of the file.

pymavlink's ``DFReader_text`` indexes a text log line by line in Python: where each line
of each type starts, how many there are, and the formats of the FMT lines. The reader
needs that only for the types it reads (:data:`.dataflash.TYPES`), and one regular
expression finds their lines at once. :func:`text_index` gives the same offsets, counts
and formats as ``DFReader_text`` for those types (``test_text_index.py`` holds them
equal on real, synthetic and damaged logs), or None for a log it does not vouch for, which
``DFReader_text`` then reads as before: bytes that are not ASCII, or an FMT line that is
not five fields after its name (an empty format and columns count as two).
"""

from pathlib import Path
import re
from typing import Any, Dict, List, Optional, Sequence, Tuple

#: DFReader_text indexes no line that starts within this many bytes of the end.
_TAIL_BYTES = 16
#: DFReader_text names a line by its first four bytes, cut at a comma.
_NAME_BYTES = 4


class TextIndex:
    """What the reader reads of ``DFReader_text``: the data, offsets, counts, formats."""

    def __init__(self, data: bytes, offsets: Dict[str, List[int]],
                 formats: Dict[str, Any]) -> None:
        """Hold a log's bytes, the offsets of the lines of each type and the formats."""
        self.data_map = data
        self.data_len = len(data)
        self.offsets = offsets
        self.counts = {name: len(found) for name, found in offsets.items()}
        self.formats = formats

    def close(self) -> None:
        """Release nothing: the bytes go with the index (as ``DFReader.close``)."""


def _pattern(names: Sequence[str]) -> 're.Pattern[bytes]':
    # A name of four bytes is the line's first four, whatever follows; a shorter one is
    # followed by the comma that cuts them.
    full = sorted(n for n in names if len(n) >= _NAME_BYTES)
    short = sorted(n for n in names if len(n) < _NAME_BYTES)
    parts = []
    if full:
        parts.append(b'(' + b'|'.join(re.escape(n[:_NAME_BYTES].encode()) for n in full) + b')')
    if short:
        parts.append(b'(' + b'|'.join(re.escape(n.encode()) for n in short) + b'),')
    return re.compile(b'^(?:' + b'|'.join(parts) + b')', re.M)


def text_index(path: Path, names: Sequence[str]) -> Optional[TextIndex]:
    """
    Return the index of the lines of ``names`` (and of FMT) in a text log, or None.

    None when ``DFReader_text`` must read the log itself (see the module docstring), and
    when the file cannot be read (``DFReader_text`` then says why).
    """
    from pymavlink.DFReader import DFFormat
    try:
        data = Path(path).read_bytes()
    except OSError:
        return None
    if not data.isascii():
        return None
    wanted = [n for n in dict.fromkeys((*names, 'FMT')) if len(n) <= _NAME_BYTES]
    offsets: Dict[str, List[int]] = {}
    last = len(data) - _TAIL_BYTES
    for match in _pattern(wanted).finditer(data):
        start = match.start()
        if start >= last:
            break
        offsets.setdefault(match.group(match.lastindex or 0).decode(), []).append(start)
    formats: Dict[str, Any] = {'FMT': DFFormat(0x80, 'FMT', 89, 'BBnNZ',
                                               'Type,Length,Name,Format,Columns')}
    for start in offsets.get('FMT', []):
        end = data.find(b'\n', start)
        elements = data[start:end if end >= 0 else len(data)].rstrip().decode().split(', ')
        if len(elements) == 5 and elements[-1] == ',':
            elements[-1:] = ['', '']  # a type without fields, as DFReader_text reads it
        if len(elements) != 6:
            return None
        _, kind, length, name, layout, columns = elements
        try:
            number, size = int(kind), int(length)
        except ValueError:
            return None
        if name == 'FMT' and columns == 'Type,Length,Name,Format':
            columns = 'Type,Length,Name,Format,Columns'  # as DFReader_text mends it
        try:
            formats[name] = DFFormat(number, name, size, layout, columns,
                                     oldfmt=formats.get(name))
        except Exception:  # noqa: B902  (DFReader_text would fail on it: let it say how)
            return None
    return TextIndex(data, offsets, formats)


def text_columns(data: Any, offsets: Sequence[int], width: int, used: Sequence[int],
                 numeric: Sequence[bool]) -> Tuple[List[List[Any]], List[int]]:
    """
    Return the used columns' values (a list per column) and the offsets of the lines read.

    The lines read are those with at least ``width`` fields after the name whose used
    fields parse (numbers by ``float``, the others stripped and decoded as latin-1): what
    DFReader's own loop reads. When every line has exactly ``width`` fields, they are split
    in one call and each column parsed in one pass; a line that does not parse sends the
    type line by line.

    :param numeric: for each used column, whether it holds a number.
    """
    size = len(data)
    bodies: List[Any] = []  # each line after its name's comma; None without a comma
    for offset in offsets:
        end = data.find(b'\n', offset)
        line = data[offset:end if end >= 0 else size]
        comma = line.find(b',')
        bodies.append(line[comma + 1:] if comma >= 0 else None)
    if bodies and all(body is not None and body.count(b',') == width - 1 for body in bodies):
        fields = b','.join(bodies).split(b',')
        try:
            return ([[float(v) for v in fields[i::width]] if number else
                     [v.strip().decode('latin-1') for v in fields[i::width]]
                     for i, number in zip(used, numeric)], list(offsets))
        except ValueError:
            pass  # a damaged line among them: line by line, to leave out that one
    rows, kept = [], []
    for body, offset in zip(bodies, offsets):
        parts = body.split(b',') if body is not None else []
        if len(parts) < width:
            continue  # a cut line, as DFReader skips it
        try:
            rows.append([float(parts[i]) if number else parts[i].strip().decode('latin-1')
                         for i, number in zip(used, numeric)])
        except ValueError:
            continue  # a damaged line, as DFReader skips it
        kept.append(offset)
    return [[row[k] for row in rows] for k in range(len(used))], kept


__all__ = ['text_columns', 'text_index', 'TextIndex']
