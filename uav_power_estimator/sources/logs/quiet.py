"""pymavlink's complaints about damaged bytes, held back: the reader reports in one line."""

import contextlib
import io
import os
import sys
import tempfile
from typing import Iterator, Optional


class Complaints:
    """What pymavlink printed about damaged bytes while :func:`quiet` held its output."""

    def __init__(self) -> None:
        """Start with none."""
        self.lines = 0

    def summary(self) -> str:
        """Return '' or one clause: how many complaints were swallowed."""
        return (f'{self.lines} complaints of pymavlink about damaged bytes (bad headers, '
                'unknown types) skipped' if self.lines else '')


@contextlib.contextmanager
def quiet(complaints: Optional[Complaints] = None) -> Iterator[None]:
    """
    Swallow what pymavlink prints about damaged bytes: the reader reports in one line.

    Its index is built in C, which writes to the process's file descriptors 1 and 2
    directly, so those are redirected too (into a scratch file whose lines are counted),
    beside Python's ``sys.stdout`` and ``sys.stderr``.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    with tempfile.TemporaryFile() as sink:
        saved = [os.dup(1), os.dup(2)]
        try:
            os.dup2(sink.fileno(), 1)
            os.dup2(sink.fileno(), 2)
            with contextlib.redirect_stdout(io.StringIO()) as out, \
                    contextlib.redirect_stderr(io.StringIO()) as err:
                yield
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            if complaints is not None:
                sink.seek(0)
                complaints.lines += (sink.read().count(b'\n') + out.getvalue().count('\n')
                                     + err.getvalue().count('\n'))


__all__ = ['Complaints', 'quiet']
