"""``uav-power report``: a flight's energy as one interactive page that opens offline."""

import argparse
from pathlib import Path
import tempfile
from typing import Any, Dict, List, Sequence, Tuple

from .common import (
    add_params_arguments, add_topic_arguments, flight_config, topic_names, UsageError)
from ..core.atomic import (
    all_or_nothing, atomic_output, check_distinct, output_folder, output_target,
    scratch_outputs)
from ..core.config import config_from_mapping, read_parameter_file
from ..core.errors import InputError, ParameterError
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
    add_topic_arguments(parser)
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
        reports.append((flight, page, config, flight_report(
            flight, config, mission=mission, topics=topic_names(args))))
    index, note = _fleet_index(args, pages) if args.out else ('', '')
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
        index = index or index_html(entries)
        if args.out:
            with atomic_output(Path(args.out) / INDEX, option='--out') as stream:
                stream.write(index)
            print(f'wrote {Path(args.out) / INDEX} ({len(entries)} flights{note})')
    return 0


def _fleet_index(args: argparse.Namespace, pages: Sequence[Tuple[Path, Path]]
                 ) -> Tuple[str, str]:
    """
    Return the fleet's page of the flights (as ``fleet --out`` writes it), and a note.

    The flags compare each flight with a fit over these flights, as ``fleet`` does (with
    its default options; nothing of the fit is written). Where that fit cannot be made
    (too few samples in the air, say), the page is the sortable list of the flights, and
    the note says why.
    """
    from ..jobs.fleet import Engine, FleetJob, map_reduce, SampleStore
    from ..jobs.fleet_page import fleet_page_html
    from ..jobs.report_page import software_version
    values = read_parameter_file(args.params)
    with tempfile.TemporaryDirectory(prefix='uav_power_report_fleet_') as folder:
        store = SampleStore(Path(folder) / 'samples')
        try:
            with Engine(jobs=1) as engine, scratch_outputs():
                result = map_reduce(engine, [str(f) for f, _ in pages],
                                    FleetJob(dict(values), tuple(args.param),
                                             str(args.params)), store)
        except (InputError, ParameterError, ValueError) as error:  # LinAlgError is one
            return '', f'; no fleet fit ({" ".join(str(error).split())}): the list only'
        finally:
            store.remove()
    names = {flight.name.rstrip('/') or flight.resolve().name: page.name
             for flight, page in pages}
    html = fleet_page_html(result.rows, result.summary, result.failed,
                           source=str(args.params),
                           fitted='none written (the flags compare with a fit over these '
                                  'flights)', version=software_version(),
                           pages={row.name: names.get(Path(row.file).name, '')
                                  for row in result.rows})
    return html, f', {result.summary.get("flagged", 0)} flagged'
