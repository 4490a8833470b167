"""
Plain waypoint files (CSV or YAML) to a Mission.

The plain waypoint file (CSV with a header, or YAML with a ``waypoints`` list) has the
columns ``east_m``, ``north_m``, ``up_m`` (from home, m), ``speed_mps`` (horizontal speed
of the leg to the point) and optionally ``hold_s``: the vehicle takes off vertically at
home to the first point's height, flies the points in order, holding at each, and lands
below the last one.
"""

import csv
import io
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from .steps import (
    check_hold, check_point, check_speed, check_step_count, fail, HEIGHT_LIMITS_M,
    MAX_DISTANCE_M, MAX_HOLD_S, MAX_MISSION_STEPS, Mission, SPEED_LIMITS_MPS, Step)
from ..errors import InputError


#: The largest YAML waypoint file and the most values it may hold (about 180,000
#: waypoints; a CSV is read row by row and has only the plan files' limit).
MAX_WAYPOINT_YAML_BYTES = 16 * 1024 * 1024
MAX_WAYPOINT_YAML_VALUES = 2_000_000
#: Columns of the plain waypoint file; ``hold_s`` may be left out.
WAYPOINT_COLUMNS = ('east_m', 'north_m', 'up_m', 'speed_mps', 'hold_s')


def _rows_to_mission(rows: Sequence[Mapping[str, Any]], source: str) -> Mission:
    if not rows:
        raise fail(source, 'no waypoints')
    steps: List[Step] = []
    for i, row in enumerate(rows, start=1):
        where = f'{source}: waypoint {i}'
        values: Dict[str, float] = {}
        for name in WAYPOINT_COLUMNS:
            raw = row.get(name)
            if raw is None or raw == '':
                if name == 'hold_s':
                    values[name] = 0.0
                    continue
                raise InputError(f'{where}: no {name}')
            try:
                value = float(raw) if not isinstance(raw, bool) else math.nan
            except (TypeError, ValueError):
                value = math.nan
            if not math.isfinite(value):
                raise InputError(f'{where}: {name} {raw!r} is not a number')
            values[name] = value
        check_speed(values['speed_mps'], f'{where}: speed_mps')
        check_hold(values['hold_s'], f'{where}: hold_s')
        check_point(values['east_m'], values['north_m'], values['up_m'], where)
        if i == 1:
            if values['up_m'] <= 0.0:
                raise InputError(f'{where}: up_m {values["up_m"]:g}: the first waypoint '
                                 'must be above home')
            steps.append(Step('takeoff', up_m=values['up_m'], item=0))
        steps.append(Step('fly', values['east_m'], values['north_m'], values['up_m'],
                          speed_mps=values['speed_mps'], item=i))
        if values['hold_s'] > 0.0:
            steps.append(Step('hold', hold_s=values['hold_s'], item=i))
    steps.append(Step('land', item=len(rows)))
    return Mission(tuple(steps), None, 0.0, (), source)


def parse_waypoint_csv(text: str, *, source: str = 'waypoints') -> Mission:
    """Parse a CSV waypoint file with a header of :data:`WAYPOINT_COLUMNS`."""
    # A byte-order mark (spreadsheets write one) and spaces after the commas are not data.
    text = text[1:] if text.startswith('\ufeff') else text
    if text.count('\n') > MAX_MISSION_STEPS:  # before a row is read: the rows, exactly
        check_step_count(sum(1 for line in text.splitlines()[1:] if line.strip()), source,
                         'waypoint rows')
    try:
        reader = csv.reader(io.StringIO(text), skipinitialspace=True)
        header = [name.strip() for name in next(reader, [])]
        twice = sorted({name for name in header if header.count(name) > 1})
        if twice:
            raise InputError(f'{source}: column {twice[0]} twice in the header')
        missing = [c for c in WAYPOINT_COLUMNS[:4] if c not in header]
        if missing:
            raise InputError(f'{source}: no column {missing[0]} in the header (columns: '
                             f'{", ".join(WAYPOINT_COLUMNS)})')
        rows = [row for row in reader if row]  # as csv.DictReader, blank lines are skipped
    except csv.Error as error:
        raise InputError(f'{source}: not CSV ({error})') from None
    fast = _clean_rows_mission(rows, header, source)
    if fast is not None:
        return fast
    # Something is wrong: the row-by-row reading says what, and where.
    return _rows_to_mission([dict(zip(header, row)) for row in rows], source)


def _clean_rows_mission(rows: Sequence[Sequence[str]], header: Sequence[str],
                        source: str) -> Optional[Mission]:
    """
    Return the mission of CSV rows that are all clean, read at array speed; else None.

    Clean: every row has every column of the header, each a finite number within the
    checks of :func:`_rows_to_mission` (``hold_s`` may be absent, not empty). The mission
    is the one :func:`_rows_to_mission` builds (``test_plan_formats`` holds them equal);
    anything else goes that way, which names the first bad row.
    """
    if not rows or any(len(row) != len(header) for row in rows):
        return None
    try:
        table = np.array(rows, dtype=np.float64)
    except ValueError:
        return None
    if table.ndim != 2 or not np.all(np.isfinite(table)):
        return None
    column = {name: table[:, header.index(name)] for name in WAYPOINT_COLUMNS
              if name in header}
    east, north, up, speed = (column[name] for name in WAYPOINT_COLUMNS[:4])
    hold = column.get('hold_s', np.zeros(len(rows)))
    low, high = SPEED_LIMITS_MPS
    height_low, height_high = HEIGHT_LIMITS_M
    if not (np.all((speed >= low) & (speed <= high)) and np.all((hold >= 0.0)
                                                                & (hold <= MAX_HOLD_S))
            and np.all(np.hypot(east, north) <= MAX_DISTANCE_M)
            and np.all((up >= height_low) & (up <= height_high)) and up[0] > 0.0):
        return None
    steps: List[Step] = [Step('takeoff', up_m=float(up[0]), item=0)]
    append = steps.append
    for i, (e, n, u, v, h) in enumerate(zip(east.tolist(), north.tolist(), up.tolist(),
                                            speed.tolist(), hold.tolist()), start=1):
        append(Step('fly', e, n, u, speed_mps=v, item=i))
        if h > 0.0:
            append(Step('hold', hold_s=h, item=i))
    steps.append(Step('land', item=len(rows)))
    return Mission(tuple(steps), None, 0.0, (), source)


def parse_waypoint_yaml(text: str, *, source: str = 'waypoints') -> Mission:
    """
    Parse a YAML waypoint file: ``waypoints:`` a list of mappings of the columns.

    The YAML is read as the parameter files are (:func:`..rosyaml.load`: no aliases), to
    :data:`MAX_WAYPOINT_YAML_BYTES` and :data:`MAX_WAYPOINT_YAML_VALUES`.
    """
    from ..rosyaml import load
    document = load(text, source=source, max_bytes=MAX_WAYPOINT_YAML_BYTES,
                    max_values=MAX_WAYPOINT_YAML_VALUES, kind='YAML waypoint file')
    if not isinstance(document, dict) or not isinstance(document.get('waypoints'), list):
        raise InputError(f'{source}: no waypoints list (a YAML waypoint file has '
                         '"waypoints:" and one mapping per point)')
    rows = document['waypoints']
    if not all(isinstance(row, dict) for row in rows):
        raise InputError(f'{source}: each waypoint must be a mapping of '
                         f'{", ".join(WAYPOINT_COLUMNS)}')
    return _rows_to_mission(rows, source)
