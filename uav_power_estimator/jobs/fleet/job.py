"""
The map: one flight read, selected and reduced in a worker (:func:`map_flight`).

The same steps as ``uav-power fit`` (:func:`..fit.read_for_fit`), down to the flight's
samples in the air and its figures. A flight that cannot be read comes back with its
reason.
"""

from dataclasses import dataclass
import datetime
import math
from pathlib import Path
import resource
from typing import Any, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .store import SampleStore
from ..fit import flight_record, FlightRecord, read_for_fit
from ...core.battery_resistance import internal_resistance_ohm
from ...core.dataset import AlignedFlight
from ...core.errors import InputError, one_line
from ...core.fleet_report import flight_figures, FlightFigures
from ...core.selection import SampleSelection
from ...sources.bags.metadata import bag_custom_data, BATTERY_ID_KEY
from ...sources.flights import FlightData
from ...sources.topics import bag_topics, TopicNames


#: Flights whose first stamp is later than this carry a calendar date (2001-09-09).
EPOCH_STAMP_S = 1.0e9


@dataclass(frozen=True)
class FleetJob:
    """
    What every worker needs to read a flight (picklable).

    :ivar base_values: the base parameter file's values.
    :ivar overrides: ``NAME=VALUE`` overrides.
    :ivar source: the base file's name.
    :ivar selection: which samples count as in the air.
    :ivar topics: the topics to read from each bag (None: by type; a log has none).
    """

    base_values: Mapping[str, Any]
    overrides: Tuple[str, ...] = ()
    source: str = ''
    selection: SampleSelection = SampleSelection()
    topics: TopicNames = TopicNames()


@dataclass
class FlightOutcome:
    """
    One flight after the map step.

    :ivar index: its place in the fleet.
    :ivar path: its file or folder.
    :ivar error: why it could not be read, or ''.
    :ivar selected: its samples in the air (None once in the sample store).
    :ivar size: how many there are.
    :ivar record: its report entry and mission facts.
    :ivar figures: its model-free figures.
    :ivar line: what was read and left out.
    :ivar date: its UTC date (ISO), or ''.
    :ivar duration_s: the span of its samples.
    :ivar payload_kg: the payload it was read with.
    :ivar battery: the battery its metadata names, or ''.
    :ivar battery_resistance_mohm: its pack's internal resistance in the air, or NaN
        (:func:`.core.battery_resistance.internal_resistance_ohm`).
    :ivar worker_peak_mb: the peak resident memory of the worker process after it.
    """

    index: int
    path: str
    error: str = ''
    selected: Optional[AlignedFlight] = None
    size: int = 0
    record: Optional[FlightRecord] = None
    figures: Optional[FlightFigures] = None
    line: str = ''
    date: str = ''
    duration_s: float = math.nan
    payload_kg: float = math.nan
    battery: str = ''
    battery_resistance_mohm: float = math.nan
    worker_peak_mb: float = math.nan


def peak_memory_mb() -> float:
    """Return this process's peak resident memory, MB (Linux reports kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def map_flight(index: int, path: str, job: FleetJob, spill: str = '',
               token: str = '') -> FlightOutcome:
    """
    Read one flight for the fleet; a flight that cannot be read gives its reason.

    :param spill: a :class:`SampleStore` folder this worker writes the samples to itself
        when it finds ``token`` there (:meth:`SampleStore.reachable`); otherwise, or with
        '', they go back in the outcome.
    """
    try:
        read = read_for_fit(path, job.base_values, overrides=job.overrides,
                            source=job.source, selection=job.selection,
                            topics=bag_topics(path, job.topics))
        record = flight_record(read)  # reads the plan beside the flight: a bad one fails it
    except InputError as error:
        return FlightOutcome(index, path, error=one_line(error),
                             worker_peak_mb=peak_memory_mb())
    except Exception as error:  # noqa: B902  (a damaged flight never stops the fleet)
        return FlightOutcome(index, path, error=f'{type(error).__name__}: '
                             f'{" ".join(str(error).split())}', worker_peak_mb=peak_memory_mb())
    stamps = read.flight.samples.stamp_s
    first = float(stamps[0]) if stamps.size else math.nan
    date = (datetime.datetime.fromtimestamp(first, datetime.timezone.utc).date().isoformat()
            if first > EPOCH_STAMP_S else '')
    try:
        battery = bag_custom_data(path).get(BATTERY_ID_KEY, '')
    except InputError:
        battery = ''
    selected: Optional[AlignedFlight] = read.selected
    resistance = _resistance_mohm(read.flight, read.selected)
    if spill and SampleStore.reachable(spill, token):
        SampleStore(Path(spill)).put(index, read.selected)
        selected = None
    return FlightOutcome(
        index, path, selected=selected, size=len(read.selected), record=record,
        figures=flight_figures(read.selected), line=read.line, date=date,
        duration_s=float(stamps[-1] - stamps[0]) if stamps.size > 1 else 0.0,
        payload_kg=read.payload_kg, battery=battery, battery_resistance_mohm=resistance,
        worker_peak_mb=peak_memory_mb())


def _resistance_mohm(flight: FlightData, air: AlignedFlight) -> float:
    """Return the pack's internal resistance over the samples in the air, milliohm."""
    voltage = flight.voltage_at(air.stamp_s)
    with np.errstate(invalid='ignore', divide='ignore'):
        current = air.measured_power_w / voltage
    return 1000.0 * internal_resistance_ohm(air.stamp_s, voltage, current)


def map_batch(batch: Sequence[Tuple[int, str]], job: FleetJob, spill: str = '',
              token: str = '') -> List[FlightOutcome]:
    """Read several flights (:func:`map_flight`), one task of a Dask cluster."""
    return [map_flight(index, path, job, spill, token) for index, path in batch]
