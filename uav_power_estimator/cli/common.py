"""Argument parsing and error reporting shared by the ``uav-power`` subcommands."""

import argparse
from pathlib import Path
import sys
from typing import List, NoReturn, Optional

from ..core.config import load_config, ModelConfig, read_parameter_file
from ..core.errors import one_line, UsageError
from ..sources.topics import TopicNames

#: Exit code for bad input: arguments, files or parameters.
EXIT_USAGE = 2

__all__ = ['EXIT_USAGE', 'UsageError', 'OneLineParser', 'add_params_arguments',
           'add_topic_arguments', 'config_from_args', 'flight_config', 'report_error',
           'parse_int_list', 'topic_names']


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str) -> NoReturn:
        """Print ``PROG: error: MESSAGE`` on one line and exit with code 2."""
        self.exit(EXIT_USAGE, f'{self.prog}: error: {message}\n')


def add_params_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--params FILE`` and repeatable ``--param NAME=VALUE`` to a subcommand."""
    parser.add_argument('--params', required=True, metavar='FILE',
                        help='airframe parameter file (ROS 2 parameter YAML)')
    parser.add_argument('--param', action='append', default=[], metavar='NAME=VALUE',
                        help='override one parameter, for example airframe.payload_kg=0.5 '
                             '(repeatable)')


def config_from_args(args: argparse.Namespace) -> ModelConfig:
    """Load ``--params`` with the ``--param`` overrides; print load warnings on stderr."""
    config = load_config(args.params, args.param)
    for warning in config.warnings:
        print(f'warning: {warning}', file=sys.stderr)
    return config


def add_topic_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``--*-topic`` options that choose among several candidate topics."""
    parser.add_argument('--velocity-topic', help='TwistStamped topic, when several')
    parser.add_argument('--battery-topic', help='BatteryState topic, when several')
    parser.add_argument('--wind-topic', help='Vector3Stamped wind topic (with use_wind)')
    parser.add_argument('--pose-topic', help='PoseStamped topic giving the position, when '
                                             'several (read where the height is needed)')


def topic_names(args: argparse.Namespace) -> TopicNames:
    """Return the topics :func:`add_topic_arguments` named (None: by type)."""
    return TopicNames(args.velocity_topic, args.battery_topic, args.pose_topic,
                      args.wind_topic)


def flight_config(args: argparse.Namespace, bag: Path) -> ModelConfig:
    """
    Load ``--params`` and ``--param`` for one bag.

    The bag's recorded payload (metadata ``payload_kg``) sets ``airframe.payload_kg``
    unless ``--param airframe.payload_kg=...`` is given.
    """
    from ..sources.flights import config_for_bag  # rosbags: only the commands that read bags
    config = config_for_bag(read_parameter_file(args.params), bag, args.param,
                            source=str(args.params))
    for warning in config.warnings:
        print(f'warning: {warning}', file=sys.stderr)
    return config


def check_png_output(path: Optional[str], option: str) -> None:
    """
    Refuse a plot output whose name says another format: the plots are PNG only.

    A FIFO or a device (written into as it is) has no format to say.
    """
    if not path or path == '-':
        return
    target = Path(path)
    if target.exists() and not target.is_file():
        return
    if target.suffix.lower() != '.png':
        raise UsageError(f'{option} {path}: the plot is a PNG; name it .png')


def report_error(prog: str, error: BaseException) -> int:
    """Print a user error as one line and return the exit code."""
    print(f'{prog}: error: {one_line(error)}', file=sys.stderr)
    return EXIT_USAGE


def parse_int_list(text: Optional[str], option: str) -> Optional[List[int]]:
    """Parse ``4,6,8`` into integers; None stays None."""
    if text is None:
        return None
    try:
        values = [int(part) for part in text.split(',') if part.strip()]
    except ValueError:
        raise UsageError(f'{option} {text!r}: expected integers separated by commas'
                         ) from None
    if not values:
        raise UsageError(f'{option}: no value given')
    return values
