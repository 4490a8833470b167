"""
Write output files atomically: a temporary file beside the target, then a rename.

A run that fails half-way leaves no partial output: the temporary file is removed and
the target, if it existed, is untouched.
"""

import contextlib
import os
from pathlib import Path
import tempfile
from typing import IO, Iterator, Union


@contextlib.contextmanager
def atomic_output(path: Union[str, Path], *, mode: str = 'w', newline: str = ''
                  ) -> Iterator[IO]:
    """
    Open a temporary file beside ``path``; rename it to ``path`` when the block succeeds.

    :param path: the final file name. Its folder must exist.
    :param mode: ``'w'`` for text (UTF-8) or ``'wb'`` for bytes.
    :param newline: passed to :func:`open` for text mode (``''`` suits the csv module).
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path('.')
    handle, temporary = tempfile.mkstemp(dir=folder, prefix=f'.{target.name}.',
                                         suffix='.tmp')
    try:
        if 'b' in mode:
            stream = os.fdopen(handle, mode)
        else:
            stream = os.fdopen(handle, mode, encoding='utf-8', newline=newline)
        with stream:
            yield stream
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o644)
        os.replace(temporary, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise
