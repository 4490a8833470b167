"""
The fleet engine: many flights read in parallel, one fit, one report (``uav-power fleet``).

Map: each flight is read, selected and reduced in a worker (:func:`map_flight`) to its
samples in the air and its figures, the same steps as ``uav-power fit``
(:func:`.fit_job.read_for_fit`). A flight that cannot be read comes back with its reason.

Where it runs: serially, in local processes (``jobs``), or on a Dask distributed cluster
(``scheduler``; a Dask task reads a batch of flights, :func:`dask_batch`). At most
:data:`WINDOW` flights per worker are in flight at once (on Dask, two batches when that
is more). Each flight's samples go to a store in the output folder as they come: a worker
that sees the store (a local process, or a Dask worker on the client's machine or a
shared file system: it finds the store's token) writes them itself, any other sends them
back for the client to write. So the memory of a worker and of the client stays bounded
whatever the fleet's size.

Reduce: the fit of :func:`.fit_job.calibrate_flights` on the gathered samples (in the
flights' order, so that every executor gives the same answer; at most
:data:`FIT_SAMPLES` samples, taken evenly from every flight beyond that), then each
flight's figures against the fleet model (:mod:`.core.fleet_report`).
"""

from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
import datetime
import functools
import itertools
import math
import os
from pathlib import Path
import resource
import secrets
import shutil
import time
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .fit import calibrate_flights, flight_record, FlightRecord, read_for_fit, Reduced
from ..core.battery_resistance import internal_resistance_ohm
from ..core.config import build_power_model, config_from_mapping
from ..core.dataset import AlignedFlight
from ..core.errors import InputError, one_line
from ..core.fitting import solver
from ..core.fitting_options import FitOptions
from ..core.fleet_report import (
    battery_reason, DEFAULT_FLAG_SD, flag_flights, flag_resistance, flight_figures,
    FlightFigures, likely_reason, MIN_BIAS_SD_PCT, MIN_RESISTANCE_SD_FRACTION, model_figures,
    percentiles)
from ..core.optimal_speeds import optimal_speeds
from ..core.regime_rule import Thresholds
from ..core.selection import SampleSelection
from ..sources.bags.reader import bag_custom_data
from ..sources.flights import FlightData

#: Flights queued per worker at a time.
WINDOW = 4
#: Dask tasks per worker that a fleet is cut into (:func:`dask_batch`).
TASKS_PER_WORKER = 16
#: Flights one Dask task reads at most.
MAX_BATCH = 16
#: The fit takes at most this many samples in all (evenly from each flight beyond).
FIT_SAMPLES = 50_000
#: Flights whose first stamp is later than this carry a calendar date (2001-09-09).
EPOCH_STAMP_S = 1.0e9
#: The figures of ``uav-power fleet`` in its plots folder, in :func:`fleet_plot`'s order.
FLEET_PLOTS = ('energy_bias_by_date.png', 'wh_per_km.png', 'battery_resistance_by_date.png')
_TOKEN = 'token'
#: What limits the BLAS and OpenMP pools of a library when it loads.
_THREAD_VARIABLES = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS')
_ARRAYS = ('stamp_s', 'horizontal_speed_mps', 'vertical_speed_mps', 'measured_power_w',
           'height_m', 'weight_n')


