"""A progress bar for long bags: tqdm on a terminal, nothing otherwise."""

import sys
from typing import Any, Optional


def progress_bar(total: int, label: str, *, unit: str = 'msg') -> Optional[Any]:
    """
    Return a tqdm bar on stderr when stderr is a terminal, else None.

    :param total: messages to read (or flights, ...).
    :param label: what the bar shows first (the bag's name).
    :param unit: what it counts.
    """
    if not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc=label, unit=unit, leave=False, file=sys.stderr,
                disable=False, mininterval=0.5)
