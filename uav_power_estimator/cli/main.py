"""Entry point of the ``uav-power`` command."""

import os
import signal
import sys
from typing import List, Optional

from . import (
    build_px4_msgs, curve, demo, fit, fleet, import_cmu, import_log, plan, play, replay, report,
    study)
from .common import OneLineParser, report_error
from ..core.errors import UavPowerError


def build_parser() -> OneLineParser:
    """Return the argument parser with every subcommand registered."""
    parser = OneLineParser(prog='uav-power',
                           description='Multi-rotor UAV power models, fitting and replay.')
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND',
                                       parser_class=OneLineParser)
    subparsers.required = True
    curve.add_parser(subparsers)
    study.add_parser(subparsers)
    replay.add_parser(subparsers)
    report.add_parser(subparsers)
    fit.add_parser(subparsers)
    fleet.add_parser(subparsers)
    plan.add_parser(subparsers)
    play.add_parser(subparsers)
    import_cmu.add_parser(subparsers)
    import_log.add_parser(subparsers)
    demo.add_parser(subparsers)
    build_px4_msgs.add_parser(subparsers)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    """Parse arguments, run the subcommand, and turn user errors into one-line messages."""
    parser = build_parser()
    args = parser.parse_args(argv)
    # SIGTERM unwinds like Ctrl-C, so that temporary outputs are removed on the way out.
    signal.signal(signal.SIGTERM, _terminate)
    try:
        return int(args.run(args))
    except BrokenPipeError:
        # The reader of standard output has gone (``| head``): stop as a shell tool does on
        # SIGPIPE, without a message, and without Python's complaint when it flushes.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
    except (UavPowerError, OSError) as error:
        return report_error(f'uav-power {args.command}', error)
    except KeyboardInterrupt:
        return 130


def _terminate(signum: int, _frame: object) -> None:
    """Turn SIGTERM into SystemExit(128 + 15): finally blocks and cleanups run."""
    raise SystemExit(128 + signum)


if __name__ == '__main__':
    sys.exit(main())
