#!/usr/bin/env python3
"""
How ``uav-power fleet`` scales: wall time on the CMU flights, memory on a growing fleet.

1. The CMU Matrice 100 flights as bags (``--work``, made from ``--data`` with
   ``uav-power import-cmu`` when missing): the wall time of ``fleet`` serially, with
   ``--jobs 2``, and on a 2-worker Dask ``LocalCluster`` (127.0.0.1, started and warmed
   before its run's clock, closed after it), each in its own process; beside it, in the
   same run, the plain rosbags read loop over the same bags
   (``AnyReader.messages`` and ``deserialize`` of every message, as
   ``benchmarks/bag_throughput.py`` times it). The Dask cluster runs twice a round: with
   Dask's default settings, and with the settings docs/fleet.md suggests for a small
   cluster that shares its cores with the client (:data:`SMALL_CLUSTER`: no statistical
   profiler, slower memory and system monitors). The runs' outputs must be identical.
   Besides the medians, the speed-up and the overheads are given as the median of each
   round's ratio, which the machine's slow and fast spells move less. Beside them, the
   ceiling of the speed-up on this machine: the map's own work (``map_flight`` over the
   same bags, after the imports) in one process and in a bare pool of two.
2. A synthetic fleet of short flights (60 s each), 100 and then 1,000 of them: the peak
   resident memory of the client (``fleet --jobs 2``, its own ru_maxrss as it reports it)
   and of its workers (the largest they report after a flight). Flat means the
   1,000-flight figures stay within a few MB of the 100-flight ones.
3. At fleet scale (``--repeat K``, default 5): the CMU bags K times over (hard-linked
   copies, each a flight of its own), ``fleet`` serially, with ``--jobs 2`` and on the
   small-cluster Dask cluster, round by round: the speed-up once the flights' work
   outweighs the run's fixed costs (the start-up, the imports and the fit, about 1 s that
   a second process cannot share).
4. The extrapolation: from the measured cost per flight, the cores and wall time that
   100,000 flights need.

Goals: 2 workers at least 1.8x faster than serial; Dask at most 10 % over local
processes; the serial cost per flight at most 1.2x the plain read loop's.

Usage: python benchmarks/fleet_scale.py [--data ../shared/data/cmu_m100] [--work DIR]
       [--rounds N] [--sizes 100,1000] [--repeat K]
"""

import argparse
import contextlib
import os
from pathlib import Path
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Dict, Iterator, List, Sequence, Tuple

from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.sources.bags.synthetic import Segment, write_flight

ROOT = Path(__file__).resolve().parents[1]

BIN = Path(sys.executable).parent
BASE = ROOT / 'config' / 'dji_matrice100_base.yaml'
#: The fleet's arguments: its map and its reduce, without the choice by replay, whose cost
#: (a fixed number of replays, whatever the fleet's size) docs/fleet.md gives.
FLEET_ARGS = ['--params', str(BASE), '--min-height', '7', '--choose', 'none']
#: Dask settings for a small cluster whose workers share their cores with the client and
#: the scheduler: the workers' statistical profiler (a thread sampling every 10 ms) off,
#: their memory monitor every second (100 ms), their system monitor every 2 s (0.5 s), and
#: every event loop's tick (which measures how long the loop was blocked) every second
#: (20 ms: 50 wake-ups a second in each process, which take a worker's GIL from its task).
SMALL_CLUSTER = {'distributed.worker.profile.enabled': False,
                 'distributed.worker.memory.monitor-interval': '1s',
                 'distributed.admin.system-monitor.interval': '2s',
                 'distributed.admin.tick.interval': '1s'}
#: The runs of a round, and what each is called.
RUNS = {'serial': 'fleet, serial', 'jobs2': 'fleet --jobs 2',
        'dask': 'fleet on a 2-worker Dask LocalCluster',
        'dask_small': '  the same, small-cluster settings'}
#: The runs on a Dask cluster, and the settings its workers start with.
CLUSTERS: Dict[str, Dict[str, object]] = {'dask': {}, 'dask_small': SMALL_CLUSTER}


