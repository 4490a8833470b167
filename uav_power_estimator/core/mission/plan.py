"""
Mission plans in: QGroundControl ``.plan`` files and plain waypoint files, to a Mission.

:func:`read_mission` tells the format by the content and reads it: a QGroundControl
plan by :mod:`.qgc`'s rules, a plain waypoint file (CSV or YAML) by
:mod:`.waypoints`'; the :class:`.steps.Mission` they give is what the mission's energy
is simulated on. The names of those modules are importable from here too.
"""

import json
from pathlib import Path
import stat
from typing import Union

from .qgc import parse_qgc_plan, qgc_plan
from .steps import check_step_count, Mission, path_mission, Step
from .waypoints import parse_waypoint_csv, parse_waypoint_yaml
from ..errors import InputError

__all__ = ['check_followable', 'MAX_FOLLOWED_PLAN_BYTES', 'MAX_FOLLOWED_STEPS', 'Mission',
           'parse_qgc_plan', 'parse_waypoint_csv', 'parse_waypoint_yaml', 'path_mission',
           'plan_size', 'qgc_plan', 'read_mission', 'Step']


#: Files larger than this are refused before parsing (a plan of 100,000 items is smaller).
MAX_PLAN_BYTES = 64 * 1024 * 1024
#: The most steps of a mission the node follows (a plan's steps, a path's poses): their
#: tables build in about 2 s on its worker thread.
MAX_FOLLOWED_STEPS = 20_000
#: The largest plan file the node reads (a QGC plan of 20,000 waypoints is about 3.2 MB).
MAX_FOLLOWED_PLAN_BYTES = 4 * 1024 * 1024


def check_followable(mission: Mission) -> None:
    """Refuse, in one line, a mission longer than the node follows (MAX_FOLLOWED_STEPS)."""
    if len(mission.steps) > MAX_FOLLOWED_STEPS:
        raise InputError(f'{mission.source}: {len(mission.steps)} steps, more than the node '
                         f'follows ({MAX_FOLLOWED_STEPS})')


def plan_size(path: Union[str, Path], max_bytes: int = MAX_PLAN_BYTES) -> int:
    """
    Return a plan file's size, refusing what cannot be one before anything is read.

    :raises InputError: not a regular file (a FIFO would block the reader), larger than
        ``max_bytes``, or not there.
    """
    path = Path(path)
    try:
        status = path.stat()
    except OSError as error:
        raise InputError(f'{path}: cannot read: {error.strerror or error}') from None
    if not stat.S_ISREG(status.st_mode):
        raise InputError(f'{path}: not a regular file')
    if status.st_size > max_bytes:
        raise InputError(f'{path}: {status.st_size} bytes, more than a plan can be '
                         f'({max_bytes} bytes)')
    return status.st_size


def _read_text(path: Union[str, Path], max_bytes: int) -> str:
    path = Path(path)
    plan_size(path, max_bytes)
    try:
        return path.read_text(encoding='utf-8')
    except UnicodeDecodeError:
        raise InputError(f'{path}: not UTF-8 text') from None
    except OSError as error:
        raise InputError(f'{path}: cannot read: {error.strerror or error}') from None


def read_mission(path: Union[str, Path], *, as_multirotor: bool = False,
                 max_bytes: int = MAX_PLAN_BYTES) -> Mission:
    """
    Read a QGroundControl ``.plan`` or a plain waypoint file (``.csv``, ``.yaml``).

    The format is told by the suffix, else by the content: JSON (or ``.plan``) is a QGC
    plan, a first line that is a CSV header with ``east_m`` (or ``.csv``) a waypoint CSV,
    anything else YAML with a ``waypoints`` list (flow style too).

    :param as_multirotor: cost a plan for another vehicle type as a multirotor's
        (:func:`.qgc.parse_qgc_plan`).
    :param max_bytes: a larger file is refused before it is read.
    :raises InputError: one line naming the file and what is wrong; a mission of more
        than :data:`.steps.MAX_MISSION_STEPS` steps among them.
    """
    text = _read_text(path, max_bytes)
    stripped = text.lstrip('\ufeff \t\r\n')
    suffix = Path(path).suffix.lower()
    if suffix == '.plan' or (stripped.startswith('{') and _is_json(stripped)):
        mission = parse_qgc_plan(text, source=str(path), as_multirotor=as_multirotor)
    elif suffix == '.csv' or (suffix not in ('.yaml', '.yml') and _looks_like_csv(stripped)):
        mission = parse_waypoint_csv(text, source=str(path))
    else:
        mission = parse_waypoint_yaml(text, source=str(path))
    check_step_count(len(mission.steps), str(path))
    return mission


def _is_json(text: str) -> bool:
    """Return whether a text starting with ``{`` is JSON (else flow-style YAML, say)."""
    try:
        json.loads(text)
    except ValueError:
        return False
    return True


def _looks_like_csv(text: str) -> bool:
    """Return whether a text's first line is a waypoint CSV's header (any suffix)."""
    header = text.split('\n', 1)[0]
    return ',' in header and 'east_m' in header and ':' not in header
