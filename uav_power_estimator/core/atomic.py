"""
Output files that appear whole or not at all, and never over an input.

- :func:`atomic_output` writes to a temporary file beside the target and renames it over
  the target when the block succeeds. A failed run leaves no partial file and the target,
  if it existed, untouched.
- Only regular files (or new paths) are renamed over. A symlink is followed to its target.
  A FIFO, a character device or ``-`` (standard output) is written directly, once the
  content is complete.
- :func:`all_or_nothing` groups a command's outputs: inside it, every output is staged,
  and none appears unless the whole block succeeds.
- :func:`check_distinct` refuses an output that resolves to an input, lies inside an input
  folder (a bag), or resolves to another output, naming both.
"""

import contextlib
import contextvars
import os
from pathlib import Path
import secrets
import shutil
import stat
import sys
import tempfile
from typing import Any, Callable, cast, IO, Iterator, List, Optional, Sequence, Tuple, Union

from .errors import OutputError

PathLike = Union[str, Path]


class _Transaction:
    """Staged outputs of one :func:`all_or_nothing` block, committed together."""

    def __init__(self) -> None:
        self.commits: List[Callable[[], None]] = []
        self.direct: List[Callable[[], None]] = []
        self.aborts: List[Callable[[], None]] = []

    def stage(self, commit: Callable[[], None], abort: Callable[[], None], *,
              direct: bool = False) -> None:
        (self.direct if direct else self.commits).append(commit)
        self.aborts.append(abort)

    def commit(self) -> None:
        # Writes into FIFOs, devices and stdout can fail (a full device, a closed pipe):
        # they go first, so that such a failure leaves no renamed file behind.
        try:
            for commit in self.direct + self.commits:
                commit()
        finally:
            self.abort()  # whatever is left over: temporary files of failed commits

    def abort(self) -> None:
        for abort in self.aborts:
            with contextlib.suppress(OSError):
                abort()
        self.commits.clear()
        self.direct.clear()
        self.aborts.clear()


_ACTIVE: contextvars.ContextVar[Optional[_Transaction]] = contextvars.ContextVar(
    'uav_power_estimator_outputs', default=None)


@contextlib.contextmanager
def all_or_nothing() -> Iterator[None]:
    """
    Stage every output written inside the block; publish them all when it succeeds.

    On any exception (Ctrl-C and SIGTERM included, see the CLI), the staged files are
    removed and no output appears. A block inside another is part of it: its outputs
    appear, or not, with the outer block's.
    """
    if _ACTIVE.get() is not None:
        yield
        return
    transaction = _Transaction()
    token = _ACTIVE.set(transaction)
    try:
        yield
    except BaseException:
        transaction.abort()
        raise
    finally:
        _ACTIVE.reset(token)
    transaction.commit()


@contextlib.contextmanager
def scratch_outputs() -> Iterator[None]:
    """
    Publish what is written inside at once, apart from an enclosing all_or_nothing block.

    For scratch files a command reads back before it is done (a replay's CSV in a
    temporary folder, say), which are no output of the command's own.
    """
    token = _ACTIVE.set(None)
    try:
        yield
    finally:
        _ACTIVE.reset(token)


def _finish(commit: Callable[[], None], abort: Callable[[], None], *,
            direct: bool = False) -> None:
    """Commit now, or at the end of the enclosing :func:`all_or_nothing` block."""
    transaction = _ACTIVE.get()
    if transaction is None:
        try:
            commit()
        finally:
            with contextlib.suppress(OSError):
                abort()
    else:
        transaction.stage(commit, abort, direct=direct)


#: How a scratch file is made: new, never through a symlink, not inherited by children
#: (the flags of :func:`tempfile.mkstemp`).
_SCRATCH_FLAGS = (os.O_RDWR | os.O_CREAT | os.O_EXCL | getattr(os, 'O_NOFOLLOW', 0)
                  | getattr(os, 'O_CLOEXEC', 0))


