"""``uav-power fleet``: fit and report on many flights, in parallel or on a Dask cluster."""

import argparse
import csv
import glob
import math
from pathlib import Path
import sys
import time
from typing import Any, Dict, List, Sequence

from .common import add_params_arguments, add_topic_arguments, topic_names, UsageError
from .fit import add_fit_options, choice_settings, fit_settings
from ..core.atomic import all_or_nothing, atomic_output, check_distinct, output_folder
from ..core.config import config_from_mapping, read_parameter_file
from ..core.errors import InputError
from ..core.fleet_report import DEFAULT_FLAG_SD
from ..core.jsonfile import write_json
from ..core.yamlfile import read_parameter_notes, write_parameter_file
from ..jobs.choose import choices_header
from ..sources.progress import progress_bar

#: Exit code when some flights could not be read (the rest are reported).
EXIT_SOME_FAILED = 1
#: The files written into --out.
FITTED, REPORT, CSV_FILE, PARQUET_FILE, PLOTS, PAGE, PAGES = (
    'fitted.yaml', 'fit_report.json', 'flights.csv', 'flights.parquet', 'plots',
    'report.html', 'flights')
_GLOB = set('*?[')


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``fleet`` subcommand."""
    parser = subparsers.add_parser(
        'fleet', help='fit and report on a fleet of flights, in parallel or on Dask',
        description='Read many flights (bags, ULogs, DataFlash logs) in parallel, fit the '
                    'airframe to all of them as uav-power fit does, and report on each '
                    'flight against the fleet model, flagging those that drew far more or '
                    'less than it says.')
    parser.add_argument('flights', nargs='+', metavar='FLIGHT',
                        help='flights: bags, logs, folders holding them, or glob patterns')
    add_params_arguments(parser)
    parser.add_argument('--out', required=True, metavar='DIR',
                        help=f'output folder: {FITTED}, {REPORT}, {CSV_FILE}, '
                             f"{PARQUET_FILE}, {PLOTS}/, and the fleet's page {PAGE}")
    parser.add_argument('--pages', action='store_true',
                        help=f"also write each flight's page into DIR/{PAGES}/ (as uav-power "
                             "report, with the fitted file), linked from the fleet's page; "
                             'it replays every flight once more')
    parser.add_argument('--jobs', type=int, default=1, metavar='N',
                        help='local worker processes (default 1: in this process)')
    parser.add_argument('--scheduler', metavar='ADDRESS',
                        help='a Dask distributed scheduler (tcp://HOST:PORT): its workers '
                             'read the flights, which they must reach at the same paths')
    parser.add_argument('--flag-sd', type=float, default=DEFAULT_FLAG_SD, metavar='K',
                        help='flag a flight whose energy, hover or forward-flight bias lies '
                             'more than K robust standard deviations from the fleet median '
                             f'(default {DEFAULT_FLAG_SD:g})')
    add_topic_arguments(parser)
    add_fit_options(parser)
    parser.set_defaults(run=run)


def _is_flight(path: Path) -> bool:
    from ..sources.logs import is_flight_log
    if path.is_dir():
        # A bag has its metadata.yaml; a folder of loose .mcap or .db3 files holds flights.
        return (path / 'metadata.yaml').is_file()
    return path.suffix in ('.bag', '.mcap', '.db3') or is_flight_log(path)


#: The scheme a Dask scheduler is reached by here (the others need set-up of their own).
SCHEDULER_SCHEME = 'tcp'


def check_scheduler(address: str) -> str:
    """
    Return a ``--scheduler`` address as Dask takes it: ``tcp://HOST:PORT`` (or HOST:PORT).

    :raises UsageError: one line for another scheme, no host, or a port that is not 1 to
        65535.
    """
    scheme, sep, rest = address.partition('://')
    if not sep:
        scheme, rest = SCHEDULER_SCHEME, address
    if scheme != SCHEDULER_SCHEME:
        raise UsageError(f'--scheduler {address!r}: scheme {scheme!r} is not supported '
                         f'(expected {SCHEDULER_SCHEME}://HOST:PORT)')
    host, colon, port = rest.rpartition(':')
    host = host.strip('[]')
    if not colon or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise UsageError(f'--scheduler {address!r}: expected {SCHEDULER_SCHEME}://HOST:PORT '
                         'with a port from 1 to 65535')
    return f'{SCHEDULER_SCHEME}://{rest}'


def expand_flights(arguments: Sequence[str]) -> List[str]:
    """
    Return the flights the arguments name, in order, each once.

    A glob pattern expands (sorted); a folder that is not itself a bag stands for the
    flights inside it (bags and logs, sorted, not recursing into the bags).

    :raises UsageError: for an argument that names nothing.
    """
    found: List[str] = []
    for argument in arguments:
        matches = (sorted(glob.glob(argument)) if _GLOB & set(argument)
                   and not Path(argument).exists() else [argument])
        if not matches:
            raise UsageError(f'FLIGHT {argument}: the pattern matches nothing')
        for match in matches:
            path = Path(match)
            if not path.exists():
                raise UsageError(f'FLIGHT {match}: no such file or folder')
            if path.is_dir() and not _is_flight(path):
                inside = [str(p) for p in sorted(path.iterdir()) if _is_flight(p)]
                if not inside:
                    raise UsageError(f'FLIGHT {match}: no bag or flight log in the folder')
                found += inside
            else:
                found.append(match)
    unique: List[str] = []
    seen = set()
    for flight in found:
        key = str(Path(flight).resolve())
        if key not in seen:
            seen.add(key)
            unique.append(flight)
    return unique


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power fleet``; return the exit code."""
    from ..jobs.fleet import (
        Engine, FleetJob, local_workers, map_reduce, peak_memory_mb, SampleStore)
    selection, thresholds = fit_settings(args)
    stages, choice_flights = choice_settings(args)
    if args.jobs < 1:
        raise UsageError('--jobs must be at least 1')
    if not (math.isfinite(args.flag_sd) and args.flag_sd > 0):
        raise UsageError('--flag-sd must be a positive number')
    scheduler = check_scheduler(args.scheduler) if args.scheduler is not None else None
    flights = expand_flights(args.flights)
    base_values = read_parameter_file(args.params)
    config_from_mapping(base_values, source=str(args.params))  # a bad base file: one line
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f'--out {out}: not a folder')
    inside = [f for f in flights if out.resolve() in Path(f).resolve().parents
              or Path(f).resolve() == out.resolve()]
    if inside:
        raise UsageError(f'--out {out}: holds the input FLIGHT {inside[0]}')
    # Nor inside an input: a bag, a folder of flights given, the base file.
    check_distinct([('FLIGHT', f) for f in list(args.flights) + list(flights)]
                   + [('--params', args.params)], [], folders=[('--out', out)])
    jobs = args.jobs
    if scheduler is None:
        jobs, capped = local_workers(args.jobs, len(flights))
        if capped:
            print(f'note: {capped}', file=sys.stderr)
    job = FleetJob(dict(base_values), tuple(args.param), str(args.params), selection,
                   topic_names(args))
    bar = progress_bar(len(flights), 'flights', unit='flight')
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    store = SampleStore(out / '.fleet_samples')
    try:
        with Engine(jobs=jobs, scheduler=scheduler) as engine:
            try:
                result = map_reduce(engine, flights, job, store, thresholds=thresholds,
                                    loss=args.loss, max_samples=args.max_fit_samples,
                                    write=args.write, flag_sd=args.flag_sd,
                                    stages=stages, choice_flights=choice_flights,
                                    progress=bar.update if bar else None)
            finally:
                store.remove()
                if bar is not None:
                    bar.close()
            started, cpu_started = time.perf_counter(), time.process_time()
            written = _write_outputs(args, out, result, engine)
            result.seconds['outputs'] = time.perf_counter() - started
            result.cpu_seconds['outputs'] = time.process_time() - cpu_started
    except BaseException:
        store.remove()
        if created and out.exists() and not any(out.iterdir()):
            out.rmdir()  # a failed run leaves not even the folder it made
        raise
    for path, reason in result.failed:  # a reader's reason names the file, or one in it
        named = (reason if reason.startswith((f'{path}:', f'{path.rstrip("/")}/'))
                 else f'{path}: {reason}')
        print(f'failed: {named}', file=sys.stderr)
    print(f'worker peak memory: {result.worker_peak_mb:.1f} MB; client peak memory: '
          f'{peak_memory_mb():.1f} MB', file=sys.stderr)
    print('wall time: ' + ', '.join(f'{step} {seconds:.2f} s'
                                    for step, seconds in result.seconds.items()),
          file=sys.stderr)
    print('client CPU time: ' + ', '.join(f'{step} {seconds:.2f} s'
                                          for step, seconds in result.cpu_seconds.items())
          + f'; in all {time.process_time():.2f} s', file=sys.stderr)
    _print_summary(result, out, written)
    return EXIT_SOME_FAILED if result.failed else 0


