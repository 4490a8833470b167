"""Exceptions of the core, each carrying a one-line message for the user."""


class ParameterError(ValueError):
    """
    An airframe or model parameter is missing, malformed or out of range.

    The message is one line and names the offending key (and the file, when known).
    """


class ModelDomainError(ValueError):
    """
    A model was evaluated outside the range where its equations hold.

    Raised, for example, for a vertical descent so fast that the per-rotor thrust of
    equation (L) turns negative.
    """
