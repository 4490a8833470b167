"""
Flight controller logs: PX4 ULog and ArduPilot DataFlash, read into samples.

:func:`read_log` tells the format by content and returns a :class:`.flight_log.FlightLog`.
"""

from pathlib import Path
from typing import Union

from .flight_log import FlightLog, is_flight_log, log_format, LogError

__all__ = ['FlightLog', 'is_flight_log', 'log_format', 'LogError', 'read_log']


def read_log(path: Union[str, Path]) -> FlightLog:
    """
    Read a ULog or DataFlash log (binary or text), told apart by its first bytes.

    :raises LogError: for a missing file, another format, or a log that cannot be used.
    """
    path = Path(path)
    if not path.is_file():
        raise LogError(f'{path}: no such log file')
    kind = log_format(path)
    if kind == 'ulog':
        from .ulog import read_ulog
        return read_ulog(path)
    if kind in ('dataflash-binary', 'dataflash-text'):
        from .dataflash import read_dataflash
        return read_dataflash(path, binary=kind == 'dataflash-binary')
    raise LogError(f'{path}: neither a ULog nor a DataFlash log (by its first bytes)')