def _write_outputs(args: argparse.Namespace, out: Path, result, engine) -> List[str]:
    """
    Write the fitted file, the report, the rows and the plots into ``out``, all or nothing.

    The pages too (:func:`_write_pages`). Returns the names written.

    The workers draw the plots and the Parquet table while this process writes the rest.
    """
    from ..jobs.fleet import FLEET_PLOTS, fleet_plot, parquet_table, ROW_COLUMNS
    drawn = engine.start([(parquet_table, (result.rows,))]
                         + [(fleet_plot, (result.rows, which))
                            for which in range(len(FLEET_PLOTS))])
    reduced = result.reduced
    config_from_mapping(reduced.values, source=str(out / FITTED))  # the file must load
    report = dict(reduced.calibration.report)
    # The rows are in flights.csv and flights.parquet: the report keeps what sums them up.
    report['fleet'] = {'summary': result.summary, 'fit_samples': result.fit_samples,
                       'failed': [{'path': p, 'reason': r} for p, r in result.failed]}
    with all_or_nothing():
        header = [f'Fitted by uav-power fleet on {len(result.rows)} flight(s) from '
                  f'{args.params}.', f'Coefficients: {report["written_coefficients"]}; '
                  f'{result.fit_samples} airborne samples.',
                  *choices_header(report.get('choices', [])),
                  'Each key: meaning [unit] (default).']
        write_parameter_file(out / FITTED, reduced.values,
                             notes=read_parameter_notes(args.params), option='--out',
                             header=header)
        write_json(out / REPORT, report, option='--out')
        with atomic_output(out / CSV_FILE, option='--out') as stream:
            writer = csv.writer(stream, lineterminator='\n')
            writer.writerow(ROW_COLUMNS)
            for row in result.rows:
                writer.writerow(['' if isinstance(v, float) and not math.isfinite(v) else v
                                 for v in (getattr(row, c) for c in ROW_COLUMNS)])
        parquet, *plots = drawn()
        with atomic_output(out / PARQUET_FILE, mode='wb', option='--out') as stream:
            stream.write(parquet)
        folder = output_folder(out / PLOTS, option='--out')
        for name, png in zip(FLEET_PLOTS, plots):
            with atomic_output(folder / name, mode='wb', option='--out') as stream:
                stream.write(png)
        pages = _write_pages(args, out, result, fit=' '.join(header[:2]))
    return [FITTED, REPORT, CSV_FILE, PARQUET_FILE, f'{PLOTS}/', *pages]


