"""
Mission plans in: QGroundControl ``.plan`` files and plain waypoint files, to a Mission.

A :class:`Mission` is what a multirotor autopilot flies, in the local east-north-up
frame of home (:mod:`..geodesy`): a vertical take-off, then a sequence of flights to
points, holds, and an ending (a landing where it is, or a return home and a landing).

QGroundControl plans (JSON, ``fileType`` ``Plan``, mission version 2) are read as PX4
and ArduPilot fly them:

- ``plannedHomePosition`` is home; ``hoverSpeed`` the multirotor's default speed;
- take-off (22): a vertical climb at home to its altitude;
- waypoint (16): a flight to its position, then a hold of param1 seconds;
- change speed (178): param1 0 or 1 (air or ground speed) sets the horizontal speed of
  the legs that follow, 2 the climb speed, 3 the descent speed; param2 is the speed;
- loiter time (19): a flight to its position (or none when it has no coordinates), then a
  hold of param1 seconds;
- land (21): a flight to its position (when given) and a landing; return to launch (20):
  a flight home and a landing. Items after either are passed over and listed;
- survey and corridor-scan complex items: their flattened
  ``TransectStyleComplexItem.Items``, read as simple items;
- altitudes relative to home (frame 3, and its integer twin 6) or above mean sea level
  (frame 0, and 5);
- non-navigation commands (camera, gimbal, servo, region of interest, ...) are passed
  over and listed; any other command is an error naming the item's index and command.

A plan that does not land ends with a return to launch, as a planner would add one, and
the mission says so in its notes.

The plain waypoint file (CSV with a header, or YAML with a ``waypoints`` list) has the
columns ``east_m``, ``north_m``, ``up_m`` (from home, m), ``speed_mps`` (horizontal speed
of the leg to the point) and optionally ``hold_s``: the vehicle takes off vertically at
home to the first point's height, flies the points in order, holding at each, and lands
below the last one.
"""

import csv
from dataclasses import dataclass, field, replace
import io
import json
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from ..errors import InputError
from ..geodesy import enu_from_geodetic, Geodetic

#: Files larger than this are refused before parsing (a plan of 100,000 items is smaller).
MAX_PLAN_BYTES = 64 * 1024 * 1024

TAKEOFF, WAYPOINT, LOITER_TIME, LAND, RETURN_TO_LAUNCH, CHANGE_SPEED = 22, 16, 19, 21, 20, 178

#: Commands that do not move the vehicle, passed over and listed, by kind.
NON_NAVIGATION = {
    115: 'yaw', 189: 'landing marker', 195: 'region of interest', 196: 'region of interest',
    197: 'region of interest', 201: 'region of interest', 181: 'relay', 182: 'relay',
    183: 'servo', 184: 'servo', 200: 'camera', 202: 'camera', 203: 'camera', 206: 'camera',
    214: 'camera', 530: 'camera', 531: 'camera', 532: 'camera', 2000: 'camera',
    2001: 'camera', 2003: 'camera', 2004: 'camera', 2005: 'camera', 2010: 'camera',
    2500: 'camera', 2501: 'camera', 2502: 'camera', 2503: 'camera', 204: 'gimbal',
    205: 'gimbal', 1000: 'gimbal', 1001: 'gimbal', 211: 'gripper', 3000: 'winch',
}
#: Plausible limits: a speed in m/s, a hold in s, a height above home and a distance from
#: home in m. A value beyond them is refused in one line (it would make the flight endless).
SPEED_LIMITS_MPS = (0.01, 1000.0)
MAX_HOLD_S = 1.0e6
HEIGHT_LIMITS_M = (-1.0e4, 1.0e5)
MAX_DISTANCE_M = 1.0e7


def _check_speed(speed: float, what: str) -> None:
    low, high = SPEED_LIMITS_MPS
    if not (math.isfinite(speed) and speed > 0.0):
        raise InputError(f'{what} {speed!r}: a speed must be a number above 0')
    if not low <= speed <= high:
        raise InputError(f'{what} {speed:g} m/s: outside {low:g} to {high:g} m/s')


def _check_point(east: float, north: float, up: float, what: str) -> None:
    if not (math.isfinite(east) and math.isfinite(north)
            and math.hypot(east, north) <= MAX_DISTANCE_M):
        raise InputError(f'{what}: more than {MAX_DISTANCE_M:g} m from home')
    low, high = HEIGHT_LIMITS_M
    if not (math.isfinite(up) and low <= up <= high):
        raise InputError(f'{what}: a height of {up:g} m above home, outside {low:g} to '
                         f'{high:g} m')


