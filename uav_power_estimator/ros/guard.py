"""
The one guard of every callback and timer of the node: a callback never raises.

rclpy lets an exception out of a callback end ``spin``, and with it the node. Each
subscription, service-free timer and the px4 profile's callbacks are wrapped by
:func:`guarded`, which hands an exception to the node's report (counted in the
diagnostics as ``internal_errors``, logged throttled) and returns.
"""

from typing import Callable


#: Takes what failed (``'velocity callback'``) and the exception.
Report = Callable[[str, Exception], None]


def guarded(what: str, callback: Callable[..., object], report: Report
            ) -> Callable[..., None]:
    """
    Return ``callback`` wrapped so that an exception goes to ``report`` and no further.

    :param what: names the callback in the report.
    :param callback: a subscription's or timer's callback.
    :param report: receives ``what`` and the exception.
    """
    def run(*args: object) -> None:
        try:
            callback(*args)
        except Exception as error:  # noqa: B902  (a callback never raises)
            report(what, error)

    run.__name__ = getattr(callback, '__name__', 'callback')
    run.__doc__ = callback.__doc__
    return run
