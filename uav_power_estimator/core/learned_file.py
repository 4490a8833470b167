"""
The learned file: the loaded parameter file plus what the node learned in flight.

It is a complete parameter file (:func:`.yamlfile.write_parameter_file`): every value of
the loaded file, with ``learning.*`` holding the learned values, their standard
deviations, the samples learned from and the UTC time. So it serves as
``learning.initial_file`` of the next flight (which then starts where this one ended) and
as a ``--params`` file of its own (whose model is then the learned one). It is written
atomically: a reader never sees half a file.
"""

import dataclasses
from datetime import datetime, timezone
from pathlib import Path
from typing import Optional, Sequence, Tuple, Union

from .atomic import check_distinct, output_target, PathLike
from .config import config_from_mapping, ModelConfig, read_parameter_file
from .errors import ParameterError
from .learning import LearnedState, NEUTRAL, with_state
from .yamlfile import read_parameter_notes, write_parameter_file


#: The keys a learned file holds (the node and replay write every one).
LEARNED_KEYS = tuple(NEUTRAL.parameter_values())
#: The keys a learned file may lack: those written before the descent was learned, whose
#: descent starts from its prior.
SINCE_DESCENT_KEYS = ('learning.descent_power_scale', 'learning.descent_power_scale_sd')


def utc_now() -> str:
    """Return the time now, UTC, as ISO 8601 to the second (``2026-12-16T09:30:00Z``)."""
    return datetime.now(timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ')


def write_learned_file(path: Union[str, Path], config: ModelConfig, state: LearnedState, *,
                       option: str = 'learning.output_file') -> None:
    """
    Write the learned file of ``config`` with ``state`` to ``path``, atomically.

    :param option: what names the path in an error message.
    :raises OutputError: when the file cannot be written (one line).
    """
    values = with_state(config.values, state)
    values['learning.initial_file'] = ''
    values['learning.output_file'] = ''
    notes = {}
    if config.source and Path(config.source).is_file():
        try:
            notes = read_parameter_notes(config.source)
        except (OSError, UnicodeDecodeError):
            notes = {}
    header = [f'Learned in flight by power_estimator from {config.source or "parameters"}:',
              f'{state.samples} battery samples, written {state.learned_on or utc_now()}.']
    write_parameter_file(path, values, header=header, notes=notes, option=option)


def initial_state(config: ModelConfig) -> Optional[LearnedState]:
    """
    Return the state of ``learning.initial_file``, or None to start from the file's prior.

    None when it names no file, and on a first flight: when it is ``learning.output_file``
    too (the chain of docs/learning.md) and does not exist yet, as the flight will write
    it (:func:`first_flight`).

    :raises ParameterError: as :func:`read_learned_state`.
    """
    path = config.learning.initial_file
    if not path or first_flight(config):
        return None
    return read_learned_state(path)


def first_flight(config: ModelConfig) -> bool:
    """Whether the learned file to start from is the one this flight writes, not there yet."""
    initial, output = config.learning.initial_file, config.learning.output_file
    return bool(initial and output) and not Path(initial).exists() and \
        Path(initial).resolve() == Path(output).resolve()


#: ``(option, path)`` of an input or output of a command or the node; None: not given.
Named = Tuple[str, Optional[PathLike]]


def check_learned_output(config: ModelConfig, *, inputs: Sequence[Named] = (),
                         outputs: Sequence[Named] = (), folders: Sequence[Named] = ()) -> None:
    """
    Refuse a ``learning.output_file`` that could not be written or would destroy a file.

    The learned file is an output like any other, checked before anything runs: its folder
    must exist and it must not be a folder, and it must not resolve (through symlinks too)
    to an input (a flight, the parameter file, a plan), lie inside an input bag, or be
    another output. ``learning.initial_file`` may name it: the next flight then starts
    where this one ends.

    :param inputs: ``(option, path)`` of the inputs.
    :param outputs: ``(option, path)`` of the other output files.
    :param folders: ``(option, path)`` of outputs that are whole folders (a bag).
    :raises OutputError: one line naming ``learning.output_file`` and the file it would
        destroy, or why it cannot be written.
    """
    path = config.learning.output_file
    if not path:
        return
    output_target(path, option='learning.output_file')
    check_distinct(inputs, [*outputs, ('learning.output_file', path)], folders=folders)


def save_learned(config: ModelConfig, state: LearnedState) -> str:
    """
    Write the learned file to ``learning.output_file``, stamped now; return its path.

    :returns: '' when ``learning.output_file`` is empty (nothing written).
    :raises OutputError: when the file cannot be written.
    """
    path = config.learning.output_file
    if path:
        write_learned_file(path, config, dataclasses.replace(state, learned_on=utc_now()))
    return path


def read_learned_state(path: Union[str, Path]) -> LearnedState:
    """
    Return the learned state of a learned file, validated as any parameter file.

    :raises ParameterError: one line naming the file and the key at fault.
    """
    # A learned file is a parameter file: it is refused as any bad parameter file is, and
    # one that lacks a learned key (cut short, or not a learned file) is refused too.
    values = read_parameter_file(path)
    missing = [name for name in LEARNED_KEYS
               if name not in values and name not in SINCE_DESCENT_KEYS]
    if missing:
        raise ParameterError(f'{path}: not a whole learned file: no {missing[0]} (the node '
                             'and replay write every learning.* value)')
    return config_from_mapping(values, source=str(path)).learned