def _timed(command: Sequence[str]) -> Tuple[float, float, str]:
    """Run a command; return (wall s, its own peak resident memory MB, its stderr)."""
    start = time.perf_counter()
    process = subprocess.Popen(list(command), stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
    _pid, status, usage = os.wait4(process.pid, 0)
    wall = time.perf_counter() - start
    stderr = process.stderr.read() if process.stderr else ''
    if os.waitstatus_to_exitcode(status) not in (0, 1):
        raise SystemExit(f'{command[:3]} failed: {stderr[-400:]}')
    return wall, usage.ru_maxrss / 1024.0, stderr


def _reported(pattern: str, stderr: str) -> float:
    """Return the figure a ``fleet`` run reported on stderr (the pattern's group)."""
    found = re.search(pattern, stderr)
    if found is None:
        raise SystemExit(f'fleet did not report {pattern!r}: {stderr[-400:]}')
    return float(found.group(1))


def wall_steps(stderr: str) -> Dict[str, float]:
    """Return the steps' wall times that ``uav-power fleet`` reports on stderr."""
    found = re.search(r'wall time: (.*)', stderr)
    if found is None:
        raise SystemExit(f'fleet reported no wall time: {stderr[-400:]}')
    return {step: float(value) for step, value in
            re.findall(r'(\w+) ([0-9.]+) s', found.group(1))}


def read_loop(bags: Sequence[Path]) -> float:
    """Return the wall time of the plain rosbags read loop over the bags (in a child)."""
    code = ('import sys\nfrom rosbags.highlevel import AnyReader\n'
            'for path in sys.argv[1:]:\n'
            '    with AnyReader([__import__("pathlib").Path(path)]) as reader:\n'
            '        for connection, _t, raw in reader.messages():\n'
            '            reader.deserialize(raw, connection.msgtype)\n')
    return _timed([sys.executable, '-c', code, *map(str, bags)])[0]


#: The child of :func:`bare_map`: ``map_flight`` over the bags, here or in a pool of N.
_BARE_MAP = """
from concurrent.futures import ProcessPoolExecutor
import sys, time
from uav_power_estimator.cli.common import read_parameter_file
from uav_power_estimator.core.selection import SampleSelection
from uav_power_estimator.jobs.fleet import FleetJob, map_flight, one_blas_thread
jobs, params, bags = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
job = FleetJob(dict(read_parameter_file(params)), (), params, SampleSelection(min_height_m=7.0))
start = time.perf_counter()
if jobs == 1:
    outcomes = [map_flight(i, bag, job) for i, bag in enumerate(bags)]
else:
    with ProcessPoolExecutor(jobs, initializer=one_blas_thread) as pool:
        outcomes = list(pool.map(map_flight, range(len(bags)), bags, [job] * len(bags)))
print(time.perf_counter() - start)
"""


def bare_map(bags: Sequence[Path], jobs: int) -> float:
    """
    Return the wall time of the fleet's map alone: ``map_flight`` over the bags.

    In a child, after its imports, in that process (``jobs`` 1) or in a bare pool of
    ``jobs`` processes, with no store, window, reduce or outputs: what the machine gives
    the flights' own work, the ceiling of the command's speed-up.
    """
    done = subprocess.run([sys.executable, '-c', _BARE_MAP, str(jobs), str(BASE),
                           *map(str, bags)], capture_output=True, text=True, check=True,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))
    return float(done.stdout.split()[-1])


def cmu_bags(data: Path, work: Path) -> List[Path]:
    """Return the CMU flights as bags, converting them into ``work`` when missing."""
    bags = sorted(p for p in work.glob('flight_*') if p.is_dir()) if work.is_dir() else []
    if not bags:
        subprocess.run([str(BIN / 'uav-power'), 'import-cmu', str(data), '--out', str(work),
                        '--plans'], check=True)
        bags = sorted(p for p in work.glob('flight_*') if p.is_dir())
    return bags


