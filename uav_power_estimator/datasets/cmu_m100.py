"""
Convert the CMU DJI Matrice 100 flights to rosbag2 bags, as a real flight stack records.

Rodrigues et al., "In-flight positional and energy use data set of a DJI Matrice 100
quadcopter for small package delivery", Scientific Data 8, 155 (2021); data
doi:10.1184/R1/12683453, CC BY 4.0.

Each flight (``flights/flight_NNN.csv.gz``) becomes one bag with

* ``/mavros/local_position/velocity_local`` (TwistStamped, frame ``map``): the body-frame
  velocity rotated into world ENU by the attitude quaternion (body to world);
* ``/mavros/battery`` (BatteryState): voltage and current in the ROS convention (negative
  while discharging), design capacity of the TB47D pack, other fields NaN (unmeasured);
* ``/mavros/local_position/pose`` (PoseStamped, frame ``map``): the local ENU position of
  the take-off point (the first fix; :mod:`..core.geodesy`), up the height above it,
  with the attitude;
* ``/mavros/global_position/global`` (NavSatFix): latitude, longitude and altitude;
* ``/mavros/imu/data`` (Imu, frame ``base_link``): the body-frame linear acceleration
  (gravity included, the specific force), the body rates and the attitude, written before
  the battery of its row so that the battery sample meets it (``model.thrust_exponent``);
* ``/cmu/airspeed`` (Vector3Stamped): the anemometer's apparent wind in the body frame
  (``wind_speed`` along ``wind_angle``), kept for analysis.

Header stamps are the dataset's time column plus the flight's local start time (taken as
UTC-4, the EDT of the 2019 flights), strictly increasing (rows that go back in time are
dropped and counted). The payload and the flight sheet go into the bag's custom_data.

:func:`reconstruct_plan` writes the QGroundControl plan a planner would have made for the
flight, from what a planner knows before it (see its rule).
"""

import csv
from dataclasses import dataclass
import datetime as dt
import gzip
import math
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from ..core.battery_fit import PackFlight
from ..core.errors import InputError
from ..core.geodesy import enu_from_geodetic, Geodetic, geodetic_from_enu
from ..core.mission.plan import qgc_plan
from ..core.mission.route import turn_points
from ..sources.bags.metadata import BATTERY_ID_KEY, PAYLOAD_KEY, SOC_END_KEY, SOC_START_KEY
from ..sources.bags.writer import (
    battery_state, imu, nav_sat_fix, open_bag_writer, pose_stamped, twist_stamped,
    vector3_stamped)
from ..sources.topics import (
    MAVROS_BATTERY, MAVROS_GLOBAL, MAVROS_IMU, MAVROS_POSE, MAVROS_VELOCITY)

VELOCITY_TOPIC = MAVROS_VELOCITY
BATTERY_TOPIC = MAVROS_BATTERY
POSE_TOPIC = MAVROS_POSE
GLOBAL_TOPIC = MAVROS_GLOBAL
IMU_TOPIC = MAVROS_IMU
AIRSPEED_TOPIC = '/cmu/airspeed'

#: DJI TB47D: 4500 mAh, 22.2 V nominal, 99.9 Wh.
TB47D_CAPACITY_AH = 4.5
TB47D_NOMINAL_V = 22.2
TB47D_ENERGY_WH = 99.9
DOI = '10.1184/R1/12683453'
_LOCAL_UTC_OFFSET_H = -4

COLUMNS = ('time', 'wind_speed', 'wind_angle', 'battery_voltage', 'battery_current',
           'position_x', 'position_y', 'position_z', 'orientation_x', 'orientation_y',
           'orientation_z', 'orientation_w', 'velocity_x', 'velocity_y', 'velocity_z',
           'angular_x', 'angular_y', 'angular_z', 'linear_acceleration_x',
           'linear_acceleration_y', 'linear_acceleration_z')


class DatasetError(InputError):
    """The dataset is missing or malformed; one line naming the file and the field."""


