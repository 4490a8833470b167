"""
Mission plans in: QGroundControl ``.plan`` files and plain waypoint files, to a Mission.

:func:`read_mission` tells the format by the content and reads it: a QGroundControl
plan by :mod:`.qgc`'s rules, a plain waypoint file (CSV or YAML) by
:mod:`.waypoints`'; the :class:`.steps.Mission` they give is what the mission's energy
is simulated on. The names of those modules are importable from here too.
"""

from pathlib import Path
from typing import Union

from .qgc import parse_qgc_plan, qgc_plan
from .steps import Mission, path_mission, Step
from .waypoints import parse_waypoint_csv, parse_waypoint_yaml
from ..errors import InputError

__all__ = ['Mission', 'parse_qgc_plan', 'parse_waypoint_csv', 'parse_waypoint_yaml',
           'path_mission', 'qgc_plan', 'read_mission', 'Step']


#: Files larger than this are refused before parsing (a plan of 100,000 items is smaller).
MAX_PLAN_BYTES = 64 * 1024 * 1024


def _read_text(path: Union[str, Path]) -> str:
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_PLAN_BYTES:
            raise InputError(f'{path}: {size} bytes, more than a plan can be '
                             f'({MAX_PLAN_BYTES} bytes)')
        return path.read_text(encoding='utf-8')
    except UnicodeDecodeError:
        raise InputError(f'{path}: not UTF-8 text') from None
    except OSError as error:
        raise InputError(f'{path}: cannot read: {error.strerror or error}') from None


def read_mission(path: Union[str, Path], *, as_multirotor: bool = False) -> Mission:
    """
    Read a QGroundControl ``.plan`` or a plain waypoint file (``.csv``, ``.yaml``).

    The format is told by the content: JSON is a plan; otherwise YAML with a
    ``waypoints`` list, or CSV with a header.

    :param as_multirotor: cost a plan for another vehicle type as a multirotor's
        (:func:`.qgc.parse_qgc_plan`).
    :raises InputError: one line naming the file and what is wrong.
    """
    text = _read_text(path)
    stripped = text.lstrip()
    if Path(path).suffix.lower() == '.plan' or stripped.startswith('{'):
        return parse_qgc_plan(text, source=str(path), as_multirotor=as_multirotor)
    if Path(path).suffix.lower() == '.csv':
        return parse_waypoint_csv(text, source=str(path))
    return parse_waypoint_yaml(text, source=str(path))
