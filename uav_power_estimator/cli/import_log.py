"""``uav-power import``: a PX4 ULog or ArduPilot DataFlash log as a rosbag2 bag."""

import argparse
from pathlib import Path

from .common import UsageError
from ..core.atomic import check_distinct


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``import`` subcommand."""
    parser = subparsers.add_parser(
        'import', help='convert a ULog or DataFlash log to a bag with mavros topics',
        description='Convert a PX4 ULog (.ulg) or an ArduPilot DataFlash log (.bin, .log; '
                    'told by content) into a rosbag2 bag with the mavros-style topics the '
                    'node reads (velocity_local, battery, local pose, global position), so '
                    'that Foxglove, PlotJuggler, replay and the node see the same flight.')
    parser.add_argument('log', metavar='LOG', help='the flight log')
    parser.add_argument('--out', required=True, metavar='BAG', help='the new bag folder')
    parser.add_argument('--storage', choices=('sqlite3', 'mcap'), default='mcap',
                        help='storage of the bag (default mcap)')
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power import``; return the exit code."""
    from ..sources.bags.writer import open_bag_writer  # rosbags: only the commands that write bags
    from ..sources.logs import read_log
    from ..jobs.bag_export import log_messages
    out = Path(args.out)
    check_distinct([('LOG', Path(args.log))], [], folders=[('--out', out)])
    if out.exists() or out.is_symlink():
        raise UsageError(f'--out {out}: already exists')
    log = read_log(args.log)
    custom = {'source_log': Path(args.log).name, 'source_format': log.format}
    if log.vehicle:
        custom['vehicle'] = log.vehicle
    written = 0
    with open_bag_writer(out, storage=args.storage, custom_data=custom) as bag:
        for message in log_messages(log):
            bag.write(*message)
            written += 1
    for note in log.notes:
        print(f'note: {args.log}: {note}')
    sources = ', '.join(f'{kind} from {log.sources.get(kind, "?")} ({count})'
                        for kind, count in log.messages().items())
    print(f'{args.log}: {log.format}{" of " + log.vehicle if log.vehicle else ""}, '
          f'{log.duration_s():.1f} s of battery data; wrote {written} messages to {out}: '
          f'{sources}')
    return 0
