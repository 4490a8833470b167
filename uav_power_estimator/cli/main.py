"""Entry point of the ``uav-power`` command."""

import sys
from typing import List, Optional

from . import curve, demo, fit, import_cmu, play, replay, study
from .common import OneLineParser, report_error, USER_ERRORS
from ..bags.reader import BagError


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
    fit.add_parser(subparsers)
    play.add_parser(subparsers)
    import_cmu.add_parser(subparsers)
    demo.add_parser(subparsers)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    """Parse arguments, run the subcommand, and turn user errors into one-line messages."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except (*USER_ERRORS, BagError) as error:
        return report_error(f'uav-power {args.command}', error)
    except OSError as error:
        return report_error(f'uav-power {args.command}', error)
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