def scratch_name(folder: PathLike, prefix: str, suffix: str = '') -> Path:
    """
    Return a new name in ``folder`` for a scratch file or folder, not yet made.

    Make it inside the ``try`` that removes it (``os.open`` with ``O_EXCL``, ``mkdir``):
    :func:`tempfile.mkstemp` and :func:`tempfile.mkdtemp` give the name only once the
    scratch is made, and a Ctrl-C or a SIGTERM (which the CLI raises as SystemExit) that
    landed between the two left it behind.
    """
    return Path(folder) / f'{prefix}{secrets.token_hex(8)}{suffix}'


def output_target(path: PathLike, *, option: str = '') -> Tuple[Path, bool]:
    """
    Return ``(where to write, written directly)`` for an output path.

    ``-`` is standard output. A symlink is followed to its final target. An existing FIFO
    or character device is written directly; an existing regular file, or a new path in an
    existing folder, is replaced by rename.

    :raises OutputError: for a folder, another special file, or a missing parent folder.
    """
    name = f'{option} {path}' if option else str(path)
    if str(path) == '-':
        return Path('-'), True
    target = Path(os.path.realpath(path))
    try:
        mode = target.stat().st_mode
    except FileNotFoundError:
        if not target.parent.is_dir():
            raise OutputError(f'{name}: folder does not exist ({target.parent})') from None
        return target, False
    except OSError as error:
        raise OutputError(f'{name}: {error.strerror or error}') from None
    if stat.S_ISREG(mode):
        return target, False
    if stat.S_ISFIFO(mode) or stat.S_ISCHR(mode):
        return target, True
    if stat.S_ISDIR(mode):
        raise OutputError(f'{name}: is a folder, expected a file')
    raise OutputError(f'{name}: not a regular file, FIFO or character device')


@contextlib.contextmanager
def atomic_output(path: PathLike, *, mode: str = 'w', newline: str = '',
                  option: str = '') -> Iterator[IO[Any]]:
    """
    Open a temporary file for ``path``; it replaces ``path`` when the block succeeds.

    :param path: the final file name, ``-`` for standard output. Its folder must exist.
    :param mode: ``'w'`` for text (UTF-8) or ``'wb'`` for bytes.
    :param newline: passed to :func:`open` for text mode (``''`` suits the csv module).
    :param option: the command-line option of the output, for error messages.
    :raises OutputError: when the output cannot be created (naming the option and path).
    """
    target, direct = output_target(path, option=option)
    name = f'{option} {path}' if option else str(path)
    # Direct outputs are staged in the temporary folder, and copied once complete.
    folder = Path(tempfile.gettempdir()) if direct else target.parent
    temporary = str(scratch_name(folder, f'.{target.name}.', '.tmp'))

    def commit() -> None:
        if direct:
            _copy_into(temporary, target, name)
        else:
            os.chmod(temporary, 0o644)
            os.replace(temporary, target)

    def abort() -> None:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
    made = True  # until the making fails: an interrupt from here on removes it
    try:
        try:
            handle = os.open(temporary, _SCRATCH_FLAGS, 0o600)
        except OSError as error:
            made = False  # nothing of this command's to remove
            raise OutputError(f'{name}: cannot write: {error.strerror or error}') from None
        if 'b' in mode:
            stream = os.fdopen(handle, mode)
        else:
            stream = os.fdopen(handle, mode, encoding='utf-8', newline=newline)
        with stream:
            yield cast(IO[Any], _NamedStream(stream, name))
            try:
                stream.flush()
                os.fsync(stream.fileno())
            except OSError as error:
                raise OutputError(f'{name}: cannot write: {error.strerror or error}') from None
        # Replaced now, or with the other outputs of the command (all_or_nothing).
        _finish(commit, abort, direct=direct)
    except BaseException:
        if made:
            abort()
        raise


class _NamedStream:
    """An output file whose write errors name the output (a full disk, a size limit)."""

    def __init__(self, stream: IO[Any], name: str) -> None:
        self._stream, self._name = stream, name

    def write(self, data: Any) -> int:
        try:
            return self._stream.write(data)
        except OSError as error:
            raise OutputError(f'{self._name}: cannot write: '
                              f'{error.strerror or error}') from None

    def __getattr__(self, attribute: str) -> Any:
        return getattr(self._stream, attribute)


