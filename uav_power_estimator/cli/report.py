"""``uav-power report``: a flight's energy as one interactive page that opens offline."""

import argparse
from pathlib import Path
from typing import Any, Dict, List, Tuple

from .common import add_params_arguments, flight_config, UsageError
from ..core.atomic import (
    all_or_nothing, atomic_output, check_distinct, output_folder, output_target)
from ..core.config import config_from_mapping
from ..core.mission.plan import read_mission
from ..sources.bags.reader import BagError

#: The fleet page's name in ``--out``.
INDEX = 'report.html'


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``report`` subcommand."""
    parser = subparsers.add_parser(
        'report', help="a flight's energy report: one self-contained interactive page",
        description="Replay flights through the node's estimator and write, per flight, "
                    'one self-contained HTML page (Bokeh, inlined: it fetches nothing): '
                    'the power by phase, the energy by phase, the time and range left as '
                    'the node would have said them beside what the flight had, the battery, '
                    'the track, and with --mission the energy to finish and the return '
                    'margin.')
    parser.add_argument('flights', nargs='+', metavar='FLIGHT',
                        help='a bag, a PX4 ULog or an ArduPilot DataFlash log')
    add_params_arguments(parser)
    parser.add_argument('--html', metavar='OUT.html', help='the page of one FLIGHT')
    parser.add_argument('--out', metavar='DIR',
                        help=f'one page per FLIGHT (NAME.html) and {INDEX}, which lists them')
    parser.add_argument('--mission', metavar='PLAN',
                        help='the plan the flights flew (QGroundControl .plan, waypoint CSV '
                             'or YAML)')
    parser.set_defaults(run=run)


def _pages(args: argparse.Namespace) -> List[Tuple[Path, Path]]:
    """Return (flight, page) pairs, and check the outputs."""
    flights = [Path(f) for f in args.flights]
    if (args.html is None) == (args.out is None):
        raise UsageError('give --html OUT.html (one FLIGHT) or --out DIR')
    if args.html is not None:
        if len(flights) != 1:
            raise UsageError(f'--html takes one FLIGHT, got {len(flights)}: use --out DIR')
        return [(flights[0], Path(args.html))]
    names = [f.name.rstrip('/') or f.resolve().name for f in flights]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise UsageError(f'--out: two flights are named {twice[0]}')
    return [(f, Path(args.out) / f'{Path(n).stem}.html') for f, n in zip(flights, names)]


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power report``; return the exit code."""
    from ..jobs.report_data import flight_report, power_mape_pct
    from ..jobs.report_page import index_html, write_flight_page
    pages = _pages(args)
    inputs: List[Tuple[str, Any]] = [('FLIGHT', f) for f, _ in pages]
    inputs.append(('--params', args.params))
    if args.mission:
        inputs.append(('--mission', args.mission))
    outputs = [('--html' if args.html else '--out', page) for _, page in pages]
    if args.out:
        outputs.append(('--out', Path(args.out) / INDEX))
    check_distinct(inputs, outputs)
    if args.out:
        output_folder(args.out, option='--out')
    for option, page in outputs:
        output_target(page, option=option)
    for flight, _ in pages:
        if not flight.exists():
            raise BagError(f'{flight}: no such flight')
    mission = read_mission(args.mission) if args.mission else None
    entries: List[Dict[str, Any]] = []
    reports = []
    for flight, page in pages:
        config = flight_config(args, flight)
        # The page is the only output: the replay inside writes no learned file.
        config = config_from_mapping(dict(config.values, **{'learning.output_file': ''}),
                                     source=config.source)
        reports.append((flight, page, config, flight_report(flight, config,
                                                            mission=mission)))
    with all_or_nothing():
        for flight, page, config, report in reports:
            size = write_flight_page(report, config, page, source=str(args.params),
                                     option='--html' if args.html else '--out')
            energy = sum(p['energy_wh'] for p in report.phases.values())
            entries.append({'flight': flight.name, 'page': page.name,
                            'duration_s': round(float(report.columns['stamp_s'][-1]
                                                      - report.columns['stamp_s'][0]), 1),
                            'energy_wh': round(energy, 2),
                            'power_mape_pct': power_mape_pct(report)})
            print(f'{flight}: wrote {page} ({size / 1e6:.2f} MB)')
        if args.out:
            with atomic_output(Path(args.out) / INDEX, option='--out') as stream:
                stream.write(index_html(entries))
            print(f'wrote {Path(args.out) / INDEX} ({len(entries)} flights)')
    return 0
