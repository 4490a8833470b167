"""``uav-power curve``: the paper's simulation study, one regime at a time."""

import argparse
import sys

from .common import (
    add_params_arguments, check_png_output, config_from_args, parse_int_list, UsageError)
from ..core.atomic import all_or_nothing, check_distinct, output_target
from ..core.study import parse_speed_range, regime_curve, REGIMES
from ..jobs.curve_csv import write_curve_csv


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``curve`` subcommand."""
    parser = subparsers.add_parser(
        'curve', help='power and energy per metre against speed for one regime',
        description='Evaluate the generic model (B5) along one direction of flight for one '
                    'or more rotor counts; write a CSV and optionally a plot.')
    add_params_arguments(parser)
    parser.add_argument('--regime', required=True, help=f'one of {", ".join(REGIMES)}')
    parser.add_argument('--speeds', metavar='START:STOP:STEP',
                        help='total speeds in m/s, STOP included (required unless hover)')
    parser.add_argument('--rotors', metavar='N[,N...]',
                        help="rotor counts (default: the airframe's own)")
    parser.add_argument('--ratio', type=float, default=None,
                        help='horizontal/vertical speed ratio of forward-ascent (2.5) and '
                             'forward-descent (5)')
    parser.add_argument('--csv', required=True, metavar='OUT.csv', help='CSV output')
    parser.add_argument('--plot', metavar='OUT.png', help='PNG plot output')
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power curve``; return the exit code."""
    if args.regime not in REGIMES:
        raise UsageError(f'--regime {args.regime!r}: expected one of {", ".join(REGIMES)}')
    if args.regime != 'hover' and args.speeds is None:
        raise UsageError('--speeds is required for every regime but hover')
    speeds = parse_speed_range(args.speeds) if args.speeds is not None else [0.0]
    rotors = parse_int_list(args.rotors, '--rotors')
    check_distinct([('--params', args.params)], [('--csv', args.csv), ('--plot', args.plot)])
    output_target(args.csv, option='--csv')
    if args.plot:
        output_target(args.plot, option='--plot')
        check_png_output(args.plot, '--plot')
    config = config_from_args(args)
    for n in rotors or ():
        if n >= 1 and n % 2:
            print(f'warning: --rotors {n}: the paper derives its models for even counts only',
                  file=sys.stderr)
    table = regime_curve(config, args.regime, speeds, rotors=rotors, ratio=args.ratio)
    with all_or_nothing():  # the CSV and the plot appear together, or neither
        write_curve_csv(table, args.csv, option='--csv')
        if args.plot:
            from ..jobs.plots import plot_curves
            plot_curves(table, regime=args.regime, variant=config.vertical_variant,
                        path=args.plot, option='--plot')
    invalid = table.outside_domain
    note = f", {invalid} outside the model's domain" if invalid else ''
    print(f'wrote {table.speed_mps.size} rows to {args.csv}{note}',
          file=sys.stderr if args.csv == '-' else sys.stdout)
    return 0
