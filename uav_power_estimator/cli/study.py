"""``uav-power study``: the paper's whole simulation study (Fig. 8 and Fig. 9) at once."""

import argparse
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import numpy as np

from .common import add_params_arguments, config_from_args, parse_int_list, UsageError
from ..core.atomic import all_or_nothing, check_distinct, output_folder
from ..core.config import ModelConfig
from ..core.gong import hover_power
from ..core.optimal_speeds import regime_optimal_speeds
from ..core.study import parse_speed_range, regime_curve
from ..jobs.curve_csv import write_curve_csv

#: Speed grid (START:STOP:STEP) of each regime's curves, after Section IV-D.
CURVE_SPEEDS: Dict[str, str] = {
    'forward': '0:15:0.25',
    'ascent': '0:6:0.1',
    'descent': '0:3:0.05',
    'forward-ascent': '0:16:0.25',
    'forward-descent': '0:16:0.25',
}

#: Speeds of the Fig. 8 panels: the lines of power against rotor count.
FIG8_SPEEDS: Dict[str, Tuple[float, ...]] = {
    'forward': (3.0, 6.0, 9.0, 12.0, 15.0),
    'ascent': (1.0, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0),
    'descent': (0.5, 1.0, 2.0, 3.0),
    'forward-ascent': (4.0, 8.0, 12.0, 16.0),
    'forward-descent': (4.0, 8.0, 12.0, 16.0),
}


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


def fig8_table(config: ModelConfig, regime: str, speeds: Sequence[float],
               rotors: Sequence[int]) -> np.ndarray:
    """Power at each (speed, rotor count) of one Fig. 8 panel; NaN outside the domain."""
    table = regime_curve(config, regime, speeds, rotors=rotors)
    return table.power_w.reshape(len(rotors), len(speeds)).T


def _format_row(label: str, values: Sequence[float]) -> str:
    cells = ''.join(f'{v:9.1f}' if np.isfinite(v) else f'{"n/a":>9}' for v in values)
    return f'{label:>22}{cells}'


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power study``; return the exit code."""
    rotors = parse_int_list(args.rotors, '--rotors') or []
    if any(n < 1 for n in rotors):
        raise UsageError('--rotors: rotor counts must be >= 1')
    config = config_from_args(args)
    names = [f'{regime}.{kind}' for regime in CURVE_SPEEDS for kind in ('csv', 'png')]
    names += [f'fig8_{regime}.png' for regime in FIG8_SPEEDS]
    check_distinct([('--params', args.params)],
                   [('--out', Path(args.out) / name) for name in names])
    # Every figure and table appears, or none: a failure half-way leaves nothing behind.
    with all_or_nothing():
        written = _write_study(config, rotors, output_folder(args.out, option='--out'))
    print(f'wrote {len(written)} files to {args.out}/')
    return 0


def _write_study(config: ModelConfig, rotors: Sequence[int], out: Path) -> List[str]:
    """Write the study's tables and figures into ``out``; print its tables; return names."""
    from ..jobs.plots import plot_curves, plot_power_versus_rotors
    written: List[str] = []
    for regime, speeds in CURVE_SPEEDS.items():
        table = regime_curve(config, regime, parse_speed_range(speeds), rotors=rotors)
        write_curve_csv(table, out / f'{regime}.csv')
        plot_curves(table, regime=regime, variant=config.vertical_variant,
                    path=out / f'{regime}.png')
        written += [f'{regime}.csv', f'{regime}.png']
    print(f'Simulation study, {config.source}, vertical variant {config.vertical_variant}')
    print(_format_row('hover power (W), n =', [hover_power(config.airframe.with_rotors(n))
                                               for n in rotors]))
    for regime, fig8_speeds in FIG8_SPEEDS.items():
        power = fig8_table(config, regime, fig8_speeds, rotors)
        plot_power_versus_rotors(np.asarray(rotors), np.asarray(fig8_speeds), power,
                                 regime=regime, path=out / f'fig8_{regime}.png')
        written.append(f'fig8_{regime}.png')
        print(f'{regime} power (W) against rotor count {", ".join(map(str, rotors))}:')
        for speed, row in zip(fig8_speeds, power):
            print(_format_row(f'{speed:g} m/s', row))
    print(f'optimal speeds, n = {config.airframe.rotors}:')
    for regime, best in regime_optimal_speeds(config.airframe,
                                              variant=config.vertical_variant).items():
        print(f'{regime:>10}: max endurance {best.max_endurance_speed_mps:5.2f} m/s '
              f'({best.max_endurance_power_w:.1f} W), max range '
              f'{best.max_range_speed_mps:5.2f} m/s '
              f'({best.max_range_energy_per_metre_j:.1f} J/m), searched to '
              f'{best.upper_bound_mps:.2f} m/s')
    return written
