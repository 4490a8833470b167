"""
What a flight's report page shows, as arrays: the replay's outputs, the track, the phases.

The series are what a user receives: the replay's CSV (``uav-power replay``'s code, the
node's estimator), so the page shows the time and range left as the node would have said
them. Beside them:

- **what the flight really had left**: the usable energy over the power measured in the
  next :data:`HORIZON_S` (the rate the benchmarks score the published one against);
- **the phases**: each battery row in the air (measured power above half the prediction)
  is a climb (vertical speed above :data:`VERTICAL_MPS`), a descent (below minus that),
  cruise (horizontal speed above :data:`CRUISE_MPS`) or hover; the first run is the
  take-off when it climbs, the last the landing when it descends; the rest is ground;
- **the energy by phase**: the measured power integrated over each phase's rows, with its
  distance (horizontal speed x time) and duration;
- **the track**: the pose (local east, north, up of home) with the measured power there;
- **the battery**: its voltage, and under the cutoff rule the pack's columns.
"""

from dataclasses import dataclass, field
import math
from pathlib import Path
import tempfile
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from .replay import replay_bag
from ..core.airborne import AIRBORNE_FRACTION_OF_PREDICTION
from ..core.atomic import scratch_outputs
from ..core.config import ModelConfig
from ..core.integrals import cumulative_integral
from ..core.mission.plan import Mission
from ..sources.bags.reader import find_topics, iter_samples, open_bag
from ..sources.logs import is_flight_log, read_log
from ..sources.topics import TopicNames

FloatArray = NDArray[np.float64]
#: The horizon of "what the flight really had left", s.
HORIZON_S = 60.0
#: A vertical speed beyond this is a climb or a descent, m/s.
VERTICAL_MPS = 0.5
#: A horizontal speed beyond this (and level) is cruise, m/s.
CRUISE_MPS = 1.0
#: The phases, in the order the page lists them.
PHASES = ('take-off', 'climb', 'cruise', 'hover', 'descent', 'landing', 'ground')


@dataclass
class FlightReport:
    """
    One flight's series for its page.

    :ivar path: the flight.
    :ivar columns: the replay's CSV columns by name (NaN where empty).
    :ivar phase: each row's phase (an index into :data:`PHASES`).
    :ivar track: the pose's (time, east, north, up), or empty arrays.
    :ivar voltage: the battery's (time, voltage).
    :ivar actual_time_left_s: usable energy over the next :data:`HORIZON_S`'s measured
        power, per row (NaN where either is unknown).
    :ivar energy_j: the measured energy drawn from the first row to each row (:func:`drawn_j`).
    :ivar phases: per phase: ``energy_wh``, ``distance_m``, ``duration_s``.
    :ivar cutoff_v: the pack's cutoff voltage under the cutoff rule, else NaN.
    :ivar legs: with a mission, per leg of ``plan``'s table: ``leg`` (from 1), ``kind``,
        ``item``, the plan's ``planned_wh`` and ``planned_s``, and the ``flown_wh`` and
        ``flown_s`` measured while the node said it flew that leg (:func:`leg_energies`).
    """

    path: Path
    columns: Dict[str, FloatArray]
    phase: NDArray[np.int_]
    track: Tuple[FloatArray, FloatArray, FloatArray, FloatArray]
    voltage: Tuple[FloatArray, FloatArray]
    actual_time_left_s: FloatArray
    energy_j: FloatArray
    phases: Dict[str, Dict[str, float]] = field(default_factory=dict)
    cutoff_v: float = math.nan
    legs: List[Dict[str, Any]] = field(default_factory=list)


def _read_csv(path: Path) -> Dict[str, FloatArray]:
    with open(path, encoding='utf-8') as stream:
        header = stream.readline().strip().split(',')
        rows = [[float(cell) if cell else math.nan for cell in line.rstrip('\n').split(',')]
                for line in stream if line.strip()]
    table = np.asarray(rows, dtype=np.float64).reshape(-1, len(header))
    return {name: table[:, i] for i, name in enumerate(header)}