@dataclass(frozen=True)
class FleetJob:
    """
    What every worker needs to read a flight (picklable).

    :ivar base_values: the base parameter file's values.
    :ivar overrides: ``NAME=VALUE`` overrides.
    :ivar source: the base file's name.
    :ivar selection: which samples count as in the air.
    """

    base_values: Mapping[str, Any]
    overrides: Tuple[str, ...] = ()
    source: str = ''
    selection: SampleSelection = SampleSelection()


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
                            source=job.source, selection=job.selection)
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
        battery = bag_custom_data(path).get('battery_id', '')
    except InputError:
        battery = ''
    selected: Optional[AlignedFlight] = read.selected
    resistance = _resistance_mohm(read.flight, read.selected)
    if spill and SampleStore.reachable(spill, token):
        SampleStore(Path(spill)).put(index, read.selected)
        selected = None
    return FlightOutcome(
        index, path, selected=selected, size=len(read.selected), record=flight_record(read),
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


def dask_batch(flights: int, workers: int) -> int:
    """
    Return how many flights one Dask task reads: about :data:`TASKS_PER_WORKER` per worker.

    A task costs the scheduler and the client about 10 ms of CPU each (measured on the
    CMU fleet: a flight is about 50 ms of a worker's), which on a small machine competes
    with the workers. Batches cut that cost by their size; at most :data:`MAX_BATCH`
    flights, so that a worker's share of the fleet stays balanced and the samples sent back
    stay few.
    """
    return max(1, min(MAX_BATCH, -(-flights // (max(1, workers) * TASKS_PER_WORKER))))


def map_batch(batch: Sequence[Tuple[int, str]], job: FleetJob, spill: str = '',
              token: str = '') -> List[FlightOutcome]:
    """Read several flights (:func:`map_flight`), one task of a Dask cluster."""
    return [map_flight(index, path, job, spill, token) for index, path in batch]


def one_blas_thread() -> None:
    """
    Limit this worker process's BLAS and OpenMP pools to one thread.

    Each worker is one of ``jobs`` processes on as many cores: a BLAS pool of its own (one
    thread per core by default) would oversubscribe them, which slowed the reduce's fits
    threefold on two cores. Dask's nanny sets the same limit in its workers. The environment
    limits the libraries loaded later (scipy brings its own OpenBLAS on its first fit),
    threadpoolctl (the ``fleet`` extra) those loaded already.
    """
    for name in _THREAD_VARIABLES:
        os.environ[name] = '1'
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover (the fleet extra installs it)
        return
    threadpool_limits(limits=1)


def warm_up() -> None:
    """Load what the reduce's fits need (scipy), while a worker waits for the others."""
    solver()


def warm_up_outputs() -> None:
    """Load what the plots and the Parquet table need, while the client reduces alone."""
    import pyarrow.parquet  # noqa: F401
    from .plots import fleet_figure  # noqa: F401


def fleet_plot(rows: Sequence['FleetRow'], which: int) -> bytes:
    """
    Draw the report's figure ``FLEET_PLOTS[which]`` as PNG (:func:`.plots.fleet_figure`).

    A worker runs it: the client passes this function, so that it never loads matplotlib.
    """
    from .plots import fleet_figure
    return fleet_figure(rows, which)


def parquet_table(rows: Sequence['FleetRow']) -> bytes:
    """Return the rows as a Parquet file's bytes (pyarrow), :data:`ROW_COLUMNS` in order."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pa.Table.from_pylist([{c: getattr(row, c) for c in ROW_COLUMNS} for row in rows])
    buffer = pa.BufferOutputStream()
    pq.write_table(table, buffer)
    return bytes(buffer.getvalue().to_pybytes())


def _run_then_warm(engine: 'Engine', calls: Sequence[Tuple[Callable[..., Any],
                                                           Tuple[Any, ...]]]) -> List[Any]:
    """
    Run the reduce's fits on the workers, with the outputs' libraries queued behind them.

    A local worker with no fit left loads matplotlib and pyarrow for the plots and the
    Parquet table it makes next (:meth:`Engine.warm`: local workers only), while the other
    finishes its fit and then while the client goes on alone (the regime report, the
    mission fit, the rows).
    """
    collect = engine.start(calls)
    engine.warm(warm_up_outputs)
    return collect()


def _call(call: Tuple[Callable[..., Any], Tuple[Any, ...]]) -> Any:
    """Run one ``(function, args)`` call (in a worker)."""
    function, args = call
    return function(*args)


class Engine:
    """
    Where the work runs: here, in local processes, or on a Dask cluster.

    Used as a context manager: the processes or the Dask client live for the whole run,
    the map of the flights, the independent fits of the reduce and the report's plots
    (:func:`map_reduce`, then ``uav-power fleet`` writes the outputs).
    """

    def __init__(self, *, jobs: int = 1, scheduler: Any = None, batch: int = 0) -> None:
        """
        Choose the engine.

        :param jobs: local processes (1 = in this process).
        :param scheduler: a Dask scheduler address (``tcp://HOST:PORT``) or Client; wins
            over ``jobs``.
        :param batch: flights per Dask task (0 = :func:`dask_batch`'s rule).
        """
        self.jobs, self.scheduler, self.batch = jobs, scheduler, batch
        self._pool: Optional[ProcessPoolExecutor] = None
        self._client: Any = None
        self._own_client = False
        self.workers = 1

    def __enter__(self) -> 'Engine':
        """Start the processes, or connect to the scheduler."""
        if self.scheduler is not None:
            from dask.distributed import Client  # only --scheduler imports Dask
            self._own_client = not isinstance(self.scheduler, Client)
            self._client = Client(self.scheduler) if self._own_client else self.scheduler
            self.workers = max(1, len(self._client.scheduler_info().get('workers', {})))
        elif self.jobs > 1:
            self._pool = ProcessPoolExecutor(max_workers=self.jobs, initializer=one_blas_thread)
            self.workers = self.jobs
        return self

    def __exit__(self, *exc: Any) -> None:
        """Stop the processes, or close the client this engine opened."""
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
        if self._client is not None and self._own_client:
            self._client.close()

    def flights(self, paths: Sequence[str], job: FleetJob, spill: str = '',
                token: str = '') -> Iterator[FlightOutcome]:
        """
        Yield each flight's outcome as it completes, a few per worker at a time.

        :param spill: the sample store's folder, which a worker that finds ``token`` in it
            writes to itself (a Dask worker on another machine sends its samples back).
        """
        queue = iter(enumerate(paths))
        window = WINDOW * self.workers
        if self._client is not None:  # a task reads a batch of flights (dask_batch)
            from dask.distributed import as_completed
            client = self._client

            size = self.batch or dask_batch(len(paths), self.workers)
            batches = iter(lambda: list(itertools.islice(queue, size)), [])
            window = self.workers * max(2, -(-WINDOW // size))  # tasks: ceil

            def submit(batch: List[Tuple[int, str]]) -> Any:
                return client.submit(map_batch, batch, job, spill, token, pure=False)

            # range first: zip stops on it without taking one more flight from the queue.
            running = as_completed([submit(b) for _, b in zip(range(window), batches)])
            for future in running:
                yield from future.result()
                future.release()
                more = next(batches, None)
                if more is not None:
                    running.add(submit(more))
        elif self._pool is not None:
            pool = self._pool
            pending = {pool.submit(map_flight, i, p, job, spill, token) for _, (i, p) in
                       zip(range(window), queue)}
            warm = False
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield future.result()
                    nxt = next(queue, None)
                    if nxt is not None:
                        pending.add(pool.submit(map_flight, nxt[0], nxt[1], job, spill,
                                                token))
                    elif not warm:  # a worker with no flight left loads the fits' solver
                        warm = True
                        self.warm(warm_up)
        else:
            for index, path in queue:
                yield map_flight(index, path, job, spill, token)

    def warm(self, function: Callable[[], None]) -> None:
        """
        Queue ``function`` (an import) once per local worker, behind its work; else nothing.

        Not on Dask: run in its workers' event loops (``Client.run``), it slowed the map's
        tail by a second on the CMU fleet (see docs/benchmarks.md); its workers load the
        libraries on their first call.
        """
        if self._pool is not None:
            for _ in range(self.workers):
                self._pool.submit(function)

    def start(self, calls: Sequence[Tuple[Callable[..., Any], Tuple[Any, ...]]]
              ) -> Callable[[], List[Any]]:
        """
        Start independent calls on the workers; return what collects their results in order.

        Serially they run when collected, so that the caller's own work comes first either
        way. Collect before the engine closes.
        """
        if self._client is not None:
            futures = self._client.map(_call, list(calls), pure=False)
            return lambda: list(self._client.gather(futures))
        if self._pool is not None:
            pending = [self._pool.submit(_call, call) for call in calls]
            return lambda: [future.result() for future in pending]
        return lambda: [_call(call) for call in calls]

    def run(self, calls: Sequence[Tuple[Callable[..., Any], Tuple[Any, ...]]]) -> List[Any]:
        """Run independent calls on the workers; return their results in order."""
        return self.start(calls)()


# --- the client side ---------------------------------------------------------------------


class SampleStore:
    """Each flight's samples in the air, on disk as they arrive (the client's memory)."""

    def __init__(self, folder: Path) -> None:
        """
        Keep the samples in ``folder`` (created; removed by :meth:`remove`).

        A store that is new, or whose token is gone, gets a fresh random token: a worker
        writes to the store only where it finds that token (:meth:`reachable`).
        """
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)
        try:
            self.token = (folder / _TOKEN).read_text()
        except OSError:
            self.token = secrets.token_hex(16)
            (folder / _TOKEN).write_text(self.token)

    @staticmethod
    def reachable(folder: str, token: str) -> bool:
        """Tell whether this process sees the store of ``token`` at ``folder``."""
        try:
            return bool(token) and (Path(folder) / _TOKEN).read_text() == token
        except OSError:
            return False

    def _path(self, index: int) -> Path:
        return self.folder / f'flight_{index:07d}.npy'

    def put(self, index: int, samples: AlignedFlight) -> None:
        """Store one flight's samples."""
        np.save(self._path(index), np.stack([getattr(samples, name) for name in _ARRAYS]))

    def get(self, index: int) -> AlignedFlight:
        """Return one flight's samples."""
        return AlignedFlight(*np.load(self._path(index)))

    def gather(self, sizes: Mapping[int, int], every: int = 1) -> AlignedFlight:
        """
        Return the stored flights' samples together, every ``every``-th of each.

        :param sizes: each flight's index and its number of samples, in the order wanted.
            The arrays are filled one flight at a time, so that the client holds one
            flight's table beside the result, whatever the fleet's size.
        """
        kept = {index: -(-size // every) for index, size in sizes.items()}  # ceil
        table = np.empty((len(_ARRAYS), sum(kept.values())))
        at = 0
        for index, count in kept.items():
            part = np.load(self._path(index))[:, ::every]
            if part.shape[1] != count:
                raise RuntimeError(f'the sample store of flight {index} holds '
                                   f'{part.shape[1] * every} samples, not {sizes[index]}')
            table[:, at:at + count] = part
            at += count
        return AlignedFlight(*table)

    def remove(self) -> None:
        """Delete the stored samples."""
        shutil.rmtree(self.folder, ignore_errors=True)


@dataclass
class FleetRow:
    """One flight of the report (see docs/fleet.md for each column)."""

    name: str
    file: str
    date: str
    battery: str
    airframe: str
    payload_kg: float
    duration_s: float
    airborne_s: float
    distance_m: float
    energy_wh: float
    wh_per_km: float
    mean_power_w: float
    mean_speed_mps: float
    samples: int
    power_mape_pct: float = math.nan
    energy_bias_pct: float = math.nan
    hover_bias_pct: float = math.nan
    forward_bias_pct: float = math.nan
    robust_z: float = math.nan
    flagged_bias: str = ''
    flagged: bool = False
    likely_reason: str = ''
    battery_resistance_mohm: float = math.nan
    battery_resistance_z: float = math.nan
    battery_flagged: bool = False
    battery_reason: str = ''


#: The columns of flights.csv and flights.parquet, in order.
ROW_COLUMNS = tuple(FleetRow.__dataclass_fields__)


@dataclass
class FleetResult:
    """
    What ``uav-power fleet`` found.

    :ivar reduced: the fit (values to write, report).
    :ivar rows: one per flight read, in the fleet's order.
    :ivar failed: ``(path, reason)`` of each flight that could not be read.
    :ivar summary: the fitted hover power and best-range speed with their spread.
    :ivar worker_peak_mb: the largest peak memory a worker reported.
    :ivar fit_samples: the samples the fit used.
    :ivar seconds: wall time of each step: ``map`` (reading the flights) and ``reduce``
        (the fit, the rows and the summary); ``uav-power fleet`` adds ``outputs``.
    :ivar cpu_seconds: the client's CPU time (every thread's) in each of those steps.
    """

    reduced: Reduced
    rows: List[FleetRow]
    failed: List[Tuple[str, str]]
    summary: Dict[str, Any] = field(default_factory=dict)
    worker_peak_mb: float = math.nan
    fit_samples: int = 0
    seconds: Dict[str, float] = field(default_factory=dict)
    cpu_seconds: Dict[str, float] = field(default_factory=dict)


def map_reduce(engine: Engine, paths: Sequence[str], job: FleetJob, store: SampleStore, *,
               thresholds: Thresholds = Thresholds(), loss: str = FitOptions.loss,
               max_samples: int = 0, write: str = 'auto', flag_sd: float = DEFAULT_FLAG_SD,
               progress: Optional[Callable[[], None]] = None,
               log: Callable[[str], None] = lambda line: None) -> FleetResult:
    """
    Map the fleet, fit it, and report on every flight, on an engine already started.

    :raises InputError: when no flight could be read.
    """
    kept: Dict[int, FlightOutcome] = {}
    failed: Dict[int, Tuple[str, str]] = {}
    sizes: Dict[int, int] = {}
    worker_peak = 0.0
    started, cpu_started = time.perf_counter(), time.process_time()
    for outcome in engine.flights(paths, job, str(store.folder), store.token):
        worker_peak = max(worker_peak, outcome.worker_peak_mb)
        if outcome.error:
            failed[outcome.index] = (outcome.path, outcome.error)
        else:
            if outcome.selected is not None:  # sent back: the client stores them
                store.put(outcome.index, outcome.selected)
                outcome.selected = None  # the client keeps the figures only
            sizes[outcome.index] = outcome.size
            kept[outcome.index] = outcome
            log(outcome.line)
        if progress is not None:
            progress()
    if len(kept) + len(failed) != len(paths):  # every flight comes back, read or failed
        raise RuntimeError(f'{len(paths) - len(kept) - len(failed)} flights never came back '
                           'from the workers')
    if not kept:
        raise InputError(f'none of the {len(paths)} flights could be read'
                         + (f' (first: {failed[min(failed)][0]}: {failed[min(failed)][1]})'
                            if failed else ''))
    mapped, cpu_mapped = time.perf_counter(), time.process_time()
    order = sorted(kept)
    total = sum(sizes.values())
    every = max(1, math.ceil(total / FIT_SAMPLES))
    samples = store.gather({i: sizes[i] for i in order}, every)
    records = [kept[i].record for i in order]
    reduced = calibrate_flights(samples, [r for r in records if r is not None],
                                job.base_values,
                                overrides=job.overrides, source=job.source,
                                selection=job.selection, thresholds=thresholds, loss=loss,
                                max_samples=max_samples, write=write, log=log,
                                runner=functools.partial(_run_then_warm, engine))
    # A fleet's report counts its flights; their entries are the rows of flights.csv.
    reduced.calibration.report['bags'] = {'flights': len(records)}
    del records
    for index in order:
        kept[index].record = None
    rows = _rows([kept[i] for i in order], store, reduced, job, flag_sd)
    result = FleetResult(reduced, rows, [failed[i] for i in sorted(failed)],
                         worker_peak_mb=worker_peak, fit_samples=len(samples))
    result.summary = _summary(rows, reduced, flag_sd)
    result.seconds = {'map': mapped - started, 'reduce': time.perf_counter() - mapped}
    result.cpu_seconds = {'map': cpu_mapped - cpu_started,
                          'reduce': time.process_time() - cpu_mapped}
    return result


def _rows(outcomes: Sequence[FlightOutcome], store: SampleStore, reduced: Reduced,
          job: FleetJob, flag_sd: float) -> List[FleetRow]:
    models: Dict[float, Any] = {}
    rows, figures = [], []
    for outcome in outcomes:
        payload = outcome.payload_kg
        if payload not in models:
            models[payload] = build_power_model(config_from_mapping(
                dict(reduced.values, **{'airframe.payload_kg': max(payload, 0.0)}),
                source=job.source))
        air = store.get(outcome.index)
        predicted = models[payload].power_array(air.horizontal_speed_mps,
                                                air.vertical_speed_mps)[0]
        fit = model_figures(air, np.asarray(predicted, dtype=np.float64))
        figures.append(fit)
        f = outcome.figures
        assert f is not None
        rows.append(FleetRow(
            Path(outcome.path.rstrip('/')).name, outcome.path, outcome.date,
            outcome.battery, job.source, payload, outcome.duration_s, f.airborne_s,
            f.distance_m, f.energy_wh, f.wh_per_km, f.mean_power_w, f.mean_speed_mps,
            f.samples, fit.power_mape_pct, fit.energy_bias_pct, fit.hover_bias_pct,
            fit.forward_bias_pct))
    z, which, flagged = flag_flights(figures, k=flag_sd)
    hover = percentiles([f.hover_bias_pct for f in figures])['p50']
    forward = percentiles([f.forward_bias_pct for f in figures])['p50']
    for row, fit, score, bias, flag in zip(rows, figures, z, which, flagged):
        row.robust_z = float(score)
        row.flagged_bias = bias
        row.flagged = bool(flag)
        if flag:
            row.likely_reason = likely_reason(fit, bias, hover, forward)
    resistance = [outcome.battery_resistance_mohm for outcome in outcomes]
    fleet_mohm = percentiles(resistance)['p50']
    scores, flags = flag_resistance(resistance, k=flag_sd)
    for row, value, score, flag in zip(rows, resistance, scores, flags):
        row.battery_resistance_mohm = float(value)
        row.battery_resistance_z = float(score)
        row.battery_flagged = bool(flag)
        if flag:
            row.battery_reason = battery_reason(value, fleet_mohm, float(score))
            if row.flagged and row.energy_bias_pct > 0.0:  # its larger current loses more
                row.likely_reason += (f'; and its pack sags more than the median pack '
                                      f'({value:.0f} mOhm)')
    return rows


def _level_curve(model: Any) -> Callable[[Any], Any]:
    """Return the level-flight power curve of a model."""
    return lambda v: model.power_array(v, 0.0)[0]


def _summary(rows: Sequence[FleetRow], reduced: Reduced, flag_sd: float) -> Dict[str, Any]:
    """
    Return the fitted hover power and best-range speed with their spread over flights.

    The hover power's spread: the fleet model's, times each flight's measured over
    predicted energy in hover. The best-range speed's: the fleet model's at each flight's
    weight (its payload); its energy per metre's: times each flight's forward-flight ratio.
    """
    speeds: Dict[float, Tuple[float, float]] = {}
    for payload in sorted({row.payload_kg for row in rows}):
        config = config_from_mapping(dict(reduced.values,
                                          **{'airframe.payload_kg': max(payload, 0.0)}))
        model = build_power_model(config)
        best = optimal_speeds(_level_curve(model), config.airframe.max_forward_speed_mps)
        speeds[payload] = (best.max_range_speed_mps, best.max_range_energy_per_metre_j)
    base = config_from_mapping(reduced.values)
    model = build_power_model(base)
    best = optimal_speeds(_level_curve(model), base.airframe.max_forward_speed_mps)
    by_battery: Dict[str, List[float]] = {}
    for row in rows:
        if row.battery and math.isfinite(row.battery_resistance_mohm):
            by_battery.setdefault(row.battery, []).append(row.battery_resistance_mohm)
    return {
        'flights': len(rows), 'flagged': sum(row.flagged for row in rows),
        'never_in_the_air': [row.name for row in rows if row.samples == 0],
        'battery_flagged': sum(row.battery_flagged for row in rows),
        'battery_flag_rule': f'an internal resistance more than {flag_sd:g} robust SD (1.4826 '
                             f'MAD, at least {100 * MIN_RESISTANCE_SD_FRACTION:g} % of the '
                             "median) above the fleet's median",
        'battery_resistance_mohm_over_flights': percentiles(
            [row.battery_resistance_mohm for row in rows]),
        'battery_resistance_mohm_by_battery': {
            battery: {'flights': len(values), 'median': float(np.median(values))}
            for battery, values in sorted(by_battery.items())},
        'flag_rule': f'a bias (energy, hover or forward) more than {flag_sd:g} robust SD '
                     f"(1.4826 MAD, at least {MIN_BIAS_SD_PCT:g} %) from the fleet's median",
        'hover_power_w': model.hover_power_w,
        'hover_power_w_over_flights': percentiles(
            [model.hover_power_w * (1.0 + row.hover_bias_pct / 100.0) for row in rows]),
        'best_range_speed_mps': best.max_range_speed_mps,
        'max_forward_speed_mps': base.airframe.max_forward_speed_mps,
        'best_range_speed_mps_over_flights': percentiles(
            [speeds[row.payload_kg][0] for row in rows]),
        'best_range_energy_j_per_m': best.max_range_energy_per_metre_j,
        'best_range_energy_j_per_m_over_flights': percentiles(
            [speeds[row.payload_kg][1] * (1.0 + row.forward_bias_pct / 100.0)
             for row in rows]),
    }
