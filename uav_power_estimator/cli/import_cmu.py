"""``uav-power import-cmu``: the CMU Matrice 100 flights as rosbag2 bags."""

import argparse
import json
from pathlib import Path
from typing import Dict, List, Tuple

from .common import parse_int_list, UsageError
from ..core.atomic import all_or_nothing, atomic_output
from ..datasets.cmu_m100 import (
    available_flights, convert_flights, DatasetError, flight_path, FlightInfo,
    read_flight_sheet, read_rows, reconstruct_plan)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``import-cmu`` subcommand."""
    parser = subparsers.add_parser(
        'import-cmu', help='convert the CMU DJI Matrice 100 data set to bags',
        description='Convert flights of the CMU Matrice 100 data set (doi:10.1184/R1/'
                    '12683453, CC BY 4.0) into rosbag2 bags with mavros topics.')
    parser.add_argument('data', metavar='DATA_DIR', help='folder with flights.csv and flights/')
    parser.add_argument('--out', required=True, metavar='DIR', help='folder for the bags')
    parser.add_argument('--flights', metavar='N[,N...]', help='flight numbers (default all)')
    parser.add_argument('--storage', choices=('sqlite3', 'mcap'), default='mcap')
    parser.add_argument('--plans', action='store_true',
                        help="also write each flight's QGroundControl plan, flight_NNN.plan, "
                             'reconstructed from what a planner knows before the flight '
                             '(home, turn points, cruise altitude, commanded speed)')
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power import-cmu``; return the exit code."""
    data = Path(args.data)
    if not (data / 'flights.csv').is_file():
        raise UsageError(f'{data}: no flights.csv (not the CMU Matrice 100 data set)')
    flights = parse_int_list(args.flights, '--flights')
    present = set(available_flights(data))
    missing = [n for n in flights or () if n not in present]
    if missing:
        raise UsageError(f'{data}: no flight {missing[0]} (flights/flight_'
                         f'{missing[0]:03d}.csv.gz)')
    out = Path(args.out)
    numbers = flights or sorted(present)
    for n in numbers:
        targets = [out / f'flight_{n:03d}'] + ([out / f'flight_{n:03d}.plan']
                                               if args.plans else [])
        for target in targets:
            if target.exists() or target.is_symlink():
                raise UsageError(f'{target}: already exists')
    # A DatasetError is an InputError: one line and exit code 2 through the CLI's handler.
    sheet = read_flight_sheet(data)
    with all_or_nothing():
        converted = convert_flights(data, out, flights, storage=args.storage, sheet=sheet)
        plans, skipped = (_write_plans(data, out, numbers, sheet) if args.plans
                          else (0, {}))
    for n in numbers:
        for correction in sheet[n].corrections if n in sheet else ():
            print(f'flight sheet: {correction}')
    dropped = sum(c.dropped_rows for c in converted)
    print(f'wrote {len(converted)} bags to {out}/ ({sum(c.messages for c in converted)} '
          f'messages, {dropped} rows dropped for non-increasing time or missing values)'
          + (f'; {plans} plans' if args.plans else '')
          + ''.join(f' (no plan for flights {", ".join(map(str, without))}: {reason})'
                    for reason, without in skipped.items()))
    return 0


def _write_plans(data: Path, out: Path, numbers: List[int], sheet: Dict[int, FlightInfo]
                 ) -> Tuple[int, Dict[str, List[int]]]:
    """
    Write ``flight_NNN.plan`` for each flight with a route; return (count, skipped).

    A flight whose flight sheet lacks what a plan needs (a commanded speed, a cruise
    altitude) keeps its bag and gets no plan: ``skipped`` lists it by reason.
    """
    written = 0
    skipped: Dict[str, List[int]] = {}
    for n in numbers:
        info = sheet.get(n)
        if info is None or not info.commanded_speed_mps > 0.0:
            skipped.setdefault('no commanded speed, no route', []).append(n)
            continue
        try:
            plan = reconstruct_plan(read_rows(flight_path(data, n)), info)
        except DatasetError as error:
            # 'flight N: no cruise altitude in the flight sheet' names the reason after N.
            skipped.setdefault(str(error).split(': ', 1)[-1], []).append(n)
            continue
        with atomic_output(out / f'flight_{n:03d}.plan', option='--plans') as stream:
            json.dump(plan, stream, indent=4)
            stream.write('\n')
        written += 1
    return written, skipped