@dataclass(frozen=True)
class FlightInfo:
    """One row of ``flights.csv``."""

    flight: int
    route: str
    date: str
    local_time: str
    cruise_altitude_m: float
    commanded_speed_mps: float
    payload_kg: float
    completed: str
    battery_id: str = ''
    #: The crew's state of charge before and after the flight, fractions (NaN unread).
    battery_level_start: float = math.nan
    battery_level_end: float = math.nan
    #: What was wrong with the row's values and how it was read (:func:`sheet_fraction`).
    corrections: Tuple[str, ...] = ()

    @property
    def start_epoch_s(self) -> float:
        """Return the flight's start as UNIX time (local time taken as UTC-4)."""
        try:
            local = dt.datetime.strptime(f'{self.date} {self.local_time}', '%Y-%m-%d %H:%M')
        except ValueError:
            local = dt.datetime(2019, 1, 1) + dt.timedelta(hours=self.flight)
        utc = local - dt.timedelta(hours=_LOCAL_UTC_OFFSET_H)
        return utc.replace(tzinfo=dt.timezone.utc).timestamp()


def _float(row: Dict[str, str], key: str, where: str) -> float:
    try:
        return float(row[key]) if row.get(key, '') != '' else math.nan
    except ValueError:
        raise DatasetError(f'{where}: column {key}: not a number: {row[key]!r}') from None


def read_flight_sheet(data_dir: Union[str, Path]) -> Dict[int, FlightInfo]:
    """Read ``flights.csv`` into FlightInfo by flight number."""
    path = Path(data_dir) / 'flights.csv'
    try:
        with open(path, newline='', encoding='utf-8') as stream:
            rows = list(csv.DictReader(stream))
    except OSError as error:
        raise DatasetError(f'{path}: cannot read: {error.strerror}') from None
    sheet = {}
    for i, row in enumerate(rows, start=2):
        where = f'{path}:{i}'
        try:
            flight = int(row['flight'])
        except (KeyError, ValueError):
            raise DatasetError(f'{where}: column flight: not an integer') from None
        payload = _float(row, 'payload_g', where)
        corrections: List[str] = []
        levels = [sheet_fraction(_float(row, key, where), f'flight {flight}: {key}',
                                 corrections)
                  for key in ('battery_level_start', 'battery_level_end')]
        sheet[flight] = FlightInfo(
            flight=flight, route=row.get('route', ''), date=row.get('date', ''),
            local_time=row.get('local_time', ''),
            cruise_altitude_m=_float(row, 'cruise_altitude_m', where),
            commanded_speed_mps=_float(row, 'commanded_speed_mps', where),
            payload_kg=(payload / 1000.0) if math.isfinite(payload) else 0.0,
            completed=row.get('completed', ''), battery_id=row.get('battery_id', ''),
            battery_level_start=levels[0], battery_level_end=levels[1],
            corrections=tuple(corrections))
    return sheet


def sheet_fraction(value: float, what: str, corrections: List[str]) -> float:
    """
    Return a state of charge of the flight sheet as a fraction, saying what was corrected.

    The sheet writes fractions; a value above 1 and at most 100 was written as a percentage
    (flight 8's 57 and 32) and is read as one, anything else outside [0, 1] is not read
    (NaN). Each correction is appended to ``corrections``.
    """
    if not math.isfinite(value) or 0.0 <= value <= 1.0:
        return value
    if 1.0 < value <= 100.0:
        corrections.append(f'{what} {value:g} read as {value:g} %')
        return value / 100.0
    corrections.append(f'{what} {value:g} is no state of charge: not read')
    return math.nan


#: Flights 211 to 219 are ground tests (no propellers, or at idle): no flight to score.
GROUND_TESTS = range(211, 220)
#: The routes the fitting flights fly (flights of other routes are all for evaluation).
SEEN_ROUTES = ('5', 'Hover Test')


def is_evaluation(flight: int, route: str) -> bool:
    """
    Return whether a flight is for evaluation: the split rule of every benchmark.

    A flight is for evaluation when its number is a multiple of 5 (spread over every
    date and condition of the campaign), or when it flew a route other than route 5 and
    the hover tests (routes the fit never sees); all others are for fitting.
    """
    return flight % 5 == 0 or route not in SEEN_ROUTES


