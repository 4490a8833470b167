"""``uav-power play``: publish a bag's messages over DDS at recorded timing."""

import argparse
from pathlib import Path

from .common import UsageError
from ..ros.player import play

#: Bounds of --rate: beyond them the timing means nothing (and sleeps would overflow).
MIN_RATE, MAX_RATE = 1e-3, 1e4
#: The longest --wait and --max-gap, in seconds.
MAX_WAIT_S = 3600.0


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``play`` subcommand."""
    parser = subparsers.add_parser(
        'play', help="publish a bag over DDS (like 'ros2 bag play')",
        description='Publish every message of a bag on its topic at the recorded timing, '
                    'scaled by --rate; for machines without rosbag2.')
    parser.add_argument('bag', metavar='BAG')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    parser.add_argument('--loop', action='store_true', help='start again at the end')
    parser.add_argument('--duration', type=float, default=None, metavar='S',
                        help='stop after S seconds of wall time')
    parser.add_argument('--topics', nargs='+', metavar='TOPIC', help='only these topics')
    parser.add_argument('--max-gap', type=float, default=10.0, metavar='S',
                        help='play a log-time gap longer than S seconds as S (default 10)')
    parser.add_argument('--wait', type=float, default=3.0, metavar='S',
                        help='wait up to S seconds for every topic to have a subscriber '
                             'before the first message (default 3)')
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power play``; return the exit code."""
    if not MIN_RATE <= args.rate <= MAX_RATE:
        raise UsageError(f'--rate must be between {MIN_RATE:g} and {MAX_RATE:g}')
    if args.duration is not None and not 0 < args.duration <= MAX_WAIT_S * 24:
        raise UsageError(f'--duration must be > 0 and at most {MAX_WAIT_S * 24:g} s')
    if not 0 < args.max_gap <= MAX_WAIT_S:
        raise UsageError(f'--max-gap must be > 0 and at most {MAX_WAIT_S:g} s')
    if not 0.0 <= args.wait <= MAX_WAIT_S:
        raise UsageError(f'--wait must be between 0 and {MAX_WAIT_S:g} s')
    counts = play(Path(args.bag), rate=args.rate, loop=args.loop, duration=args.duration,
                  topics=args.topics, wait_s=args.wait, max_gap_s=args.max_gap)
    notes = ''.join(f', {count} {what}' for count, what in (
        (counts.undecodable, 'undecodable skipped'),
        (counts.gaps_cut, f'log-time gaps cut to {args.max_gap:g} s')) if count)
    print(f'published {counts.published} messages from {args.bag}{notes}')
    return 0