def phases_of(columns: Dict[str, FloatArray]) -> NDArray[np.int_]:
    """Return each row's phase by the module's rule."""
    measured, predicted = columns['measured_power_w'], columns['predicted_power_w']
    with np.errstate(invalid='ignore'):
        air = measured > AIRBORNE_FRACTION_OF_PREDICTION * predicted
    vertical, horizontal = columns['vertical_speed_mps'], columns['horizontal_speed_mps']
    phase = np.full(measured.size, PHASES.index('ground'))
    with np.errstate(invalid='ignore'):
        phase[air] = PHASES.index('hover')
        phase[air & (horizontal > CRUISE_MPS)] = PHASES.index('cruise')
        phase[air & (vertical > VERTICAL_MPS)] = PHASES.index('climb')
        phase[air & (vertical < -VERTICAL_MPS)] = PHASES.index('descent')
    airborne = np.nonzero(air)[0]
    if airborne.size:
        first, last = int(airborne[0]), int(airborne[-1])
        climbs = np.nonzero(phase[first:last + 1] == PHASES.index('climb'))[0]
        if climbs.size:  # the take-off: from lift-off to the end of the first climb
            end = first + int(climbs[0])
            while end <= last and phase[end] == PHASES.index('climb'):
                end += 1
            phase[first:end][phase[first:end] != PHASES.index('ground')] = \
                PHASES.index('take-off')
        descents = np.nonzero(phase[first:last + 1] == PHASES.index('descent'))[0]
        if descents.size:  # the landing: from the start of the last descent to touchdown
            start = first + int(descents[-1])
            while start >= first and phase[start] == PHASES.index('descent'):
                start -= 1
            part = phase[start + 1:last + 1]
            part[part != PHASES.index('ground')] = PHASES.index('landing')
    return phase


def phase_energies(columns: Dict[str, FloatArray], phase: NDArray[np.int_]
                   ) -> Dict[str, Dict[str, float]]:
    """Return each phase's measured energy (Wh), distance (m) and duration (s)."""
    t = columns['stamp_s']
    dt = np.diff(t, append=t[-1]) if t.size else t
    power = np.nan_to_num(columns['measured_power_w'])
    speed = np.nan_to_num(columns['horizontal_speed_mps'])
    out: Dict[str, Dict[str, float]] = {}
    for index, name in enumerate(PHASES):
        mask = phase == index
        if np.any(mask):
            out[name] = {'energy_wh': float(np.sum(power[mask] * dt[mask])) / 3600.0,
                         'distance_m': float(np.sum(speed[mask] * dt[mask])),
                         'duration_s': float(np.sum(dt[mask]))}
    return out


def drawn_j(columns: Dict[str, FloatArray]) -> FloatArray:
    """Return the measured energy drawn from the first row to each row, J (trapezoid)."""
    return cumulative_integral(columns['stamp_s'], np.nan_to_num(columns['measured_power_w']))


def actual_time_left(columns: Dict[str, FloatArray], phase: NDArray[np.int_],
                     energy_j: FloatArray) -> FloatArray:
    """
    Return the usable energy over the power measured in the next :data:`HORIZON_S`.

    :param phase: the rows' phases (:func:`phases_of`).
    :param energy_j: the energy drawn to each row (:func:`drawn_j`).
    """
    t = columns['stamp_s']
    end = np.minimum(t + HORIZON_S, t[-1]) if t.size else t
    ahead = np.interp(end, t, energy_j) - energy_j
    flying = phase != PHASES.index('ground')
    # Only while the window stays in the air: the ground after touchdown draws nothing.
    aloft = flying & np.interp(end, t, flying.astype(np.float64)).astype(bool)
    with np.errstate(invalid='ignore', divide='ignore'):
        rate = ahead / (end - t)
        left = columns['usable_energy_wh'] * 3600.0 / rate
    return np.where(aloft & (end - t >= 0.5 * HORIZON_S) & (rate > 0.0), left, np.nan)