def flight_path(data_dir: Union[str, Path], flight: int) -> Path:
    """Return the CSV of one flight."""
    return Path(data_dir) / 'flights' / f'flight_{flight:03d}.csv.gz'


def available_flights(data_dir: Union[str, Path]) -> List[int]:
    """Return the numbers of the flights present, sorted."""
    folder = Path(data_dir) / 'flights'
    numbers = []
    for path in folder.glob('flight_*.csv.gz'):
        try:
            numbers.append(int(path.name[7:10]))
        except ValueError:
            continue
    return sorted(numbers)


def read_rows(path: Union[str, Path]) -> Dict[str, np.ndarray]:
    """Read one flight's columns as float arrays (NaN for empty cells)."""
    path = Path(path)
    try:
        with gzip.open(path, 'rt', newline='', encoding='utf-8') as stream:
            reader = csv.reader(stream)
            header = next(reader)
            missing = [c for c in COLUMNS if c not in header]
            if missing:
                raise DatasetError(f'{path}: missing column {missing[0]}')
            index = [header.index(c) for c in COLUMNS]
            data = []
            for line, row in enumerate(reader, start=2):
                try:
                    data.append([float(row[i]) if row[i] != '' else math.nan for i in index])
                except (ValueError, IndexError):
                    raise DatasetError(f'{path}:{line}: malformed row') from None
    except (OSError, EOFError, gzip.BadGzipFile, StopIteration) as error:
        if isinstance(error, DatasetError):
            raise
        raise DatasetError(f'{path}: cannot read: {error}') from None
    array = np.asarray(data, dtype=np.float64).reshape(-1, len(COLUMNS))
    return {name: array[:, i] for i, name in enumerate(COLUMNS)}


