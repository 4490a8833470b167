#!/usr/bin/env python3
"""
What a Dask worker's own threads cost the task reading the flights, against a local process.

The CMU flights as bags (``--work``, as ``benchmarks/fleet_scale.py`` makes them) are cut
into the batches ``uav-power fleet`` gives a Dask task
(:func:`uav_power_estimator.jobs.fleet.dask_batch`). Each round reads them three ways, each
on 2 workers: in a local process pool (as ``--jobs 2``), on a 2-worker ``LocalCluster``
(127.0.0.1) with the small-cluster settings of ``benchmarks/fleet_scale.py`` but Dask's 20
ms tick, and on one with all of them (1 s tick). Every task reports its own wall time, its
thread's CPU time and its thread's involuntary context switches (the kernel took the core
from it). The task's wall time over its CPU time is what the other threads and processes
cost it.

Usage: python benchmarks/dask_task_overhead.py [--data ../shared/data/cmu_m100]
       [--work DIR] [--rounds N]
"""

from concurrent.futures import ProcessPoolExecutor
import os
import resource
import sys
import time
from typing import Dict, List, Sequence, Tuple

os.environ.setdefault('FASTDDS_BUILTIN_TRANSPORTS', 'SHM')
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', '61')


from fleet_scale import (  # noqa: E402
    BASE, cmu_arguments, cmu_bags, running_cluster, SMALL_CLUSTER)
from uav_power_estimator.core.config import read_parameter_file  # noqa: E402
from uav_power_estimator.core.selection import SampleSelection  # noqa: E402
from uav_power_estimator.jobs.fleet import (  # noqa: E402
    dask_batch, FleetJob, map_batch, one_blas_thread)

#: Each task's (wall s, thread CPU s, involuntary context switches).
Timing = Tuple[float, float, int]
#: The Dask runs and their settings: the small-cluster ones, with and without the 1 s tick.
CLUSTERS: Dict[str, Dict[str, object]] = {
    'Dask, 20 ms tick': {k: v for k, v in SMALL_CLUSTER.items()
                         if k != 'distributed.admin.tick.interval'},
    'Dask, 1 s tick': SMALL_CLUSTER}


def timed_batch(batch: Sequence[Tuple[int, str]], job: FleetJob) -> Timing:
    """Read a batch of flights as a fleet task does; return its timing."""
    before = resource.getrusage(resource.RUSAGE_THREAD)
    wall, cpu = time.perf_counter(), time.thread_time()
    map_batch(batch, job)
    after = resource.getrusage(resource.RUSAGE_THREAD)
    return (time.perf_counter() - wall, time.thread_time() - cpu,
            after.ru_nivcsw - before.ru_nivcsw)


def line(label: str, wall: float, timings: Sequence[Timing]) -> str:
    """Return one run's figures."""
    task_wall = sum(t[0] for t in timings)
    cpu = sum(t[1] for t in timings)
    return (f'  {label:18s} map {wall:5.2f} s; tasks: wall {task_wall:6.2f} s, CPU '
            f'{cpu:6.2f} s, wall over CPU {100 * (task_wall / cpu - 1):+5.1f} %, '
            f'preempted {sum(t[2] for t in timings):5d} times')


def main() -> int:
    """Print each round's figures; return 0."""
    args = cmu_arguments(__doc__).parse_args()
    from dask.distributed import Client
    bags = [str(b) for b in cmu_bags(args.data, args.work)]
    job = FleetJob(dict(read_parameter_file(BASE)), (), str(BASE),
                   SampleSelection(min_height_m=7.0))
    size = dask_batch(len(bags), 2)
    flights = list(enumerate(bags))
    batches: List[Sequence[Tuple[int, str]]] = [flights[i:i + size]
                                                for i in range(0, len(flights), size)]
    print(f'{len(bags)} CMU flights in {len(batches)} batches of {size}, on 2 workers')
    for round_ in range(args.rounds):
        print(f'round {round_ + 1}')
        with ProcessPoolExecutor(2, initializer=one_blas_thread) as pool:
            start = time.perf_counter()
            timings = list(pool.map(timed_batch, batches, [job] * len(batches)))
            print(line('local processes', time.perf_counter() - start, timings))
        for label, settings in CLUSTERS.items():
            with running_cluster(settings) as address, Client(address) as client:
                start = time.perf_counter()
                timings = client.gather(client.map(timed_batch, batches,
                                                   [job] * len(batches), pure=False))
                print(line(label, time.perf_counter() - start, timings))
    return 0


if __name__ == '__main__':
    sys.exit(main())
