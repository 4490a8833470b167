"""
The console scripts' entry points: Ctrl-C at any moment is a clean stop, even mid-import.

The scripts import this small module first and the program inside a guard, so that a
Ctrl-C while rclpy, numpy or rosbags are still loading ends with exit code 130 (the shell's
code for an interrupt) instead of a traceback. A Ctrl-C inside a C extension's import can
surface as another exception (numpy turns it into an ImportError): the guard notes the
signal itself, so such an error counts as the interrupt it is, and any other error still
propagates.
"""

import signal
from typing import Any, Callable, List, Optional

#: The exit code of a command stopped by Ctrl-C before it did anything.
EXIT_INTERRUPTED = 130


class _Interrupted(Exception):
    """The import was interrupted by Ctrl-C."""


def _load(load: Callable[[], Callable[[Optional[List[str]]], int]]
          ) -> Callable[[Optional[List[str]]], int]:
    """Run ``load`` (the imports of a program) with Ctrl-C noted; return the program."""
    interrupted = []

    def on_sigint(signum: int, frame: Any) -> None:
        interrupted.append(signum)
        raise KeyboardInterrupt

    previous = signal.getsignal(signal.SIGINT)
    guarded = previous is not signal.SIG_IGN  # a background job ignores Ctrl-C: keep it so
    if guarded:
        signal.signal(signal.SIGINT, on_sigint)
    try:
        return load()
    except KeyboardInterrupt:
        raise _Interrupted from None
    except Exception:  # noqa: B902  (re-raised unless Ctrl-C caused it)
        if interrupted:
            raise _Interrupted from None
        raise
    finally:
        if guarded:
            signal.signal(signal.SIGINT, previous)


def _node_main() -> Callable[[Optional[List[str]]], int]:
    from .ros.node import main
    return main


def _cli_main() -> Callable[[Optional[List[str]]], int]:
    from .cli.main import main
    return main


def _run(load: Callable[[], Callable[[Optional[List[str]]], int]],
         args: Optional[List[str]]) -> int:
    """Load a program under the Ctrl-C guard and run it; 130 if Ctrl-C came first."""
    try:
        main = _load(load)
    except _Interrupted:
        return EXIT_INTERRUPTED
    return main(args)


def power_estimator(args: Optional[List[str]] = None) -> int:
    """Run the ``power_estimator`` node (:func:`.node.main`)."""
    return _run(_node_main, args)


def uav_power(args: Optional[List[str]] = None) -> int:
    """Run the ``uav-power`` command (:func:`.cli.main.main`)."""
    return _run(_cli_main, args)
