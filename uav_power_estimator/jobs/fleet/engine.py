"""
Where the fleet runs: serially, in local processes (``jobs``), or on a Dask cluster.

A Dask task reads a batch of flights (:func:`dask_batch`). At most :data:`WINDOW` flights
per worker are in flight at once (on Dask, two batches when that is more). Each worker
keeps its BLAS pool to one thread (:func:`one_blas_thread`) and loads the reduce's and
the outputs' libraries while it would otherwise wait (:func:`warm_up`).
"""

from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
import itertools
import os
from typing import Any, Callable, Iterator, List, Optional, Sequence, Tuple


from .job import FleetJob, FlightOutcome, map_batch, map_flight
from ...core.errors import InputError, one_line
from ...core.fitting import solver


#: Flights queued per worker at a time.
WINDOW = 4


#: Dask tasks per worker that a fleet is cut into (:func:`dask_batch`).
TASKS_PER_WORKER = 16


#: Flights one Dask task reads at most.
MAX_BATCH = 16


#: What limits the BLAS and OpenMP pools of a library when it loads.
_THREAD_VARIABLES = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS')


#: The memory a local worker is budgeted, MB: its peak on a long flight, with room (a
#: worker's is about 48 MB on a minute's flight, and its samples grow by 8 bytes a value).
WORKER_BUDGET_MB = 250.0


def available_memory_mb() -> Optional[float]:
    """Return the memory the system can give without swapping (Linux MemAvailable), MB."""
    try:
        with open('/proc/meminfo', encoding='ascii') as stream:
            for line in stream:
                if line.startswith('MemAvailable:'):
                    return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        return None
    return None


def usable_cores() -> int:
    """Return the cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def local_workers(requested: int, flights: int, *, cores: Optional[int] = None,
                  available_mb: Optional[float] = None) -> Tuple[int, str]:
    """
    Return the local processes to start for ``--jobs requested``, and why fewer ('' if not).

    At most one per flight, one per core, and one per :data:`WORKER_BUDGET_MB` of the
    memory available (when it is known).

    :param cores: the cores (default :func:`usable_cores`).
    :param available_mb: the memory available (default :func:`available_memory_mb`).
    """
    cores = usable_cores() if cores is None else cores
    memory = available_memory_mb() if available_mb is None else available_mb
    limits = [(max(1, flights), f'one per flight ({flights})'),
              (max(1, cores), f'one per core ({cores})')]
    if memory is not None:
        limits.append((max(1, int(memory // WORKER_BUDGET_MB)),
                       f'{WORKER_BUDGET_MB:.0f} MB each of the {memory:.0f} MB available'))
    workers, reason = requested, ''
    for limit, why in limits:
        if limit < workers:
            workers, reason = limit, why
    return workers, (f'--jobs {requested}: {workers} worker{"s" if workers > 1 else ""}, '
                     f'{reason}' if reason else '')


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
    from ..plots import fleet_figure  # noqa: F401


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
            try:
                self._client = Client(self.scheduler) if self._own_client else self.scheduler
            except (OSError, TimeoutError, ValueError) as error:
                raise InputError(f'--scheduler {self.scheduler}: cannot connect: '
                                 f'{one_line(error)}') from None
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
