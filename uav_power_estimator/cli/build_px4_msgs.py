"""``uav-power build-px4-msgs``: build the px4_msgs subset the px4 profile reads."""

import argparse
from pathlib import Path

from ..ros.px4_build import DEFAULT_RELEASE, RELEASES


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``build-px4-msgs`` subcommand."""
    parser = subparsers.add_parser(
        'build-px4-msgs', help='build the px4_msgs subset for the px4 input profile',
        description="Build PX4's BatteryStatus, VehicleLocalPosition, VehicleOdometry and "
                    "Wind (px4_msgs, PX4's definitions, BSD-3-Clause) in the layout of one "
                    'PX4 release into WORKSPACE with colcon and ament_cmake, for a machine '
                    'without a PX4 workspace; print the line to source. A PX4 workspace '
                    'already has px4_msgs: source it instead.')
    parser.add_argument('workspace', metavar='WORKSPACE',
                        help='a colcon workspace folder (created if missing)')
    parser.add_argument('--px4-release', choices=RELEASES, default=DEFAULT_RELEASE,
                        help='the PX4 release whose message layout to build (default '
                             f'{DEFAULT_RELEASE}, the newest; 1.17 and main share it)')
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``uav-power build-px4-msgs``; return the exit code."""
    from ..ros.px4_build import build_px4_msgs
    workspace = Path(args.workspace)
    build_px4_msgs(workspace, release=args.px4_release)
    print(f'source {workspace.resolve() / "install" / "setup.bash"}')
    return 0
