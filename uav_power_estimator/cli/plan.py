"""``uav-power plan``: will this mission fit the battery, and with what margin."""

import argparse
import csv
import json
import math
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional, Tuple

from .common import (
    add_params_arguments, add_topic_arguments, check_png_output, config_from_args, topic_names,
    UsageError)
from .fleet import REPORT as FLEET_REPORT
from ..core.atomic import all_or_nothing, atomic_output, check_distinct, output_target
from ..core.battery_parameters import CURVE_KEYS
from ..core.battery_temperature import TEMPERATURE_RANGE_C
from ..core.config import apply_overrides, config_from_mapping, ModelConfig
from ..core.errors import ParameterError
from ..core.jsonfile import write_json
from ..core.mission.energy import Wind
from ..core.mission.plan import read_mission
from ..core.mission.report import plan_report, PlanReport

#: CSV columns of ``--csv``, one row per leg.
LEG_COLUMNS = ('leg', 'kind', 'item', 'distance_m', 'duration_s', 'energy_wh',
               'cumulative_energy_wh', 'battery_fraction')


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``plan`` subcommand."""
    parser = subparsers.add_parser(
        'plan', help='the energy of a mission plan, and whether it fits the battery',
        description='Simulate a mission plan (QGroundControl .plan, or a waypoint CSV or '
                    'YAML) as a multirotor autopilot flies it; print the energy per leg, '
                    'the totals, the energy-optimal speed and the verdict against the '
                    'usable battery energy.')
    parser.add_argument('plan', metavar='PLAN', help='the mission plan')
    add_params_arguments(parser)
    parser.add_argument('--state-of-charge', type=float, default=None, metavar='F',
                        help='state of charge at take-off, 0 to 1 (default 1)')
    parser.add_argument('--start-voltage', type=float, default=None, metavar='V',
                        help="the pack's resting voltage at the pad: with battery.cells "
                             'set, the state of charge is read through the cell curve (it '
                             'wins over --state-of-charge)')
    parser.add_argument('--temperature', type=float, default=None, metavar='C',
                        help="the pack's temperature: with battery.cells set, R0 and R1 are "
                             'scaled from battery.reference_temperature_c by the Arrhenius '
                             'rule (default: the reference temperature)')
    parser.add_argument('--battery-id', metavar='ID',
                        help="the pack to fly: with --fleet-report, that pack's own capacity, "
                             'resistance and cell curve, and a warning when it is flagged')
    parser.add_argument('--fleet-report', metavar='DIR',
                        help='the --out folder of uav-power fleet (its fit_report.json)')
    parser.add_argument('--wind', metavar='SPEED,FROM_DEG',
                        help='a steady wind: speed in m/s, and the bearing it blows from in '
                             'degrees clockwise of north')
    parser.add_argument('--as-multirotor', action='store_true',
                        help='cost a plan for another vehicle type (fixed wing, VTOL) as a '
                             "multirotor's; the notes say so")
    parser.add_argument('--json', metavar='OUT.json', help='the report as JSON')
    parser.add_argument('--csv', metavar='OUT.csv', help='one row per leg')
    parser.add_argument('--plot', metavar='OUT.png', help='cumulative energy and the route')
    parser.add_argument('--flown', metavar='FLIGHT',
                        help='a bag or flight log (ULog, DataFlash) of the flight that flew '
                             'this plan: print the energy it measured from take-off to '
                             "touchdown beside the plan's")
    add_topic_arguments(parser)
    parser.set_defaults(run=run)


#: The most legs the table prints whole; a longer plan prints its first and last
#: PRINTED_ENDS legs (every leg is in --json and --csv).
PRINTED_LEGS = 1000


PRINTED_ENDS = 20


def parse_wind(text: Optional[str]) -> Wind:
    """Parse ``SPEED,FROM_DEG`` into a wind (none when ``text`` is None)."""
    if text is None:
        return Wind()
    parts = text.split(',')
    try:
        speed, bearing = (float(p) for p in parts)
    except ValueError:
        raise UsageError(f'--wind {text!r}: expected SPEED,FROM_DEG (two numbers)') from None
    if not (math.isfinite(speed) and math.isfinite(bearing) and 0.0 <= speed <= 100.0):
        raise UsageError(f'--wind {text!r}: the speed must be 0 to 100 m/s and both finite')
    return Wind.from_meteorological(speed, bearing)


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power plan``; return the exit code."""
    outputs: List[Tuple[str, Optional[str]]] = [
        ('--json', args.json), ('--csv', args.csv), ('--plot', args.plot)]
    inputs = [('PLAN', args.plan), ('--params', args.params)]
    named = [option for option, topic in topic_names(args).given() if topic]
    if named and not args.flown:
        raise UsageError(f'{named[0]}: names a topic of the --flown flight; give --flown')
    if args.flown:
        inputs.append(('--flown', args.flown))
    check_distinct(inputs, [(option, path) for option, path in outputs if path])
    for option, path in outputs:
        if path:
            output_target(path, option=option)
    check_png_output(args.plot, '--plot')
    if args.state_of_charge is not None and not (
            math.isfinite(args.state_of_charge) and 0.0 <= args.state_of_charge <= 1.0):
        raise UsageError(f'--state-of-charge {args.state_of_charge:g}: expected 0 to 1')
    if args.start_voltage is not None and not (
            math.isfinite(args.start_voltage) and 0.0 < args.start_voltage <= 1000.0):
        raise UsageError(f'--start-voltage {args.start_voltage:g}: expected a voltage above 0 '
                         'and at most 1000 V')
    low, high = TEMPERATURE_RANGE_C
    if args.temperature is not None and not (
            math.isfinite(args.temperature) and low <= args.temperature <= high):
        raise UsageError(f'--temperature {args.temperature:g}: expected {low:g} to {high:g} C')
    wind = parse_wind(args.wind)
    config = config_from_args(args)
    pack_note = ''
    if args.battery_id is not None or args.fleet_report is not None:
        config, pack_note = with_fleet_pack(config, args.battery_id, args.fleet_report)
    mission = read_mission(args.plan, as_multirotor=args.as_multirotor)
    report = plan_report(mission, config, state_of_charge=args.state_of_charge,
                         start_voltage_v=args.start_voltage, wind=wind,
                         temperature_c=args.temperature)
    document = report.document()
    # The recorded flight is read first: a flight that does not read leaves no output.
    flown = _flown_line(args, report) if args.flown else ''
    with all_or_nothing():
        if args.json:
            write_json(args.json, document, option='--json')
        if args.csv:
            _write_legs(document, args.csv)
        if args.plot:
            from ..jobs.plots import plot_plan
            plot_plan(report, args.plot, option='--plot')
    _print(report, document, config_source=str(args.params))
    if pack_note:
        print(pack_note)
    if flown:
        print(flown)
    return 0