def synthetic_fleet(folder: Path, count: int) -> List[Path]:
    """Write ``count`` short flights (60 s: take-off, hover, cruise, landing)."""
    model = build_power_model(load_config(ROOT / 'config' / 'dji_matrice100.yaml'))
    paths = []
    for i in range(count):
        path = folder / f'flight_{i:05d}'
        if not path.exists():
            write_flight(path, model, [
                Segment(3.0, ground=True), Segment(10.0, vertical_mps=2.0), Segment(10.0),
                Segment(25.0, horizontal_mps=6.0 + i % 5), Segment(9.0, vertical_mps=-2.0),
                Segment(3.0, ground=True)], storage='mcap', seed=i,
                start_s=1_700_000_000.0 + 3600.0 * i)
        paths.append(path)
    return paths


def repeated_fleet(bags: Sequence[Path], times: int) -> List[Path]:
    """
    Return the bags ``times`` over, as hard-linked copies (each a flight of its own).

    Made afresh each run (links cost little), so that they are never an older conversion's.
    """
    folder = Path(tempfile.gettempdir()) / 'fleet_bench_repeat'
    shutil.rmtree(folder, ignore_errors=True)
    paths = []
    for copy in range(times):
        for bag in bags:
            target = folder / f'r{copy}_{bag.name}'
            shutil.copytree(bag, target, copy_function=_link)
            paths.append(target)
    return paths


def _link(source: str, target: str) -> None:
    """Hard-link a file, or copy it where links cannot be made."""
    try:
        os.link(source, target)
    except OSError:
        shutil.copy2(source, target)


def _load_fleet() -> None:
    """Import what a fleet's tasks need, as an earlier job would have (on each Dask worker)."""
    from uav_power_estimator.jobs.fleet import warm_up, warm_up_outputs
    warm_up()
    warm_up_outputs()


@contextlib.contextmanager
def running_cluster(settings: Dict[str, object]) -> Iterator[str]:
    """
    Run a 2-worker LocalCluster on 127.0.0.1 for one timed run; yield its address.

    ``settings`` are Dask configuration values its workers start with.

    It stands for an existing cluster: started before the clock and warmed (its workers
    have imported the package, scipy, matplotlib and pyarrow, as after an earlier job),
    and closed after, so that its idle processes (about 12 % of a core) do not slow the
    other runs.
    """
    import dask
    from dask.distributed import Client, LocalCluster
    with dask.config.set(settings), LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host='127.0.0.1',
            dashboard_address=None) as cluster:
        with Client(cluster) as client:
            client.run(_load_fleet)
        yield cluster.scheduler_address


def cmu_arguments(doc: str) -> argparse.ArgumentParser:
    """Return a benchmark's parser: ``--data`` and ``--work`` (:func:`cmu_bags`), ``--rounds``."""
    parser = argparse.ArgumentParser(description=doc.split('\n\n')[0])
    parser.add_argument('--data', type=Path, default=ROOT.parent / 'shared' / 'data' /
                        'cmu_m100')
    parser.add_argument('--work', type=Path, default=Path(tempfile.gettempdir()) / 'cmu_work')
    parser.add_argument('--rounds', type=int, default=3)
    return parser


def fleet_run(fleet: Sequence[str], name: str, target: Path) -> Tuple[float, str]:
    """
    Run ``fleet`` into ``target`` (emptied first) as run ``name`` of :data:`RUNS` does.

    Serially, with ``--jobs 2``, or on a cluster of :data:`CLUSTERS` started for the run.
    Return its wall time and its stderr.
    """
    shutil.rmtree(target, ignore_errors=True)
    if name in CLUSTERS:
        with running_cluster(CLUSTERS[name]) as address:
            wall, _peak, stderr = _timed([*fleet, '--out', str(target), '--scheduler',
                                          address])
    else:
        extra = ['--jobs', '2'] if name == 'jobs2' else []
        wall, _peak, stderr = _timed([*fleet, '--out', str(target), *extra])
    return wall, stderr


