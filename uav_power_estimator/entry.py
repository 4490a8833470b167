"""
The console scripts' entry points: Ctrl-C at any moment is a clean stop, even mid-import.

The scripts import this small module first and the program inside the ``try``, so that a
Ctrl-C while rclpy, numpy or rosbags are still loading ends with exit code 130 (the shell's
code for an interrupt) instead of a KeyboardInterrupt traceback.
"""

from typing import List, Optional

#: The exit code of a command stopped by Ctrl-C before it did anything.
EXIT_INTERRUPTED = 130


def power_estimator(args: Optional[List[str]] = None) -> int:
    """Run the ``power_estimator`` node (:func:`.node.main`)."""
    try:
        from .node import main
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    return main(args)


def uav_power(args: Optional[List[str]] = None) -> int:
    """Run the ``uav-power`` command (:func:`.cli.main.main`)."""
    try:
        from .cli.main import main
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    return main(args)
