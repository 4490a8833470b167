"""JSON outputs: values as JSON can hold them, written whole or not at all."""

import json
import math
from pathlib import Path
from typing import Any, Union

import numpy as np

from .atomic import atomic_output


def json_safe(value: Any) -> Any:
    """Return ``value`` as JSON can hold it: NaN and infinities as null, numpy as Python."""
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def dumps(value: Any, level: int = 0) -> str:
    """
    Return a JSON value as indented text, each item of a list on a line of its own.

    Mappings are indented two spaces a level; a list's items (a plan's 100,000 legs, say)
    are written by the C encoder, one to a line, so that a large document costs little.
    """
    pad, inner = '  ' * level, '  ' * (level + 1)
    if isinstance(value, dict) and value:
        items = (f'{inner}{json.dumps(str(k))}: {dumps(v, level + 1)}'
                 for k, v in value.items())
        return '{\n' + ',\n'.join(items) + f'\n{pad}}}'
    if isinstance(value, list) and value:
        items = (f'{inner}{json.dumps(v, allow_nan=False)}' for v in value)
        return '[\n' + ',\n'.join(items) + f'\n{pad}]'
    return json.dumps(value, allow_nan=False)


def write_json(path: Union[str, Path], document: Any, *, option: str = '') -> None:
    """
    Write ``document`` (made :func:`json_safe`) as indented JSON (:func:`dumps`), atomically.

    :param option: the command-line option of the output, for error messages.
    :raises OutputError: when it cannot be written.
    """
    text = dumps(json_safe(document)) + '\n'
    with atomic_output(path, option=option) as stream:
        stream.write(text)