def _check_hold(hold: float, what: str) -> None:
    if not (math.isfinite(hold) and 0.0 <= hold <= MAX_HOLD_S):
        raise InputError(f'{what}: a hold of {hold:g} s (0 to {MAX_HOLD_S:g} s)')


#: Altitude frames: relative to home, or above mean sea level.
RELATIVE_FRAMES = (3, 6)
AMSL_FRAMES = (0, 5)


@dataclass(frozen=True)
class Step:
    """
    One action of a mission, in the local frame of home (east, north, up in m).

    :ivar kind: ``takeoff`` (climb at home to ``up_m``), ``fly`` (a straight leg to the
        point), ``hold`` (stay ``hold_s`` seconds), ``land`` (descend where the vehicle
        is, to the ground) or ``home`` (fly home at the height it has, then land).
    :ivar east_m: the point's east, for ``fly``.
    :ivar north_m: the point's north, for ``fly``.
    :ivar up_m: the point's height above home, for ``takeoff`` and ``fly``.
    :ivar speed_mps: commanded horizontal speed of a ``fly`` leg (0 for the default).
    :ivar climb_mps: commanded climb speed for this step (0 for the airframe's).
    :ivar descent_mps: commanded descent speed for this step (0 for the airframe's).
    :ivar hold_s: the duration of a ``hold``.
    :ivar item: the plan item (or file row) it comes from, for messages and per-leg tables.
    """

    kind: str
    east_m: float = 0.0
    north_m: float = 0.0
    up_m: float = 0.0
    speed_mps: float = 0.0
    climb_mps: float = 0.0
    descent_mps: float = 0.0
    hold_s: float = 0.0
    item: int = -1


@dataclass(frozen=True)
class Mission:
    """
    A mission: the steps a multirotor flies from take-off to touchdown.

    :ivar steps: the steps, a ``takeoff`` first and a ``land`` or ``home`` last.
    :ivar home: home's geodetic position, when the plan gives one.
    :ivar default_speed_mps: the plan's default horizontal speed (0: the airframe's).
    :ivar notes: items passed over, and assumptions, one line each.
    :ivar source: the file it was read from.
    :ivar home_east_m: where home is in the frame of the steps (0 but for a plan moved to
        another origin), east.
    :ivar home_north_m: the same, north.
    """

    steps: Tuple[Step, ...]
    home: Optional[Geodetic] = None
    default_speed_mps: float = 0.0
    notes: Tuple[str, ...] = field(default_factory=tuple)
    source: str = ''
    home_east_m: float = 0.0
    home_north_m: float = 0.0

    def shifted(self, east_m: float, north_m: float) -> 'Mission':
        """Return the mission with its horizontal positions (home too) moved."""
        steps = tuple(replace(step, east_m=step.east_m + east_m,
                              north_m=step.north_m + north_m) if step.kind == 'fly'
                      else step for step in self.steps)
        return replace(self, steps=steps, home_east_m=self.home_east_m + east_m,
                       home_north_m=self.home_north_m + north_m)


def path_mission(points: Sequence[Tuple[float, float, float]], *, source: str = 'path'
                 ) -> Mission:
    """
    Return the mission of a mission manager's remaining path: fly to each point, land.

    The points are local (east, north, up) positions of home; the vehicle flies them at
    the default speed from where it is and lands below the last one.
    """
    if not points:
        raise InputError(f'{source}: an empty path')
    steps = [Step('fly', float(e), float(n), float(u), item=i)
             for i, (e, n, u) in enumerate(points)]
    steps.append(Step('land', item=len(points)))
    return Mission(tuple(steps), None, 0.0, (), source)


def _fail(where: str, what: str) -> InputError:
    return InputError(f'{where}: {what}')