def _write_pages(args: argparse.Namespace, out: Path, result: Any, *, fit: str) -> List[str]:
    """
    Write the fleet's page, and with ``--pages`` each flight's (in the open block).

    Returns the names written (none without Bokeh, which the report extra brings).
    """
    try:
        from ..jobs.fleet_page import fleet_page_html
        from ..jobs.report_page import software_version
    except ImportError as error:  # Bokeh comes with the report extra
        print(f'note: no {PAGE}: {error} (pip install uav_power_estimator[report])',
              file=sys.stderr)
        return []
    pages: Dict[str, str] = {}
    if args.pages:
        pages = _flight_pages(args, out, result, fit=fit)
    html = fleet_page_html(result.rows, result.summary, result.failed,
                           source=str(args.params), fitted=str(out / FITTED),
                           version=software_version(), pages=pages)
    with atomic_output(out / PAGE, option='--out') as stream:
        stream.write(html)
    return [PAGE] + ([f'{PAGES}/'] if args.pages else [])


def _flight_pages(args: argparse.Namespace, out: Path, result: Any, *,
                  fit: str) -> Dict[str, str]:
    """Write each read flight's page into ``out/flights``; return them by flight name."""
    from ..jobs.report_data import flight_report
    from ..jobs.report_page import write_flight_page
    from ..sources.flights import config_for_bag
    from ..sources.topics import bag_topics
    folder = output_folder(out / PAGES, option='--out')
    values = result.reduced.values
    pages: Dict[str, str] = {}
    for row in result.rows:
        stem = Path(row.name).stem or 'flight'
        name = stem
        while f'{PAGES}/{name}.html' in pages.values():  # two flights of one name
            name = f'{stem}_{len(pages)}'
        # The fitted file as it is written (it holds the --param values), with the
        # flight's payload unless --param set it, and no learned file written.
        payload = [p for p in args.param if p.split('=', 1)[0] == 'airframe.payload_kg']
        config = config_for_bag(dict(values, **{'learning.output_file': ''}), Path(row.file),
                                payload, source=str(out / FITTED))
        try:
            report = flight_report(row.file, config,
                                   topics=bag_topics(row.file, topic_names(args)))
        except InputError as error:  # read by the fleet, but not replayed: no page
            print(f'note: no page for {row.name}: {error}', file=sys.stderr)
            continue
        write_flight_page(report, config, folder / f'{name}.html', source=str(out / FITTED),
                          option='--out', fit=fit)
        pages[row.name] = f'{PAGES}/{name}.html'
    return pages