def leg_energies(columns: Dict[str, FloatArray], energy_j: FloatArray,
                 planned: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """
    Return the plan's energy and time per leg beside the flight's.

    A row's share (the energy and time to the next row) goes to the leg the replay's
    ``mission_leg`` says was flown then; rows without a leg count for none.

    :param energy_j: the energy drawn to each row (:func:`drawn_j`).
    :param planned: ``plan``'s legs (its JSON ``legs``: ``kind``, ``item``, ``energy_wh``,
        ``duration_s``).
    """
    t, leg = columns['stamp_s'], columns['mission_leg']
    share_j = np.diff(energy_j, append=energy_j[-1:]) if energy_j.size else energy_j
    share_s = np.diff(t, append=t[-1:]) if t.size else t
    known = np.isfinite(leg) & (leg >= 1) & (leg <= len(planned))
    index = leg[known].astype(int) - 1
    flown_j = np.bincount(index, weights=share_j[known], minlength=len(planned))
    flown_s = np.bincount(index, weights=share_s[known], minlength=len(planned))
    return [{'leg': i + 1, 'kind': p['kind'], 'item': p['item'],
             'planned_wh': float(p['energy_wh']), 'planned_s': float(p['duration_s']),
             'flown_wh': float(flown_j[i]) / 3600.0, 'flown_s': float(flown_s[i])}
            for i, p in enumerate(planned)]


Track = Tuple[FloatArray, FloatArray, FloatArray, FloatArray]


def _track_and_voltage(path: Path, topics: TopicNames
                       ) -> Tuple[Track, Tuple[FloatArray, FloatArray]]:
    pose: List[Tuple[float, float, float, float]] = []
    battery: List[Tuple[float, float]] = []

    def take(kind: str, sample: object) -> None:
        if kind == 'pose':
            pose.append((sample.stamp_s, sample.x, sample.y, sample.z))  # type: ignore
        elif kind == 'battery':
            battery.append((sample.stamp_s, sample.voltage_v))  # type: ignore

    if is_flight_log(path):
        for kind, sample in read_log(path).stream(('pose', 'battery')):
            take(kind, sample)
    else:
        with open_bag(path) as reader:
            chosen = find_topics(reader, path, topics=topics)
            for kind, sample in iter_samples(reader, chosen, path):
                take(kind, sample)
    p = np.asarray(pose, dtype=np.float64).reshape(-1, 4)
    b = np.asarray(battery, dtype=np.float64).reshape(-1, 2)
    return (p[:, 0], p[:, 1], p[:, 2], p[:, 3]), (b[:, 0], b[:, 1])


def power_mape_pct(report: FlightReport) -> float:
    """Return the flight's power MAPE in the air (%), as replay prints it (NaN if none)."""
    c = report.columns
    measured, predicted = c['measured_power_w'], c['predicted_power_w']
    with np.errstate(invalid='ignore', divide='ignore'):
        air = measured > AIRBORNE_FRACTION_OF_PREDICTION * predicted
        errors = np.abs(predicted[air] - measured[air]) / measured[air]
    return round(float(np.mean(errors)) * 100.0, 2) if errors.size else math.nan


def flight_report(path: Union[str, Path], config: ModelConfig, *,
                  mission: Optional[Mission] = None,
                  topics: TopicNames = TopicNames()) -> FlightReport:
    """
    Replay a flight and gather its page's series.

    :param topics: the bag's topics, when several of a type (None: by type).

    :raises InputError: for a flight that cannot be replayed (as ``replay`` says it).
    """
    path = Path(path)
    with tempfile.TemporaryDirectory(prefix='uav_power_report_') as folder:
        csv_path = Path(folder) / 'replay.csv'
        with scratch_outputs():  # read back at once, whatever block the caller is in
            replay_bag(path, config, csv_path, mission=mission, topics=topics)
        columns = _read_csv(csv_path)
    phase = phases_of(columns)
    track, voltage = _track_and_voltage(path, topics)
    circuit = config.battery.circuit()
    energy = drawn_j(columns)
    legs: List[Dict[str, Any]] = []
    if mission is not None:  # plan's legs: its simulation, no speed search or verdict
        from ..core.mission.energy import mission_energy
        from ..core.mission.leg_rows import LegRows
        simulated = mission_energy(mission, config)
        legs = leg_energies(columns, energy, LegRows(
            simulated, scale=1.0 + simulated.energy_error_mean, full_j=math.nan))
    return FlightReport(path, columns, phase, track, voltage,
                        actual_time_left(columns, phase, energy), energy,
                        phase_energies(columns, phase),
                        circuit.cutoff_v if circuit is not None else math.nan, legs)


__all__ = ['actual_time_left', 'drawn_j', 'flight_report', 'FlightReport', 'HORIZON_S',
           'leg_energies', 'PHASES', 'phase_energies', 'phases_of', 'power_mape_pct']