def same_outputs(folders: Sequence[Path]) -> bool:
    """Tell whether the runs wrote the same fitted file and the same flights.csv."""
    return len({(folder / 'fitted.yaml').read_text() + (folder / 'flights.csv').read_text()
                for folder in folders}) == 1


def by_round(times: Dict[str, List[float]], a: str, b: str) -> List[float]:
    """Return run a's time over run b's, round by round."""
    return [x / y for x, y in zip(times[a], times[b])]


def fleet_scale_speed_up(bags: Sequence[Path], repeat: int, rounds: int, out: Path) -> None:
    """
    Print the speed-up of ``--jobs 2`` over serial on the bags ``repeat`` times over.

    And the overhead of a 2-worker Dask cluster with the small-cluster settings, as in the
    first part; the outputs of the three runs must be identical.
    """
    flights = repeated_fleet(bags, repeat)
    fleet = [str(BIN / 'uav-power'), 'fleet', *map(str, flights), *FLEET_ARGS]
    names = ('serial', 'jobs2', 'dask_small')
    walls: Dict[str, List[float]] = {name: [] for name in names}
    maps: Dict[str, List[float]] = {name: [] for name in names}
    for _ in range(rounds):
        for name in names:
            wall, stderr = fleet_run(fleet, name, out / f'repeat_{name}')
            walls[name].append(wall)
            maps[name].append(wall_steps(stderr)['map'])
    same = same_outputs([out / f'repeat_{name}' for name in names])
    median = {name: statistics.median(values) for name, values in walls.items()}
    speed = by_round(walls, 'serial', 'jobs2')
    print(f'\nAt fleet scale: the {len(bags)} CMU bags {repeat} times over, {len(flights)} '
          f'flights, median of {rounds} rounds (wall s)')
    print(f'  fleet, serial {median["serial"]:7.2f}, --jobs 2 {median["jobs2"]:7.2f}, Dask '
          f'(small-cluster settings) {median["dask_small"]:7.2f}')
    print('  speed-up with 2 processes, each round: ' + ', '.join(f'{r:.2f}x' for r in speed))
    print(f'  speed-up with 2 processes: {median["serial"] / median["jobs2"]:.2f}x of the '
          f'medians, {statistics.median(speed):.2f}x round by round (goal >= 1.8); the map '
          f'alone {statistics.median(by_round(maps, "serial", "jobs2")):.2f}x round by round')
    dask = statistics.median(by_round(walls, 'dask_small', 'jobs2'))
    print(f'  Dask over local processes, small-cluster settings: '
          f'{100 * (median["dask_small"] / median["jobs2"] - 1):+.1f} % of the medians, '
          f'{100 * (dask - 1):+.1f} % round by round (goal <= 10 %)')
    print(f'  outputs of the three identical: {same}')