def pack_line(name: str, pack: Dict[str, Any]) -> str:
    """Return the printed line of one pack's health."""
    def number(key: str, spec: str, unit: str) -> str:
        value = pack.get(key)
        return '-' if value is None else f'{value:{spec}}{unit}'
    line = (f'pack {name}: {pack["flights"]} flights, {pack["cycles"]:.2f} cycles; capacity '
            f'{number("capacity_ah", ".2f", " Ah")} (fade '
            f'{number("capacity_fade_pct_per_100_days", "+.1f", " %")} per 100 days); '
            f'resistance {number("resistance_mohm", ".0f", " mOhm")} (trend '
            f'{number("resistance_trend_mohm_per_100_days", "+.1f", " mOhm")} per 100 days)')
    if pack['flagged']:
        line += '; FLAGGED: ' + '; '.join(pack['reasons'])
    return line


def _print_summary(result, out: Path, written: Sequence[str]) -> None:
    s = result.summary
    hover, speed = s['hover_power_w_over_flights'], s['best_range_speed_mps_over_flights']
    print(f'fleet: {len(result.rows) + len(result.failed)} flights, {len(result.rows)} read, '
          f'{len(result.failed)} failed, {s["flagged"]} flagged ({s["flag_rule"]})')
    ground = s['never_in_the_air']
    if ground:
        print(f'never in the air: {len(ground)} flight{"s" * (len(ground) != 1)} read with no '
              'sample in the air, in no fit (a ground test, or --min-height above the '
              f'flight): {", ".join(ground)}')
    bound = (' = airframe.max_forward_speed_mps, the end of the search'
             if abs(s['best_range_speed_mps'] - s['max_forward_speed_mps']) < 1e-6 else '')
    spread = (f'flights p5-p95: {hover["p5"]:.0f}-{hover["p95"]:.0f} W'
              if math.isfinite(hover['p5']) else 'no flight hovers: no spread')
    print(f'fitted hover power {s["hover_power_w"]:.0f} W ({spread}); best-range speed '
          f'{s["best_range_speed_mps"]:.2f} m/s{bound} (at each flight\'s weight: '
          f'{speed["p5"]:.2f}-{speed["p95"]:.2f} m/s)')
    for row in result.rows:
        if row.flagged:
            print(f'flagged: {row.name} ({row.flagged_bias} bias, z {row.robust_z:+.1f}; '
                  f'energy bias {row.energy_bias_pct:+.1f} %): {row.likely_reason}')
    resistance = s['battery_resistance_mohm_over_flights']
    if math.isfinite(resistance['p50']):
        print(f'battery internal resistance {resistance["p50"]:.0f} mOhm (flights p5-p95: '
              f'{resistance["p5"]:.0f}-{resistance["p95"]:.0f} mOhm), '
              f'{s["battery_flagged"]} flagged ({s["battery_flag_rule"]})')
    for row in result.rows:
        if row.battery_flagged:
            named = f', {row.battery}' if row.battery else ''
            print(f'battery flagged: {row.name}{named}: {row.battery_reason}')
    for name, pack in s.get('packs', {}).items():
        print(pack_line(name, pack))
    print(f'wrote {out}/: {", ".join(written)}')
