"""``uav-power fit``: refit the model to the airframe that flew, from recorded bags."""

import argparse
import math
from pathlib import Path
from typing import Any, Dict, Tuple

from .common import add_params_arguments, add_topic_arguments, topic_names, UsageError
from ..core.atomic import (
    all_or_nothing, check_distinct, output_folder, output_target)
from ..core.config import config_from_mapping, read_parameter_file
from ..core.fitting_options import FitOptions
from ..core.jsonfile import write_json
from ..core.regime_rule import Thresholds
from ..core.selection import SampleSelection
from ..core.yamlfile import read_parameter_notes, write_parameter_file
from ..jobs.choose import (
    CHOICE_FLIGHTS, choices_header, DEFAULT_STAGES, Stage, STAGES, stages_of)
from ..jobs.fit import fit_bags


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``fit`` subcommand."""
    parser = subparsers.add_parser(
        'fit', help='fit the power model to recorded flights',
        description='Fit C1..C5 to forward flight (U), C6..C9 to ascent (V) and descent (W), '
                    'the generic model, Liu 2017 and a constant; write a complete parameter '
                    'file for the node and a report.')
    parser.add_argument('bags', nargs='+', metavar='FLIGHT',
                        help='one bag, ULog (.ulg) or DataFlash log (.bin, .log) per flight, '
                             'told by content')
    add_params_arguments(parser)
    parser.add_argument('--out', required=True, metavar='FITTED.yaml',
                        help='the fitted parameter file')
    parser.add_argument('--report', metavar='REPORT.json', help='metrics and coefficients')
    parser.add_argument('--plots', metavar='DIR', help='write PNG figures here')
    add_topic_arguments(parser)
    add_fit_options(parser)
    parser.set_defaults(run=run)


def add_fit_options(parser: argparse.ArgumentParser) -> None:
    """Add the options of the sample selection and of the fits (``fit`` and ``fleet``)."""
    default = SampleSelection()
    parser.add_argument('--min-height', type=float, default=default.min_height_m,
                        metavar='M',
                        help='with a pose topic: samples below this height above take-off '
                             f'are on the ground (default {default.min_height_m:g} m)')
    parser.add_argument('--ground-power-fraction', type=float,
                        default=default.ground_power_fraction, metavar='F',
                        help='without a pose topic: samples below this fraction of the '
                             "model's hover power are on the ground "
                             f'(default {default.ground_power_fraction:g})')
    parser.add_argument('--dropout-fraction', type=float, default=default.dropout_fraction,
                        metavar='F',
                        help='airborne samples below this fraction of the median airborne '
                             'power are current-sensor dropouts, left out (default '
                             f'{default.dropout_fraction:g}; 0 keeps all)')
    # An instance's defaults: a compiled dataclass holds none on the class.
    thresholds = Thresholds()
    parser.add_argument('--hover-speed', type=float, default=thresholds.hover_speed_mps,
                        help='hover: horizontal speed below this, m/s (default '
                             f'{thresholds.hover_speed_mps:g})')
    parser.add_argument('--level-speed', type=float, default=thresholds.level_speed_mps,
                        help='level flight: |vertical speed| below this, m/s (default '
                             f'{thresholds.level_speed_mps:g})')
    parser.add_argument('--vertical-only-speed', type=float,
                        default=thresholds.vertical_only_speed_mps,
                        help='ascent/descent: horizontal speed below this, m/s (default '
                             f'{thresholds.vertical_only_speed_mps:g})')
    parser.add_argument('--loss', choices=('linear', 'soft_l1', 'huber'),
                        default=FitOptions.loss,
                        help=f'least-squares loss (default {FitOptions.loss}, robust to '
                             'outliers; linear is the plain least squares of the paper)')
    parser.add_argument('--outlier-sd', type=float, default=default.outlier_robust_sd,
                        metavar='K',
                        help='airborne samples whose power lies more than K robust standard '
                             'deviations (1.4826 MAD) from the median of the flight are left '
                             'out '
                             f'(default {default.outlier_robust_sd:g}; 0 keeps all)')
    parser.add_argument('--max-fit-samples', type=int, default=5000, metavar='N',
                        help='each least-squares fit uses at most N samples, evenly spaced '
                             '(metrics use all); 0 = all (default 5000)')
    parser.add_argument('--write', choices=('auto', 'regimes', 'generic'), default='auto',
                        help='proposed coefficients written: the per-regime fits, the joint '
                             'generic fit, or auto (lower RMSE on all samples)')
    parser.add_argument('--choose', default=','.join(DEFAULT_STAGES), metavar='STAGES',
                        help='settings chosen by replaying the flights, the least power '
                             'MAPE kept, in turn: comma-separated, of '
                             f'{", ".join(STAGES)}, or none (default '
                             f'{",".join(DEFAULT_STAGES)}; docs/cli.md#fit)')
    parser.add_argument('--choose-flights', type=int, default=CHOICE_FLIGHTS, metavar='N',
                        help='the choice replays at most N flights, taken evenly; 0 = all '
                             f'(default {CHOICE_FLIGHTS})')


def choice_settings(args: argparse.Namespace) -> Tuple[Tuple[Stage, ...], int]:
    """
    Return the stages ``--choose`` names and ``--choose-flights``.

    :raises UsageError: for an unknown stage or a negative count.
    """
    try:
        stages = stages_of(args.choose)
    except ValueError as error:
        raise UsageError(f'--choose {error}') from None
    if args.choose_flights < 0:
        raise UsageError('--choose-flights must be >= 0')
    return stages, args.choose_flights


def fit_settings(args: argparse.Namespace) -> Tuple[SampleSelection, Thresholds]:
    """
    Return the sample selection and the regime thresholds the options give.

    :raises UsageError: for a negative or non-finite threshold.
    """
    selection = SampleSelection(args.min_height, args.ground_power_fraction,
                                args.dropout_fraction, args.outlier_sd)
    thresholds = Thresholds(args.hover_speed, args.level_speed, args.vertical_only_speed)
    invalid = [SELECTION_OPTIONS[name] for name in selection.invalid_fields()]
    invalid += [option for value, option in ((args.hover_speed, '--hover-speed'),
                                             (args.level_speed, '--level-speed'),
                                             (args.vertical_only_speed,
                                              '--vertical-only-speed'))
                if not (math.isfinite(value) and value >= 0)]
    if invalid:
        raise UsageError(f'{invalid[0]} must be a non-negative number')
    if args.max_fit_samples < 0:
        raise UsageError('--max-fit-samples must be >= 0')
    return selection, thresholds


#: The selection threshold each option sets.
SELECTION_OPTIONS = {'min_height_m': '--min-height',
                     'ground_power_fraction': '--ground-power-fraction',
                     'dropout_fraction': '--dropout-fraction',
                     'outlier_robust_sd': '--outlier-sd'}


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power fit``; return the exit code."""
    inputs = [('--params', args.params)] + [('FLIGHT', bag) for bag in args.bags]
    outputs = [('--out', args.out), ('--report', args.report)]
    if args.plots:
        from ..jobs.plots import fit_plot_files
        outputs += [('--plots', path) for path in fit_plot_files(Path(args.plots), args.bags)]
    check_distinct(inputs, outputs)
    for option, path in outputs[:2]:
        if path is not None:
            output_target(path, option=option)
    selection, thresholds = fit_settings(args)
    stages, choice_flights = choice_settings(args)
    job = fit_bags(args.bags, read_parameter_file(args.params), overrides=args.param,
                   source=str(args.params), selection=selection, thresholds=thresholds,
                   loss=args.loss, max_samples=args.max_fit_samples, write=args.write,
                   topics=topic_names(args),
                   stages=stages, choice_flights=choice_flights,
                   log=print)  # progress on stdout: stderr holds only an error
    config_from_mapping(job.values, source=args.out)  # the written file must load
    result = job.calibration
    # The parameter file, the report and the figures appear together, or none of them.
    with all_or_nothing():
        write_parameter_file(args.out, job.values, notes=read_parameter_notes(args.params),
                             option='--out', header=[
            f'Fitted by uav-power fit on {len(args.bags)} bag(s) from {args.params}.',
            f'Coefficients: {result.report["written_coefficients"]}; vertical variant '
            f'{job.options.variant}; {len(job.samples)} airborne samples.',
            *choices_header(result.report.get('choices', [])),
            'Each key: meaning [unit] (default).'])
        if args.report:
            write_json(args.report, result.report, option='--report')
        if args.plots:
            from ..jobs.plots import plot_fit
            plot_fit(result, job.samples, job.flights, job.base,
                     output_folder(args.plots, option='--plots'),
                     variant=job.options.variant)
    _print_summary(result.report)
    return 0


