"""
The fleet: many flights read in parallel, one fit, one report (``uav-power fleet``).

- :mod:`.job`: the map, one flight read and reduced in a worker;
- :mod:`.engine`: where it runs (serially, local processes, a Dask cluster);
- :mod:`.store`: the flights' samples, spilled to the output folder as they come;
- :mod:`.run`: the reduce, one fit on the gathered samples (:func:`map_reduce`);
- :mod:`.results`: each flight against the fleet model, the summary, plots and table.
"""

from .engine import (
    available_memory_mb, dask_batch, Engine, local_workers, MAX_BATCH, one_blas_thread,
    TASKS_PER_WORKER, warm_up, warm_up_outputs, WINDOW)
from .job import FleetJob, FlightOutcome, map_batch, map_flight, peak_memory_mb
from .results import (
    fleet_plot, FLEET_PLOTS, FleetResult, FleetRow, parquet_table, ROW_COLUMNS)
from .run import FIT_SAMPLES, map_reduce
from .store import SampleStore

__all__ = ['available_memory_mb', 'dask_batch', 'Engine', 'FIT_SAMPLES', 'FLEET_PLOTS',
           'fleet_plot', 'FleetJob', 'FleetResult', 'FleetRow', 'FlightOutcome', 'map_batch',
           'map_flight', 'local_workers', 'map_reduce', 'MAX_BATCH', 'one_blas_thread',
           'parquet_table', 'peak_memory_mb', 'ROW_COLUMNS', 'SampleStore', 'TASKS_PER_WORKER',
           'warm_up', 'warm_up_outputs', 'WINDOW']
