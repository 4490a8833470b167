"""
The exceptions of uav_power_estimator: one root, each carrying a one-line message.

Every error a user can cause derives from :class:`UavPowerError`, so the command line has
one handler (one line on stderr, exit code 2) and a library user one ``except``.
"""


def one_line(error: BaseException) -> str:
    """Return an exception's text on one line (its type's name when it has none)."""
    return ' '.join(str(error).split()) or type(error).__name__


class UavPowerError(Exception):
    """The root: bad input or a bad request, with a one-line message naming its cause."""


class UsageError(UavPowerError):
    """A bad command-line request: an option, a combination of options, a missing file."""


class ParameterError(UavPowerError, ValueError):
    """
    An airframe or model parameter is missing, malformed or out of range.

    The message is one line and names the offending key (and the file, when known).
    """


class ModelDomainError(UavPowerError, ValueError):
    """
    A model was evaluated outside the range where its equations hold.

    Raised, for example, for a vertical descent so fast that the per-rotor thrust of
    equation (L) turns negative.
    """


class InputError(UavPowerError):
    """An input file (a bag, a log, a data set) cannot be used; the message names it."""


class OutputError(UavPowerError):
    """An output cannot be written, or would overwrite an input or another output."""


class FitError(UavPowerError):
    """A fit produced coefficients that cannot be trusted; nothing is written."""
