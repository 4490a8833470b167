"""``uav-power import-cmu``: the CMU Matrice 100 flights as rosbag2 bags."""

import argparse
from pathlib import Path

from .common import parse_int_list, UsageError
from ..datasets.cmu_m100 import available_flights, convert_flights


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
    for n in flights or sorted(present):
        if (out / f'flight_{n:03d}').exists():
            raise UsageError(f'{out / f"flight_{n:03d}"}: already exists')
    # A DatasetError is an InputError: one line and exit code 2 through the CLI's handler.
    converted = convert_flights(data, out, flights, storage=args.storage)
    dropped = sum(c.dropped_rows for c in converted)
    print(f'wrote {len(converted)} bags to {out}/ ({sum(c.messages for c in converted)} '
          f'messages, {dropped} rows dropped for non-increasing time or missing values)')
    return 0