def with_fleet_pack(config: ModelConfig, battery_id: Optional[str],
                    fleet_report: Optional[str]) -> Tuple[ModelConfig, str]:
    """
    Return the configuration with a pack's own capacity, resistance and curve, and a note.

    :raises UsageError: when one of the two options is missing, the report does not read
        or does not name the pack.
    """
    if battery_id is None or fleet_report is None:
        raise UsageError('--battery-id and --fleet-report go together')
    path = Path(fleet_report) / FLEET_REPORT
    try:
        packs = json.loads(path.read_text(encoding='utf-8'))['fleet']['summary']['packs']
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise UsageError(f'--fleet-report {path}: not a uav-power fleet report '
                         f'({" ".join(str(error).split())})') from None
    pack = packs.get(battery_id) if isinstance(packs, dict) else None
    if not isinstance(pack, dict):
        names = ', '.join(sorted(packs)) if isinstance(packs, dict) else ''
        raise UsageError(f'--battery-id {battery_id}: not in {path} (packs: {names or "none"})')
    overrides = [f'battery.{name}={pack[name]!r}'
                 for name in ('capacity_ah', 'internal_resistance_ohm')
                 if isinstance(pack.get(name), (int, float)) and pack[name] > 0.0]
    curve = pack.get('cell_curve_v')
    used = [o.split('.', 1)[1] for o in overrides]
    if isinstance(curve, list) and len(curve) == len(CURVE_KEYS):
        overrides += [f'{key}={volts!r}' for key, volts in zip(CURVE_KEYS, curve)]
        used.append('its cell curve')
    try:
        config = config_from_mapping(apply_overrides(dict(config.values), overrides),
                                     source=config.source)
    except ParameterError as error:
        raise UsageError(f'--fleet-report {path}: pack {battery_id}: {error}') from None
    used_text = ', '.join(used) or 'nothing (none fitted)'
    note = f'pack {battery_id} from {path}: {used_text}'
    if pack.get('flagged'):
        note += '; WARNING: this pack is flagged: ' + '; '.join(pack.get('reasons', []))
    return config, note


