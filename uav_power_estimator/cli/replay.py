"""``uav-power replay``: run the node's estimator over a recorded flight."""

import argparse
from pathlib import Path
import sys

from .common import (
    add_params_arguments, add_topic_arguments, flight_config, topic_names, UsageError)
from ..core.atomic import all_or_nothing, check_distinct, output_target
from ..core.errors import InputError
from ..core.learned_file import check_learned_output
from ..core.mission.plan import read_mission
from ..jobs.replay import MISSION_COLUMNS, replay_bag, ReplaySummary
from ..sources.bags.reader import BagError


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``replay`` subcommand."""
    parser = subparsers.add_parser(
        'replay', help="replay a bag or a flight log through the node's estimator",
        description='Feed a recorded flight to the same estimator the power_estimator node '
                    'runs; write one CSV row per battery message and optionally a new bag '
                    'with the input and the output topics.')
    parser.add_argument('bag', metavar='FLIGHT',
                        help='rosbag2 folder (sqlite3 or mcap), ROS 1 .bag, PX4 ULog (.ulg) '
                             'or ArduPilot DataFlash log (.bin, .log), told by content')
    add_params_arguments(parser)
    parser.add_argument('--csv', required=True, metavar='OUT.csv', help='CSV output')
    parser.add_argument('--bag-out', metavar='OUT_BAG',
                        help='write a new rosbag2 bag with input and output topics')
    parser.add_argument('--storage', choices=('sqlite3', 'mcap'), default='mcap',
                        help='storage of --bag-out (default mcap)')
    parser.add_argument('--mission', metavar='PLAN',
                        help='a mission plan (QGroundControl .plan, waypoint CSV or YAML) to '
                             'follow: adds the columns ' + ','.join(MISSION_COLUMNS)
                             + ' (Wh) from the pose, and their topics to --bag-out')
    add_topic_arguments(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power replay``; return the exit code."""
    bag = Path(args.bag)
    inputs = [('FLIGHT', bag), ('--params', args.params)]
    if args.mission:
        inputs.append(('--mission', args.mission))
    check_distinct(inputs, [('--csv', args.csv)], folders=[('--bag-out', args.bag_out)])
    output_target(args.csv, option='--csv')
    if args.bag_out:
        if Path(args.bag_out).exists() or Path(args.bag_out).is_symlink():
            raise UsageError(f'--bag-out {args.bag_out}: already exists')
        if not Path(args.bag_out).resolve().parent.is_dir():
            raise UsageError(f'--bag-out {args.bag_out}: folder does not exist')
    if not bag.exists():
        raise BagError(f'{bag}: no such bag')
    config = flight_config(args, bag)
    check_learned_output(config, inputs=inputs, outputs=[('--csv', args.csv)],
                         folders=[('--bag-out', args.bag_out)])
    mission = read_mission(args.mission) if args.mission else None
    with all_or_nothing():
        summary = replay_bag(bag, config, args.csv, bag_out=args.bag_out,
                             storage=args.storage, topics=topic_names(args), mission=mission)
        if summary.rows == 0:  # nothing is written
            read = sum(summary.messages.values())
            raise InputError(f'{bag}: no battery message gave a row ({read} messages read'
                             f'{_reasons(summary)}, {summary.undecodable} undecodable)')
        velocity = summary.messages.get('velocity', 0)
        refused = sum(n for reason, n in summary.rejected.items()
                      if reason.startswith('velocity.'))
        if velocity and refused >= velocity:  # rows without a prediction: nothing written
            raise InputError(f'{bag}: no velocity message was accepted ({velocity} read'
                             f'{_reasons(summary)}), so no row has a prediction')
    for note in summary.notes:
        print(f'note: {bag}: {note}', file=sys.stderr)
    rejected = sum(summary.rejected.values())
    energy_error = (abs(summary.predicted_energy_j - summary.measured_energy_j)
                    / summary.measured_energy_j * 100.0 if summary.measured_energy_j > 0
                    else float('nan'))
    air = (f'power MAPE {summary.mape_pct:.2f} %, '
           f'energy {summary.measured_energy_j / 3600:.2f} Wh measured, '
           f'{summary.predicted_energy_j / 3600:.2f} Wh predicted ({energy_error:.2f} %)'
           if summary.airborne_rows else 'none, so no power MAPE and no energy error')
    print(f'{bag}: {summary.rows} rows to {args.csv}; in the air ({summary.airborne_rows} '
          f'rows, measured > half the prediction): {air}; '
          f'{rejected} rejected{_reasons(summary)}, {summary.undecodable} undecodable'
          + (f'; bag written to {args.bag_out}' if args.bag_out else ''),
          file=sys.stderr if args.csv == '-' else sys.stdout)
    return 0


def _reasons(summary: ReplaySummary) -> str:
    """Return `` (reason count, ...)`` of the rejected samples, or ''."""
    counts = {reason: count for reason, count in summary.rejected.items() if count}
    if not counts:
        return ''
    return ' (' + ', '.join(f'{reason} {count}' for reason, count in sorted(counts.items())
                            ) + ')'