def rotate_body_to_world(qx: np.ndarray, qy: np.ndarray, qz: np.ndarray, qw: np.ndarray,
                         vx: np.ndarray, vy: np.ndarray, vz: np.ndarray
                         ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotate body vectors into the world frame by unit quaternions (body to world)."""
    norm = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    x, y, z, w = qx / norm, qy / norm, qz / norm, qw / norm
    # v' = v + 2 w (q x v) + 2 q x (q x v)
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (vx + w * tx + (y * tz - z * ty), vy + w * ty + (z * tx - x * tz),
            vz + w * tz + (x * ty - y * tx))


@dataclass(frozen=True)
class ConvertedFlight:
    """What converting one flight did."""

    flight: int
    path: Path
    messages: int
    dropped_rows: int
    payload_kg: float


def cmu_messages(columns: Dict[str, np.ndarray], start_epoch_s: float
                 ) -> Tuple[Iterator[Tuple[str, str, int, object]], int]:
    """Return the flight's messages in log order, and the number of rows dropped."""
    t = columns['time']
    keep = np.isfinite(t)
    for name in ('battery_voltage', 'battery_current', 'velocity_x', 'velocity_y',
                 'velocity_z', 'orientation_w'):
        keep &= np.isfinite(columns[name])
    # Strictly increasing stamps: drop any row not later than the last kept one.
    last = -math.inf
    for i in np.flatnonzero(keep):
        if t[i] <= last:
            keep[i] = False
        else:
            last = t[i]
    dropped = int(np.count_nonzero(~keep))
    c = {name: values[keep] for name, values in columns.items()}
    east, north, up = rotate_body_to_world(c['orientation_x'], c['orientation_y'],
                                           c['orientation_z'], c['orientation_w'],
                                           c['velocity_x'], c['velocity_y'], c['velocity_z'])
    home = take_off_point(c)
    px, py, pz = (np.asarray(a) for a in enu_from_geodetic(
        c['position_y'], c['position_x'], c['position_z'], home))
    fixed = np.isfinite(c['position_x']) & np.isfinite(c['position_y'])
    angle = np.radians(c['wind_angle'])
    accelerated = np.isfinite(c['linear_acceleration_x']) & np.isfinite(
        c['linear_acceleration_y']) & np.isfinite(c['linear_acceleration_z'])

    def generate() -> Iterator[Tuple[str, str, int, object]]:
        for i in range(c['time'].size):
            stamp = start_epoch_s + float(c['time'][i])
            log_ns = int(round(stamp * 1e9))
            yield (VELOCITY_TOPIC, 'geometry_msgs/msg/TwistStamped', log_ns,
                   twist_stamped(stamp, east[i], north[i], up[i], frame_id='map'))
            orientation = (c['orientation_x'][i], c['orientation_y'][i],
                           c['orientation_z'][i], c['orientation_w'][i])
            if accelerated[i]:
                yield (IMU_TOPIC, 'sensor_msgs/msg/Imu', log_ns + 500, imu(
                    stamp, (c['linear_acceleration_x'][i], c['linear_acceleration_y'][i],
                            c['linear_acceleration_z'][i]), orientation=orientation,
                    angular_velocity=(c['angular_x'][i], c['angular_y'][i],
                                      c['angular_z'][i])))
            yield (BATTERY_TOPIC, 'sensor_msgs/msg/BatteryState', log_ns + 1000,
                   battery_state(stamp, c['battery_voltage'][i], -c['battery_current'][i],
                                 design_capacity=TB47D_CAPACITY_AH, frame_id='battery'))
            yield (POSE_TOPIC, 'geometry_msgs/msg/PoseStamped', log_ns + 2000,
                   pose_stamped(stamp, px[i], py[i], pz[i], orientation=orientation,
                                frame_id='map'))
            if fixed[i]:
                yield (GLOBAL_TOPIC, 'sensor_msgs/msg/NavSatFix', log_ns + 2500,
                       nav_sat_fix(stamp, c['position_y'][i], c['position_x'][i],
                                   c['position_z'][i]))
            speed = c['wind_speed'][i]
            if math.isfinite(speed) and math.isfinite(angle[i]):
                yield (AIRSPEED_TOPIC, 'geometry_msgs/msg/Vector3Stamped', log_ns + 3000,
                       vector3_stamped(stamp, speed * math.cos(angle[i]),
                                       speed * math.sin(angle[i]), 0.0,
                                       frame_id='base_link'))
    return generate(), dropped


def take_off_point(columns: Dict[str, np.ndarray]) -> Geodetic:
    """Return the first fix of a flight (on the ground, before take-off): its home."""
    fixed = np.flatnonzero(np.isfinite(columns['position_x'])
                           & np.isfinite(columns['position_y'])
                           & np.isfinite(columns['position_z']))
    if not fixed.size:
        return Geodetic(0.0, 0.0, 0.0)
    i = int(fixed[0])
    return Geodetic(float(columns['position_y'][i]), float(columns['position_x'][i]),
                    float(columns['position_z'][i]))


#: The route's simplification keeps the track within this distance, m.
ROUTE_TOLERANCE_M = 10.0
#: Turn points closer than this to home, or to the point before, are dropped, m.
MIN_TURN_SPACING_M = 15.0


def reconstruct_plan(columns: Dict[str, np.ndarray], info: FlightInfo) -> Dict[str, object]:
    """
    Return the QGroundControl plan of a flight, by what a planner knows before it.

    The rule: home is the take-off point (the first fix); the altitude is the flight
    sheet's cruise altitude and the speed its commanded speed. The route's turn points
    come from the flown horizontal track above half the cruise altitude, simplified by
    Ramer-Douglas-Peucker within :data:`ROUTE_TOLERANCE_M`; those within
    :data:`MIN_TURN_SPACING_M` of home or of the turn point before are dropped. The plan
    takes off at home, flies the turn points and back to home at the cruise altitude,
    and lands. Only positions are used: never the flight's timing or power.

    :raises DatasetError: when the flight has no fix or no cruise altitude.
    """
    home = take_off_point(columns)
    altitude = info.cruise_altitude_m
    speed = info.commanded_speed_mps
    if not (math.isfinite(altitude) and altitude > 0.0):
        raise DatasetError(f'flight {info.flight}: no cruise altitude in the flight sheet')
    if not (math.isfinite(speed) and speed > 0.0):
        raise DatasetError(f'flight {info.flight}: no commanded speed in the flight sheet')
    east, north, up = (np.asarray(a) for a in enu_from_geodetic(
        columns['position_y'], columns['position_x'], columns['position_z'], home))
    cruise = np.isfinite(east) & np.isfinite(north) & (up > 0.5 * altitude)
    points = []
    if np.count_nonzero(cruise) >= 2:
        x, y = east[cruise], north[cruise]
        last = (0.0, 0.0)
        for i in turn_points(x, y, tolerance_m=ROUTE_TOLERANCE_M):
            point = (float(x[i]), float(y[i]))
            if math.hypot(*point) < MIN_TURN_SPACING_M or \
                    math.hypot(point[0] - last[0], point[1] - last[1]) < MIN_TURN_SPACING_M:
                continue
            points.append(geodetic_from_enu(point[0], point[1], 0.0, home))
            last = point
    points.append(home)
    return qgc_plan(home, points, altitude_m=altitude, speed_mps=speed)


def convert_flight(data_dir: Union[str, Path], flight: int, out: Union[str, Path], *,
                   sheet: Optional[Dict[int, FlightInfo]] = None,
                   storage: str = 'mcap') -> ConvertedFlight:
    """Convert one flight to a bag at ``out`` (written atomically)."""
    sheet = sheet if sheet is not None else read_flight_sheet(data_dir)
    info = sheet.get(flight)
    if info is None:
        raise DatasetError(f'{Path(data_dir) / "flights.csv"}: no row for flight {flight}')
    columns = read_rows(flight_path(data_dir, flight))
    messages, dropped = cmu_messages(columns, info.start_epoch_s)
    count = 0
    custom = {PAYLOAD_KEY: repr(info.payload_kg), 'flight': str(flight),
              'route': info.route, 'commanded_speed_mps': repr(info.commanded_speed_mps),
              'cruise_altitude_m': repr(info.cruise_altitude_m),
              'source': f'CMU DJI Matrice 100 data set, doi:{DOI}, CC BY 4.0'}
    if info.battery_id:
        custom[BATTERY_ID_KEY] = info.battery_id
    for key, level in ((SOC_START_KEY, info.battery_level_start),
                       (SOC_END_KEY, info.battery_level_end)):
        if math.isfinite(level):
            custom[key] = repr(level)
    with open_bag_writer(out, storage=storage, custom_data=custom) as bag:
        for topic, msgtype, log_ns, message in messages:
            bag.write(topic, msgtype, log_ns, message)
            count += 1
    return ConvertedFlight(flight, Path(out), count, dropped, info.payload_kg)


def convert_flights(data_dir: Union[str, Path], out_dir: Union[str, Path],
                    flights: Optional[Sequence[int]] = None, *, storage: str = 'mcap',
                    sheet: Optional[Dict[int, FlightInfo]] = None) -> List[ConvertedFlight]:
    """Convert several flights into ``out_dir/flight_NNN`` bags (``sheet``: read if None)."""
    sheet = sheet if sheet is not None else read_flight_sheet(data_dir)
    numbers = list(flights) if flights else available_flights(data_dir)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [convert_flight(data_dir, n, out_dir / f'flight_{n:03d}', sheet=sheet,
                           storage=storage) for n in numbers]


def pack_flight(columns: Dict[str, np.ndarray], info: FlightInfo) -> PackFlight:
    """Return a flight's battery record for the circuit's fit (:mod:`..core.battery_fit`)."""
    keep = (np.isfinite(columns['time']) & np.isfinite(columns['battery_voltage'])
            & np.isfinite(columns['battery_current']))
    return PackFlight(time_s=columns['time'][keep], voltage_v=columns['battery_voltage'][keep],
                      current_a=columns['battery_current'][keep],
                      soc_start=info.battery_level_start, soc_end=info.battery_level_end,
                      pack=info.battery_id, day=info.date)
