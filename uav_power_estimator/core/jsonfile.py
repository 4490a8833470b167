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


def write_json(path: Union[str, Path], document: Any, *, option: str = '') -> None:
    """
    Write ``document`` (made :func:`json_safe`) as indented JSON, atomically.

    :param option: the command-line option of the output, for error messages.
    :raises OutputError: when it cannot be written.
    """
    with atomic_output(path, option=option) as stream:
        json.dump(json_safe(document), stream, indent=2)
        stream.write('\n')