def _number(value: Any) -> float:
    """Return a JSON value as float; null and non-numbers as NaN."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return math.nan
    return float(value)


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


def read_mission(path: Union[str, Path]) -> Mission:
    """
    Read a QGroundControl ``.plan`` or a plain waypoint file (``.csv``, ``.yaml``).

    The format is told by the content: JSON is a plan; otherwise YAML with a
    ``waypoints`` list, or CSV with a header.

    :raises InputError: one line naming the file and what is wrong.
    """
    text = _read_text(path)
    stripped = text.lstrip()
    if Path(path).suffix.lower() == '.plan' or stripped.startswith('{'):
        return parse_qgc_plan(text, source=str(path))
    if Path(path).suffix.lower() == '.csv':
        return parse_waypoint_csv(text, source=str(path))
    return parse_waypoint_yaml(text, source=str(path))


def parse_qgc_plan(text: str, *, source: str = 'plan') -> Mission:
    """Parse the JSON text of a QGroundControl plan (see the module's rules)."""
    try:
        document = json.loads(text)
    except (ValueError, RecursionError) as error:
        raise _fail(source, f'not JSON ({" ".join(str(error).split())})') from None
    if not isinstance(document, dict):
        raise _fail(source, 'not a QGroundControl plan (the top level is not an object)')
    if document.get('fileType') != 'Plan':
        raise _fail(source, f'fileType is {document.get("fileType")!r}, not \'Plan\'')
    mission = document.get('mission')
    if not isinstance(mission, dict):
        raise _fail(source, 'no mission object')
    version = mission.get('version')
    if version != 2:
        raise _fail(source, f'mission version {version!r}: only version 2 is read')
    items = mission.get('items')
    if not isinstance(items, list) or not items:
        raise _fail(source, 'the mission has no items')
    home = _home(mission.get('plannedHomePosition'), source)
    hover_speed = _number(mission.get('hoverSpeed', math.nan))
    if 'hoverSpeed' in mission:
        _check_speed(hover_speed, f'{source}: hoverSpeed')
    flat: List[Tuple[str, Mapping[str, Any]]] = []
    for index, item in enumerate(items):
        where = f'item {index}'
        if not isinstance(item, dict):
            raise _fail(source, f'{where} is not an object')
        if item.get('type') == 'ComplexItem':
            flat.extend(_complex_items(item, where, source))
        elif item.get('type') == 'SimpleItem':
            flat.append((where, item))
        else:
            raise _fail(source, f'{where}: unknown item type {item.get("type")!r}')
    return _mission_of(flat, home, hover_speed if math.isfinite(hover_speed) else 0.0,
                       source)


def _home(value: Any, source: str) -> Geodetic:
    if not (isinstance(value, list) and len(value) >= 3):
        raise _fail(source, 'plannedHomePosition is not [latitude, longitude, altitude]')
    lat, lon, alt = (_number(v) for v in value[:3])
    if not (math.isfinite(lat) and math.isfinite(lon) and -90.0 <= lat <= 90.0
            and -180.0 <= lon <= 180.0):
        raise _fail(source, f'plannedHomePosition {value!r} is not a position')
    return Geodetic(lat, lon, alt if math.isfinite(alt) else 0.0)


def _complex_items(item: Mapping[str, Any], where: str, source: str
                   ) -> List[Tuple[str, Mapping[str, Any]]]:
    kind = item.get('complexItemType')
    transect = item.get('TransectStyleComplexItem')
    if kind not in ('survey', 'CorridorScan') or not isinstance(transect, dict):
        raise _fail(source, f'{where}: complex item {kind!r} is not supported (survey and '
                    'corridor scan are)')
    inner = transect.get('Items')
    if not isinstance(inner, list) or not inner:
        raise _fail(source, f'{where}: {kind} has no flattened TransectStyleComplexItem.Items')
    out: List[Tuple[str, Mapping[str, Any]]] = []
    for j, sub in enumerate(inner):
        if not isinstance(sub, dict) or sub.get('type') != 'SimpleItem':
            raise _fail(source, f'{where}.{j}: not a simple item')
        out.append((f'{where}.{j}', sub))
    return out


def _params(item: Mapping[str, Any], where: str, source: str) -> List[float]:
    params = item.get('params')
    if not isinstance(params, list) or len(params) != 7:
        raise _fail(source, f'{where}: params is not a list of 7 values')
    return [_number(p) for p in params]


class _Builder:
    """Turns plan items into steps, keeping the position and speeds the vehicle has."""

    def __init__(self, home: Optional[Geodetic], source: str) -> None:
        self.home = home
        self.source = source
        self.steps: List[Step] = []
        self.notes: List[str] = []
        self.speed = 0.0
        self.climb = 0.0
        self.descent = 0.0
        self.airborne = False
        self.ended = False

    def position(self, params: Sequence[float], frame: int, where: str, *,
                 required: bool) -> Optional[Tuple[float, float, float]]:
        lat, lon, alt = params[4], params[5], params[6]
        if not (math.isfinite(lat) and math.isfinite(lon)) or (lat == 0.0 and lon == 0.0):
            if required:
                raise _fail(self.source, f'{where}: a waypoint without coordinates')
            return None
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            raise _fail(self.source, f'{where}: latitude {lat} or longitude {lon} out of '
                        'range')
        if not math.isfinite(alt):
            raise _fail(self.source, f'{where}: a waypoint without an altitude')
        up = self.altitude(alt, frame, where)
        if self.home is None:
            raise _fail(self.source, f'{where}: geodetic waypoints need a home position')
        east, north, _ = enu_from_geodetic(lat, lon, 0.0, self.home)
        _check_point(float(east), float(north), up, f'{self.source}: {where}')
        return float(east), float(north), up

    def altitude(self, altitude: float, frame: int, where: str) -> float:
        if frame in RELATIVE_FRAMES:
            return altitude
        if frame in AMSL_FRAMES:
            if self.home is None:
                raise _fail(self.source, f'{where}: an AMSL altitude needs a home position')
            return altitude - self.home.altitude_m
        raise _fail(self.source, f'{where}: altitude frame {frame} is not supported '
                    '(3: relative to home, 0: above mean sea level)')

    def add(self, where: str, item: Mapping[str, Any], index: int) -> None:
        command = item.get('command')
        if not isinstance(command, int) or isinstance(command, bool):
            raise _fail(self.source, f'{where}: command {command!r} is not an integer')
        if self.ended:
            self.notes.append(f'{where}: command {command} after the landing, passed over')
            return
        if command in NON_NAVIGATION:
            self.notes.append(f'{where}: command {command} ({NON_NAVIGATION[command]}), '
                              'passed over')
            return
        frame = item.get('frame', 3)
        frame = frame if isinstance(frame, int) and not isinstance(frame, bool) else -1
        params = _params(item, where, self.source)
        if command == CHANGE_SPEED:
            self.change_speed(params, where)
        elif command == TAKEOFF:
            if not math.isfinite(params[6]):
                raise _fail(self.source, f'{where}: a take-off without an altitude')
            self.take_off(self.altitude(params[6], frame, where), index, where)
        elif command in (WAYPOINT, LOITER_TIME):
            point = self.position(params, frame, where, required=command == WAYPOINT)
            if point is not None:
                self.fly(point, index, where)
            hold = params[0] if math.isfinite(params[0]) else 0.0
            _check_hold(hold, f'{self.source}: {where}')
            if hold > 0.0:
                self.steps.append(Step('hold', hold_s=hold, item=index))
        elif command == LAND:
            point = self.position(params, frame, where, required=False)
            if point is not None:
                self.fly((point[0], point[1], self.height()), index, where)
            self.steps.append(Step('land', descent_mps=self.descent, item=index))
            self.ended = True
        elif command == RETURN_TO_LAUNCH:
            self.steps.append(Step('home', speed_mps=self.speed, descent_mps=self.descent,
                                   item=index))
            self.ended = True
        else:
            raise _fail(self.source, f'{where}: command {command} is not supported (a '
                        'navigation command this reader does not fly)')

    def change_speed(self, params: Sequence[float], where: str) -> None:
        kind, speed = params[0], params[1]
        _check_speed(speed, f'{self.source}: {where}: change speed to')
        if kind in (0.0, 1.0) or not math.isfinite(kind):
            self.speed = speed
        elif kind == 2.0:
            self.climb = speed
        elif kind == 3.0:
            self.descent = speed
        else:
            raise _fail(self.source, f'{where}: change speed of type {kind:g} (0 to 3 are '
                        'defined)')

    def height(self) -> float:
        for step in reversed(self.steps):
            if step.kind in ('takeoff', 'fly'):
                return step.up_m
        return 0.0

    def take_off(self, up: float, index: int, where: str) -> None:
        if up <= 0.0:
            raise _fail(self.source, f'{where}: a take-off to {up:g} m above home')
        _check_point(0.0, 0.0, up, f'{self.source}: {where}')
        self.steps.append(Step('takeoff', up_m=up, climb_mps=self.climb, item=index))
        self.airborne = True

    def fly(self, point: Tuple[float, float, float], index: int, where: str) -> None:
        if not self.airborne:
            self.take_off(point[2], index, where)
        self.steps.append(Step('fly', *point, speed_mps=self.speed, climb_mps=self.climb,
                               descent_mps=self.descent, item=index))

    def finish(self, default_speed: float, home: Optional[Geodetic]) -> Mission:
        if not self.airborne:
            raise _fail(self.source, 'the mission never takes off (no take-off and no '
                        'waypoint)')
        if not self.ended:
            self.notes.append('the plan does not land: a return to launch is assumed')
            self.steps.append(Step('home', speed_mps=self.speed, descent_mps=self.descent))
        return Mission(tuple(self.steps), home, default_speed, tuple(self.notes),
                       self.source)


def _mission_of(items: Sequence[Tuple[str, Mapping[str, Any]]], home: Optional[Geodetic],
                default_speed: float, source: str) -> Mission:
    builder = _Builder(home, source)
    for index, (where, item) in enumerate(items):
        builder.add(where, item, index)
    return builder.finish(default_speed, home)


#: Columns of the plain waypoint file; ``hold_s`` may be left out.
WAYPOINT_COLUMNS = ('east_m', 'north_m', 'up_m', 'speed_mps', 'hold_s')


def _rows_to_mission(rows: Sequence[Mapping[str, Any]], source: str) -> Mission:
    if not rows:
        raise _fail(source, 'no waypoints')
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
        _check_speed(values['speed_mps'], f'{where}: speed_mps')
        _check_hold(values['hold_s'], f'{where}: hold_s')
        _check_point(values['east_m'], values['north_m'], values['up_m'], where)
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
    try:
        reader = csv.DictReader(io.StringIO(text))
        header = reader.fieldnames or []
        missing = [c for c in WAYPOINT_COLUMNS[:4] if c not in header]
        if missing:
            raise InputError(f'{source}: no column {missing[0]} in the header (columns: '
                             f'{", ".join(WAYPOINT_COLUMNS)})')
        rows = list(reader)
    except csv.Error as error:
        raise InputError(f'{source}: not CSV ({error})') from None
    return _rows_to_mission(rows, source)


def parse_waypoint_yaml(text: str, *, source: str = 'waypoints') -> Mission:
    """
    Parse a YAML waypoint file: ``waypoints:`` a list of mappings of the columns.

    The YAML is read as the parameter files are (:func:`..rosyaml.load`: bounded, no
    aliases).
    """
    from ..rosyaml import load
    document = load(text, source=source)
    if not isinstance(document, dict) or not isinstance(document.get('waypoints'), list):
        raise InputError(f'{source}: no waypoints list (a YAML waypoint file has '
                         '"waypoints:" and one mapping per point)')
    rows = document['waypoints']
    if not all(isinstance(row, dict) for row in rows):
        raise InputError(f'{source}: each waypoint must be a mapping of '
                         f'{", ".join(WAYPOINT_COLUMNS)}')
    return _rows_to_mission(rows, source)


def qgc_plan(home: Geodetic, points: Sequence[Geodetic], *, altitude_m: float,
             speed_mps: float, land: bool = True) -> Dict[str, Any]:
    """
    Return a QGroundControl plan (JSON-ready) that flies ``points`` at one altitude.

    A take-off at home to ``altitude_m`` above home, a change of speed to ``speed_mps``,
    a waypoint at each point (frame 3, relative to home), and a landing where the last
    point is (or a return to launch when ``land`` is False). Every item is one QGC would
    write: a mission version 2 with ``hoverSpeed`` the speed.
    """
    items: List[Dict[str, Any]] = []

    def simple(command: int, params: List[Any], frame: int = 3) -> None:
        items.append({'AMSLAltAboveTerrain': None, 'Altitude': params[6],
                      'AltitudeMode': 1, 'autoContinue': True, 'command': command,
                      'doJumpId': len(items) + 1, 'frame': frame, 'params': params,
                      'type': 'SimpleItem'})

    simple(TAKEOFF, [0, 0, 0, None, home.latitude_deg, home.longitude_deg, altitude_m])
    simple(CHANGE_SPEED, [1, speed_mps, -1, 0, 0, 0, 0], frame=2)
    for point in points:
        simple(WAYPOINT, [0, 0, 0, None, point.latitude_deg, point.longitude_deg,
                          altitude_m])
    if land:
        last = points[-1] if points else home
        simple(LAND, [0, 0, 0, None, last.latitude_deg, last.longitude_deg, 0])
    else:
        simple(RETURN_TO_LAUNCH, [0, 0, 0, 0, 0, 0, 0], frame=2)
    return {'fileType': 'Plan', 'geoFence': {'circles': [], 'polygons': [], 'version': 2},
            'groundStation': 'QGroundControl',
            'mission': {'cruiseSpeed': 15, 'firmwareType': 12, 'globalPlanAltitudeMode': 1,
                        'hoverSpeed': speed_mps, 'items': items,
                        'plannedHomePosition': [home.latitude_deg, home.longitude_deg,
                                                home.altitude_m],
                        'vehicleType': 2, 'version': 2},
            'rallyPoints': {'points': [], 'version': 2}, 'version': 1}