def _print_summary(report) -> None:
    print(f'{"regime":>8} {"model":>9} {"fitted":>6} {"n":>6} {"MAE W":>8} {"RMSE W":>8} '
          f'{"MAPE %":>7} {"bin MAE":>8} {"bin RMSE":>8}')
    for regime, entry in report['regimes'].items():
        for model, fit in entry.items():
            def cell(key, width, fmt='.2f'):
                value = fit.get(key)
                return (f'{value:{width}{fmt}}' if isinstance(value, (int, float))
                        and value == value else f'{"-":>{width}}')
            print(f'{regime:>8} {model:>9} {"yes" if fit["fitted"] else "no":>6} '
                  f'{fit.get("n_samples", 0):>6} {cell("mae_w", 8)} {cell("rmse_w", 8)} '
                  f'{cell("mape_pct", 7)} {cell("binned_mae_w", 8)} '
                  f'{cell("binned_rmse_w", 8)}')
            if not fit['fitted'] and fit.get('reason'):
                print(f'{"":>25}not fitted: {fit["reason"]}')
    print(f'written: {report["written_coefficients"]} coefficients')
    print(battery_line(report.get('battery', {})))


def battery_line(battery: Dict[str, Any]) -> str:
    """Return the line of the fit's report on the pack's circuit."""
    if not battery.get('written'):
        return f'battery circuit: not fitted: {battery.get("why", "no battery record")}'
    low, high = battery['soc_range']
    knots = battery['extrapolated_knots']
    extrapolated = (f'; extrapolated (too few samples near them) at state of charge '
                    f'{", ".join(f"{k:g}" for k in knots)}' if knots else '')
    return (f'battery circuit: {battery["flights"]} flights ({battery["capacity_flights"]} '
            f'with both ends for the capacity): {battery["capacity_ah"]:.3f} Ah, R0 '
            f'{battery["resistance_ohm"] * 1e3:.1f} mOhm, R1 '
            f'{battery["branch_resistance_ohm"] * 1e3:.1f} mOhm over '
            f'{battery["branch_time_constant_s"]:g} s; residual {battery["rms_v"]:.3f} V '
            f'rms; flown from state of charge {low:.2f} to {high:.2f}{extrapolated}')