def main() -> int:
    """Print the figures; return 0."""
    parser = cmu_arguments(__doc__)
    parser.add_argument('--sizes', default='100,1000')
    parser.add_argument('--repeat', type=int, default=5,
                        help='the CMU bags this many times over for the fleet-scale '
                             'speed-up (0: skip it)')
    args = parser.parse_args()
    bags = cmu_bags(args.data, args.work)
    out = Path(tempfile.mkdtemp(prefix='fleet_bench_'))
    fleet = [str(BIN / 'uav-power'), 'fleet', *map(str, bags), *FLEET_ARGS]
    times: Dict[str, List[float]] = {name: [] for name in ('loop', 'bare1', 'bare2', *RUNS)}
    steps: Dict[str, List[Dict[str, float]]] = {name: [] for name in RUNS}
    for _ in range(args.rounds):
        times['loop'].append(read_loop(bags))
        for jobs in (1, 2):
            times[f'bare{jobs}'].append(bare_map(bags, jobs))
        for name in RUNS:
            wall, stderr = fleet_run(fleet, name, out / name)
            times[name].append(wall)
            steps[name].append(wall_steps(stderr))
    same = same_outputs([out / name for name in RUNS])
    median = {name: statistics.median(values) for name, values in times.items()}

    def ratio(a: str, b: str) -> float:
        """Return the median over rounds of run a's time over run b's in the same round."""
        return statistics.median(by_round(times, a, b))

    def paired(name: str) -> float:
        """Return the median over rounds of the run's time over --jobs 2's, less 1, %."""
        return 100 * (ratio(name, 'jobs2') - 1)

    n = len(bags)
    print(f'CMU flights as bags: {n}, median of {args.rounds} rounds (wall s)')
    for name, label in (('loop', 'plain rosbags read loop (deserialize every message)'),
                        *RUNS.items()):
        print(f'  {label:55s} {median[name]:7.2f}   per flight {1000 * median[name] / n:6.1f} ms')
    print(f'  speed-up with 2 processes: {median["serial"] / median["jobs2"]:.2f}x of the '
          f'medians, {ratio("serial", "jobs2"):.2f}x round by round (goal >= 1.8)')
    print(f'  the map alone in a bare pool (map_flight, after the imports): '
          f'{median["bare1"]:.2f} s in one process, {median["bare2"]:.2f} s in two: '
          f'{median["bare1"] / median["bare2"]:.2f}x of the medians, '
          f'{ratio("bare1", "bare2"):.2f}x round by round (the ceiling of the speed-up)')
    for name, label in (('dask', 'default settings'), ('dask_small', 'small-cluster settings')):
        print(f'  Dask over local processes, {label}: '
              f'{100 * (median[name] / median["jobs2"] - 1):+.1f} % of the medians, '
              f'{paired(name):+.1f} % round by round (goal <= 10 %)')
    print(f'  serial per flight over the read loop: {median["serial"] / median["loop"]:.2f}x '
          '(goal <= 1.2)')
    print(f'  outputs of every run identical: {same}')
    print('  where the time goes (median s; the rest is start-up and imports):')
    for name in RUNS:
        cells = {step: statistics.median(run[step] for run in steps[name])
                 for step in steps[name][0]}
        rest = median[name] - sum(cells.values())
        shown = ', '.join(f'{step} {value:5.2f}' for step, value in cells.items())
        print(f'    {name:10s} {shown}, rest {rest:5.2f}')
    if args.repeat > 0:
        fleet_scale_speed_up(bags, args.repeat, args.rounds, out)
    print('\nSynthetic fleet of 60 s flights, fleet --jobs 2: peak resident memory')
    memory = {}
    for size in (int(s) for s in args.sizes.split(',')):
        folder = Path(tempfile.gettempdir()) / 'fleet_bench_synthetic'
        folder.mkdir(exist_ok=True)
        flights = synthetic_fleet(folder, size)
        target = out / f'synthetic_{size}'
        wall, _tree, stderr = _timed([
            str(BIN / 'uav-power'), 'fleet', *map(str, flights), '--params',
            str(ROOT / 'config' / 'dji_matrice100.yaml'), '--min-height', '3', '--out',
            str(target), '--jobs', '2'])
        worker = _reported(r'worker peak memory: ([0-9.]+) MB', stderr)
        # Its own ru_maxrss: wait4's would be the largest of it and its workers.
        client = _reported(r'client peak memory: ([0-9.]+) MB', stderr)
        memory[size] = (client, worker, wall)
        print(f'  {size:5d} flights: client {client:6.1f} MB, worker {worker:6.1f} MB, '
              f'wall {wall:6.1f} s ({1000 * wall / size:.1f} ms a flight)')
    per_flight = median['jobs2'] * 2 / n  # core-seconds a CMU flight costs
    many = 100_000
    print(f'\nExtrapolation to {many:,} CMU-like flights: {per_flight:.3f} core-s each, '
          f'{per_flight * many / 3600:.1f} core-hours; on 2 cores '
          f'{per_flight * many / 2 / 3600:.1f} h, on 32 cores '
          f'{per_flight * many / 32 / 3600:.2f} h, plus the fit (one process, '
          "bounded by the fit's sample cap)")
    return 0


if __name__ == '__main__':
    sys.exit(main())