def _flown_line(args: argparse.Namespace, report: PlanReport) -> str:
    """Return the energy a recorded flight of the plan measured, beside the plan's."""
    from ..sources.flights import read_flight
    from ..core.mission.touchdown import measured_energy_j
    from .common import flight_config
    flight = read_flight(args.flown, flight_config(args, Path(args.flown)),
                         topics=topic_names(args))
    if not flight.has_pose:
        raise UsageError(f'--flown {args.flown}: no pose topic, so no take-off and '
                         'touchdown to measure between')
    measured = measured_energy_j(flight.samples)
    expected, upper = report.energy.expected_j, report.energy.upper_j
    return (f'flown: {args.flown} measured {measured / 3600.0:.2f} Wh from take-off to '
            f'touchdown; the plan expected {expected / 3600.0:.2f} Wh '
            f'({100.0 * (expected - measured) / measured:+.1f} %), bound '
            f'{upper / 3600.0:.2f} Wh ({"held" if measured <= upper else "exceeded"})')


def _write_legs(document: Dict[str, Any], path: str) -> None:
    with atomic_output(path, option='--csv') as stream:
        writer = csv.writer(stream, lineterminator='\n')
        writer.writerow(LEG_COLUMNS)
        for i, leg in enumerate(document['legs'], start=1):
            fraction = leg['battery_fraction']
            writer.writerow([i, leg['kind'], leg['item'], repr(leg['distance_m']),
                             repr(leg['duration_s']), repr(leg['energy_wh']),
                             repr(leg['cumulative_energy_wh']),
                             '' if fraction is None else repr(fraction)])


