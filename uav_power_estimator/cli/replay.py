"""``uav-power replay``: run the node's estimator over a recorded flight."""

import argparse
from pathlib import Path
import sys

from .common import add_params_arguments, UsageError
from ..bags.reader import bag_custom_data, BagError
from ..core.config import apply_overrides, config_from_mapping, ModelConfig, \
    read_parameter_file
from ..replay import replay_bag

#: Bag metadata key holding the flight's payload in kg (see ``uav-power import-cmu``).
PAYLOAD_KEY = 'payload_kg'


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``replay`` subcommand."""
    parser = subparsers.add_parser(
        'replay', help="replay a bag through the node's estimator",
        description='Feed a recorded flight to the same estimator the power_estimator node '
                    'runs; write one CSV row per battery message and optionally a new bag '
                    'with the input and the output topics.')
    parser.add_argument('bag', metavar='BAG', help='rosbag2 folder (sqlite3 or mcap) or .bag')
    add_params_arguments(parser)
    parser.add_argument('--csv', required=True, metavar='OUT.csv', help='CSV output')
    parser.add_argument('--bag-out', metavar='OUT_BAG',
                        help='write a new rosbag2 bag with input and output topics')
    parser.add_argument('--storage', choices=('sqlite3', 'mcap'), default='mcap',
                        help='storage of --bag-out (default mcap)')
    add_topic_arguments(parser)
    parser.set_defaults(run=run)


def add_topic_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``--*-topic`` options that choose among several candidate topics."""
    parser.add_argument('--velocity-topic', help='TwistStamped topic, when several')
    parser.add_argument('--battery-topic', help='BatteryState topic, when several')
    parser.add_argument('--wind-topic', help='Vector3Stamped wind topic (with use_wind)')


def flight_config(args: argparse.Namespace, bag: Path) -> ModelConfig:
    """
    Load ``--params`` and ``--param`` for one bag.

    The bag's recorded payload (metadata ``payload_kg``) sets ``airframe.payload_kg``
    unless ``--param airframe.payload_kg=...`` is given.
    """
    values = read_parameter_file(args.params)
    payload = bag_custom_data(bag).get(PAYLOAD_KEY)
    if payload is not None:
        try:
            values['airframe.payload_kg'] = float(payload)
        except ValueError:
            raise UsageError(f'{bag}: metadata {PAYLOAD_KEY} {payload!r} is not a number'
                             ) from None
    values = apply_overrides(values, args.param)
    config = config_from_mapping(values, source=str(args.params))
    for warning in config.warnings:
        print(f'warning: {warning}', file=sys.stderr)
    return config


def _check_output(path: str, option: str) -> None:
    if not Path(path).resolve().parent.is_dir():
        raise UsageError(f'{option} {path}: folder does not exist')


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power replay``; return the exit code."""
    bag = Path(args.bag)
    _check_output(args.csv, '--csv')
    if args.bag_out:
        _check_output(args.bag_out, '--bag-out')
        if Path(args.bag_out).exists():
            raise UsageError(f'--bag-out {args.bag_out}: already exists')
        if Path(args.bag_out).resolve() == bag.resolve():
            raise UsageError('--bag-out must not be the input bag')
    if not bag.exists():
        raise BagError(f'{bag}: no such bag')
    config = flight_config(args, bag)
    summary = replay_bag(bag, config, args.csv, bag_out=args.bag_out, storage=args.storage,
                         velocity_topic=args.velocity_topic,
                         battery_topic=args.battery_topic, wind_topic=args.wind_topic)
    rejected = sum(summary.rejected.values())
    energy_error = (abs(summary.predicted_energy_j - summary.measured_energy_j)
                    / summary.measured_energy_j * 100.0 if summary.measured_energy_j > 0
                    else float('nan'))
    print(f'{bag}: {summary.rows} rows to {args.csv}; in the air ({summary.airborne_rows} '
          f'rows, measured > half the prediction): power MAPE {summary.mape_pct:.2f} %, '
          f'energy {summary.measured_energy_j / 3600:.2f} Wh measured, '
          f'{summary.predicted_energy_j / 3600:.2f} Wh predicted ({energy_error:.2f} %); '
          f'{rejected} rejected, {summary.undecodable} undecodable'
          + (f'; bag written to {args.bag_out}' if args.bag_out else ''))
    return 0
