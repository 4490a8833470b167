"""JSON outputs: values as JSON can hold them, written whole or not at all."""

from collections.abc import Sequence
import json
from json.encoder import c_make_encoder, encode_basestring_ascii  # type: ignore
import math
from pathlib import Path
from typing import Any, Iterator, Union

import numpy as np

from .atomic import atomic_output


#: The encoder, as json.dumps uses it, without its wrapper per call.
_ENCODE = json.JSONEncoder(allow_nan=False).encode


def _refuse(value: Any) -> Any:
    raise TypeError(f'{type(value).__name__} is not JSON serializable')


#: The C encoder that ``_ENCODE`` makes afresh on every call, made once (no check for
#: circular values: a document is a tree): a plan's 100,000 legs cost a fifth.
_C_ENCODER = (c_make_encoder(None, _refuse, encode_basestring_ascii, None, ': ', ', ',
                             False, False, False) if c_make_encoder is not None else None)


def _encode(value: Any) -> str:
    """Return ``json.dumps(value, allow_nan=False)``."""
    if _C_ENCODER is None:
        return _ENCODE(value)
    return ''.join(_C_ENCODER(value, 0))


def json_safe(value: Any) -> Any:
    """Return ``value`` as JSON can hold it: NaN and infinities as null, numpy as Python."""
    kind = type(value)
    if kind is float:
        return value if -math.inf < value < math.inf else None
    if kind is dict:
        return {k: json_safe(v) for k, v in value.items()}
    if kind is list or kind is tuple:
        return [json_safe(v) for v in value]
    if kind is int or kind is str or kind is bool or value is None:
        return value
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if _is_list(value):
        return [json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def _is_list(value: Any) -> bool:
    """Return whether ``value`` is written as a JSON list: a sequence, not a string."""
    return isinstance(value, Sequence) and not isinstance(value, (str, bytes, bytearray))


def encode_safe(value: Any) -> str:
    """
    Return the JSON text of :func:`json_safe` of ``value``, without copying it when it can.

    The C encoder takes a value that holds only finite floats, ints, strings, booleans,
    None, lists and dicts as it is (a float subclass, numpy's float64, prints as the
    float); anything else (NaN, infinities, numpy integers) makes it refuse, and the value
    is then made safe first. The text is the same either way.
    """
    try:
        return _encode(value)
    except (ValueError, TypeError):
        return _encode(json_safe(value))


def iter_json(value: Any, level: int = 0) -> Iterator[str]:
    """
    Yield a value (made :func:`json_safe` as it goes) as indented JSON text, in pieces.

    Mappings are indented two spaces a level; a list's items (a plan's 100,000 legs, say)
    are written by the C encoder, one to a line, so that a large document costs little
    and is never held whole as text.
    """
    pad, inner = '  ' * level, '  ' * (level + 1)
    if isinstance(value, dict) and value:
        yield '{\n'
        for i, (key, item) in enumerate(value.items()):
            yield (',\n' if i else '') + f'{inner}{json.dumps(str(key))}: '
            yield from iter_json(item, level + 1)
        yield f'\n{pad}}}'
    elif _is_list(value) and len(value):
        first = '[\n' + inner
        for i, item in enumerate(value):
            yield (first if not i else ',\n' + inner) + encode_safe(item)
        yield f'\n{pad}]'
    else:
        yield encode_safe(value)


def write_json(path: Union[str, Path], document: Any, *, option: str = '') -> None:
    """
    Write ``document`` (made :func:`json_safe`) as indented JSON (:func:`iter_json`).

    Atomically: the file appears whole or not at all.

    :param option: the command-line option of the output, for error messages.
    :raises OutputError: when it cannot be written.
    """
    with atomic_output(path, option=option) as stream:
        for piece in iter_json(document):
            stream.write(piece)
        stream.write('\n')