def _print(report: PlanReport, document: Dict[str, Any], *, config_source: str) -> None:
    out = sys.stdout
    mission = report.mission
    print(f'plan: {mission.source} ({len(mission.steps)} steps); airframe: {config_source}',
          file=out)
    for note in mission.notes:
        print(f'note: {note}', file=out)
    print(f'{"leg":>4} {"kind":>8} {"item":>5} {"distance m":>11} {"duration s":>11} '
          f'{"energy Wh":>10} {"cumulative Wh":>14} {"battery %":>10}', file=out)
    legs = document['legs']
    shown = (range(len(legs)) if len(legs) <= PRINTED_LEGS else
             [*range(PRINTED_ENDS), -1, *range(len(legs) - PRINTED_ENDS, len(legs))])
    rows = []
    for i in shown:
        if i < 0:
            rows.append(f'{"...":>4} {len(legs) - 2 * PRINTED_ENDS} legs more: every leg is in '
                        '--json and --csv\n')
            continue
        leg = legs[i]
        fraction = leg['battery_fraction']
        battery = f'{100.0 * fraction:10.1f}' if fraction is not None else f'{"-":>10}'
        rows.append(f'{i + 1:4d} {leg["kind"]:>8} {leg["item"]:5d} {leg["distance_m"]:11.1f} '
                    f'{leg["duration_s"]:11.1f} {leg["energy_wh"]:10.2f} '
                    f'{leg["cumulative_energy_wh"]:14.2f} {battery}\n')
    out.write(''.join(rows))
    print(f'total: {document["distance_m"]:.0f} m in {document["duration_s"]:.0f} s; '
          f'{document["energy_wh"]:.2f} Wh expected (simulated '
          f'{document["simulated_energy_wh"]:.2f} Wh x {1.0 + report.energy_error_mean:.3f}), '
          f'{document["energy_upper_wh"]:.2f} Wh at most on 95 % of flights', file=out)
    print(f'energy-optimal speed: {document["optimal_speed_mps"]:.1f} m/s on every leg, '
          f'{document["optimal_energy_wh"]:.2f} Wh expected', file=out)
    verdict = report.verdict
    for note in (report.start_note, report.temperature_note):
        if note:
            print(f'note: {note}', file=out)
    if math.isfinite(verdict.usable_j):
        usable = verdict.usable_j / 3600.0
        word = 'FITS' if verdict.feasible else 'DOES NOT FIT'
        if report.pack is None:
            print(f'usable: {report.full_j / 3600.0:.1f} Wh x {report.state_of_charge:.2f} '
                  f'state of charge less the reserve = {usable:.1f} Wh', file=out)
        else:
            _print_voltage(report, document, out)
        print(f'verdict: {word}: bound {verdict.needed_j / 3600.0:.2f} Wh against '
              f'{usable:.1f} Wh usable, margin {verdict.margin_j / 3600.0:+.2f} Wh', file=out)
        _print_packs(report, document, out)
    else:
        print('verdict: unknown: battery.energy_wh is 0 (set it to judge the plan)', file=out)


def _print_voltage(report: PlanReport, document: Dict[str, Any], out: Any) -> None:
    """Print the pack's voltage along the plan (the cutoff rule)."""
    low = document['min_voltage_at']
    landing, lowest = document['landing_voltage_v'], document['min_voltage_v']
    soc = document['landing_state_of_charge']
    print(f'pack: from {report.state_of_charge:.3f} state of charge; loaded voltage '
          f'{_volts(lowest)} at its lowest (leg {low["leg"] + 1}, {low["kind"]}), '
          f'{_volts(landing)} at touchdown, state of charge '
          f'{"-" if soc is None else format(soc, ".3f")} at touchdown; cutoff '
          f'{report.cutoff_v:.2f} V', file=out)
    if document['cutoff_leg'] is not None:
        print(f'the bound reaches the cutoff on leg {document["cutoff_leg"] + 1}', file=out)
    print(f"usable: what the pack gives at the bound's power down to the cutoff, less "
          f'{report.reserve_s:.0f} s of hover = {report.verdict.usable_j / 3600.0:.1f} '
          'Wh', file=out)


def _volts(value: Optional[float]) -> str:
    return '-' if value is None else f'{value:.2f} V'


def _print_packs(report: PlanReport, document: Dict[str, Any], out: Any) -> None:
    """Print the flights of a plan that lands on the way, and the packs it needs."""
    segments = document['segments']
    if len(segments) > 1:
        cells = ', '.join(f'{i}: {s["energy_upper_wh"]:.1f} Wh '
                          f'{"fits" if s["feasible"] else "does not fit"}'
                          for i, s in enumerate(segments, start=1))
        print(f'flights (take-off to touchdown, bound): {cells}', file=out)
    runs_out = document['runs_out']
    if runs_out is not None:
        east, north, up = (value + 0.0 for value in runs_out['point_enu_m'])  # no -0
        print(f'the pack runs out on leg {runs_out["leg"]} (item {runs_out["item"]}), '
              f'{100 * runs_out["share_of_leg"]:.0f} % along it, at {east:.0f} m east, '
              f'{north:.0f} m north, {up:.0f} m up', file=out)
        at_landings = document['packs_with_swaps_at_landings']
        landings = (f'{at_landings} with a swap at each landing' if at_landings
                    else 'no swap at the landings fits it')
        print(f'packs: {landings}; at least {document["packs_with_swaps_at_home_at_least"]} '
              'with swaps at home (the flights home not counted)', file=out)
