"""``uav-power study``: the paper's whole simulation study (Fig. 8 and Fig. 9) at once."""

import argparse
import math
from pathlib import Path
from typing import Sequence

from .common import add_params_arguments, config_from_args, parse_int_list, UsageError
from ..core.atomic import all_or_nothing, check_distinct, output_folder
from ..jobs.simulation_study import study_file_names, StudyResult, write_study


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``study`` subcommand."""
    parser = subparsers.add_parser(
        'study', help="reproduce the paper's simulation study (Fig. 8, Fig. 9)",
        description='Write the curves of every regime for several rotor counts (CSV and '
                    'PNG), the power-against-rotor-count panels of Fig. 8, and print the '
                    'Fig. 8 table and the optimal speeds.')
    add_params_arguments(parser)
    parser.add_argument('--rotors', default='4,6,8,10,12', metavar='N[,N...]',
                        help='rotor counts (default 4,6,8,10,12 as in the paper)')
    parser.add_argument('--out', required=True, metavar='DIR', help='output folder')
    parser.set_defaults(run=run)


def _format_row(label: str, values: Sequence[float]) -> str:
    cells = ''.join(f'{v:9.1f}' if math.isfinite(v) else f'{"n/a":>9}' for v in values)
    return f'{label:>22}{cells}'


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power study``; return the exit code."""
    rotors = parse_int_list(args.rotors, '--rotors') or []
    if any(n < 1 for n in rotors):
        raise UsageError('--rotors: rotor counts must be >= 1')
    config = config_from_args(args)
    check_distinct([('--params', args.params)],
                   [('--out', Path(args.out) / name) for name in study_file_names()])
    # Every figure and table appears, or none: a failure half-way leaves nothing behind.
    with all_or_nothing():
        result = write_study(config, rotors, output_folder(args.out, option='--out'))
    _print(result, rotors, source=config.source, variant=config.vertical_variant,
           rotor_count=config.airframe.rotors)
    print(f'wrote {len(result.written)} files to {args.out}/')
    return 0


def _print(result: StudyResult, rotors: Sequence[int], *, source: str, variant: str,
           rotor_count: int) -> None:
    print(f'Simulation study, {source}, vertical variant {variant}')
    print(_format_row('hover power (W), n =', result.hover_power_w))
    for regime, rows in result.fig8.items():
        print(f'{regime} power (W) against rotor count {", ".join(map(str, rotors))}:')
        for speed, row in rows:
            print(_format_row(f'{speed:g} m/s', row))
    print(f'optimal speeds, n = {rotor_count}:')
    for regime, best in result.optimal.items():
        print(f'{regime:>10}: max endurance {best.max_endurance_speed_mps:5.2f} m/s '
              f'({best.max_endurance_power_w:.1f} W), max range '
              f'{best.max_range_speed_mps:5.2f} m/s '
              f'({best.max_range_energy_per_metre_j:.1f} J/m), searched to '
              f'{best.upper_bound_mps:.2f} m/s')
