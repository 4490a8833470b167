#!/usr/bin/env python3
"""
Run the test suite many times in a row and count what failed, on a quiet or a loaded machine.

Each run is a fresh ``pytest`` process; its conftest gives every test a ROS domain of its
own (test/conftest.py), so that neither tests nor runs see each other's DDS traffic. With
``--load K``, K busy loops (one process each) keep the cores busy for the whole of the
loaded runs: ``--loaded-runs M`` makes the last M of the runs loaded, so ``--runs 30
--loaded-runs 10 --load 2`` is the proof that issue 15 asks for.
``--random-order`` passes ``-p randomly`` when pytest-randomly is installed (not a
dependency of the project; the runs say when it is missing).

It prints one line per run (result, wall time, failed tests) and a summary: runs, failures,
and how often each failing test failed. The exit code is 1 when any run failed.

DDS stays on this machine: every run gets the variables of the network rule.

Usage: python tools/repeat_suite.py [--runs N] [--loaded-runs M] [--load K]
       [--random-order] [-- PYTEST ARGS...]
"""

import argparse
import collections
import importlib.util
import multiprocessing
import os
from pathlib import Path
import re
import subprocess
import sys
import time
from typing import Dict, List, Optional, Sequence, Tuple

ROOT = Path(__file__).resolve().parents[1]
FAILED_LINE = re.compile(r'^(?:FAILED|ERROR) (\S+)')


def _burn() -> None:  # pragma: no cover - a CPU hog, killed by the parent
    while True:
        pass


def _run_once(pytest_args: Sequence[str], *,
              random_order: bool) -> Tuple[int, float, List[str], str]:
    """Run the suite once; return (exit code, seconds, failed test ids, output tail)."""
    env = dict(os.environ, FASTDDS_BUILTIN_TRANSPORTS='SHM',
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    command = [sys.executable, '-m', 'pytest', '-q', '-rfE', '-p', 'no:cacheprovider']
    if random_order:
        command += ['-p', 'randomly']
    command += list(pytest_args)
    start = time.monotonic()
    done = subprocess.run(command, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    seconds = time.monotonic() - start
    failed = [m.group(1) for m in map(FAILED_LINE.match, done.stdout.splitlines()) if m]
    return done.returncode, seconds, failed, '\n'.join(done.stdout.splitlines()[-40:])


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the suite repeatedly and print what failed."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--runs', type=int, default=10, help='runs in all (default 10)')
    parser.add_argument('--loaded-runs', type=int, default=0,
                        help='how many of the last runs are loaded (default 0)')
    parser.add_argument('--load', type=int, default=os.cpu_count() or 1,
                        help='busy loops during loaded runs (default: one per core)')
    parser.add_argument('--random-order', action='store_true',
                        help='shuffle the test order with pytest-randomly')
    parser.add_argument('--log', type=Path, help="append each failed run's output here")
    parser.add_argument('pytest_args', nargs='*', help='passed to pytest (after --)')
    args = parser.parse_args(argv)
    if args.runs < 1 or not 0 <= args.loaded_runs <= args.runs or args.load < 0:
        parser.error('need --runs >= 1, 0 <= --loaded-runs <= --runs and --load >= 0')
    if args.random_order and importlib.util.find_spec('pytest_randomly') is None:
        parser.error('--random-order needs pytest-randomly (pip install pytest-randomly)')

    counts: Dict[str, int] = collections.Counter()
    failed_runs = 0
    hogs: List[multiprocessing.Process] = []
    try:
        for index in range(args.runs):
            loaded = index >= args.runs - args.loaded_runs
            if loaded and not hogs:
                hogs = [multiprocessing.Process(target=_burn, daemon=True)
                        for _ in range(args.load)]
                for hog in hogs:
                    hog.start()
            code, seconds, failed, tail = _run_once(args.pytest_args,
                                                    random_order=args.random_order)
            failed_runs += code != 0
            counts.update(failed)
            what = 'passed' if code == 0 else f'FAILED (exit {code}): {" ".join(failed)}'
            print(f'run {index + 1:3d}/{args.runs} {"loaded" if loaded else "quiet "} '
                  f'{seconds:6.1f} s  {what}', flush=True)
            if code != 0 and args.log:
                with args.log.open('a', encoding='utf-8') as log:
                    log.write(f'===== run {index + 1} (exit {code})\n{tail}\n')
    finally:
        for hog in hogs:
            hog.terminate()
    quiet = args.runs - args.loaded_runs
    print(f'{args.runs} runs ({quiet} quiet, {args.loaded_runs} loaded with {args.load} busy '
          f'loops): {args.runs - failed_runs} passed, {failed_runs} failed')
    for test, count in counts.most_common():
        print(f'  {count:3d} x {test}')
    return 1 if failed_runs else 0


if __name__ == '__main__':
    sys.exit(main())