def _copy_into(temporary: str, target: Path, name: str) -> None:
    """Write a complete temporary file into a FIFO, a device or standard output."""
    try:
        with open(temporary, 'rb') as source:
            if str(target) == '-':
                sys.stdout.flush()
                shutil.copyfileobj(source, sys.stdout.buffer)
                sys.stdout.buffer.flush()
            else:
                with open(target, 'wb') as sink:
                    shutil.copyfileobj(source, sink)
    except BrokenPipeError:
        if str(target) != '-':
            raise OutputError(f'{name}: cannot write: the reader has gone') from None
        raise  # standard output's reader has gone (| head): the CLI ends quietly
    except OSError as error:
        raise OutputError(f'{name}: cannot write: {error.strerror or error}') from None


def publish_folder(temporary: Path, target: Path, *, cleanup: Path) -> None:
    """
    Rename a complete temporary folder to ``target``, which must not exist.

    It happens now, or at the end of the enclosing :func:`all_or_nothing` block;
    ``cleanup`` is removed either way.
    """
    def commit() -> None:
        if target.exists():
            raise OutputError(f'{target}: already exists')
        temporary.rename(target)

    def abort() -> None:
        shutil.rmtree(cleanup, ignore_errors=True)
    _finish(commit, abort)


def _resolved(path: PathLike) -> Path:
    return Path(os.path.realpath(path))


def check_distinct(inputs: Sequence[Tuple[str, Optional[PathLike]]],
                   outputs: Sequence[Tuple[str, Optional[PathLike]]], *,
                   folders: Sequence[Tuple[str, Optional[PathLike]]] = ()) -> None:
    """
    Refuse outputs that would overwrite an input or each other, through symlinks too.

    :param inputs: ``(option, path)`` of every input; a folder input (a bag) owns
        everything inside it. None entries are skipped.
    :param outputs: ``(option, path)`` of every output file; ``-`` is standard output,
        which two outputs cannot share.
    :param folders: ``(option, path)`` of outputs that are whole new folders (a bag): they
        own everything inside them, like folder inputs.
    :raises OutputError: one line naming the output and what it collides with.
    """
    claimed: List[Tuple[str, PathLike, Path, bool]] = []
    stdout_taken: Optional[str] = None
    entries = [(option, path, False) for option, path in outputs]
    entries += [(option, path, True) for option, path in folders]
    for option, path, is_folder in entries:
        if path is None:
            continue
        if str(path) == '-':
            if stdout_taken is not None:
                raise OutputError(f'{option} -: standard output is already {stdout_taken}')
            stdout_taken = option
            continue
        target = _resolved(path)
        for in_option, in_path in inputs:
            if in_path is None or str(in_path) == '-':
                continue
            source = _resolved(in_path)
            if target == source or source in target.parents:
                raise OutputError(f'{option} {path} would overwrite the input '
                                  f'{in_option} {in_path}')
        for other_option, other_path, other, other_is_folder in claimed:
            if (target == other or (other_is_folder and other in target.parents)
                    or (is_folder and target in other.parents)):
                raise OutputError(f'{option} {path} and {other_option} {other_path} are '
                                  'the same output')
        claimed.append((option, path, target, is_folder))


def output_folder(path: PathLike, *, option: str = '') -> Path:
    """
    Create the folder ``path`` for output files if it is missing; return it.

    Inside :func:`all_or_nothing`, a folder created here is removed again (when still
    empty) if the block fails, so a failed command leaves not even an empty folder.

    :raises OutputError: when it cannot be created, or exists and is not a folder.
    """
    folder = Path(os.path.realpath(path))
    name = f'{option} {path}' if option else str(path)
    if folder.is_dir():
        return folder
    if folder.exists():
        raise OutputError(f'{name}: exists and is not a folder')
    missing = [folder] + [parent for parent in folder.parents if not parent.exists()]

    def remove_if_empty() -> None:
        for created in missing:
            with contextlib.suppress(OSError):
                created.rmdir()
    transaction = _ACTIVE.get()
    if transaction is not None:  # staged first: an interrupt while it is made removes it
        transaction.stage(missing.clear, remove_if_empty)  # kept once the block succeeds
    try:
        folder.mkdir(parents=True)
    except OSError as error:
        raise OutputError(f'{name}: cannot create folder: {error.strerror or error}') from None
    return folder
