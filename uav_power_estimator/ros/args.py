"""
The node's ROS arguments read the way the command line reads its files: one reader.

rcl parses ``--params-file`` and ``-p`` itself, before any code of ours runs, and with rules
of its own: a missing or non-UTF-8 file, or an alias, stops ``rclpy.init`` with an RCLError
traceback; a typo such as ``airframe.rotrs`` is silently ignored; ``mass_kg: 2`` is an
integer, which a double parameter refuses. So before rclpy starts, :func:`prepare` reads
each ``--params-file`` with :func:`.core.config.read_parameter_sections` and each
``-p name:=value`` with ROS 2's typing, validates the values that apply to this node with
the parameter table (as ``uav-power`` does), and hands rcl a copy in canonical form, in
the same place among the arguments (so precedence is unchanged). Sections of other nodes
pass through, typed as rcl types them.
"""

from dataclasses import dataclass, field
import os
from pathlib import Path
import tempfile
from typing import Any, Dict, List, Optional, Sequence, Tuple

from ..core import rosyaml
from ..core.atomic import scratch_name
from ..core.config import check_values, NODE_NAME, read_parameter_sections, section_applies
from ..core.errors import ParameterError


@dataclass
class PreparedArguments:
    """
    Arguments for ``rclpy.init`` and the scratch folder of the canonical files.

    :ivar args: the arguments, with the checked copies in place of the parameter files.
    :ivar scratch: the folder holding those copies (remove it once rclpy has started).
    :ivar parameter_files: the parameter files as given, which no output may overwrite.
    :ivar values: this node's parameter values from the files and ``-p``, checked, the
        later given winning (as rcl merges them): what the node is started with, for a
        choice made before it exists (``lifecycle``).
    """

    args: List[str]
    scratch: Optional[Path] = None
    parameter_files: List[str] = field(default_factory=list)
    values: Dict[str, Any] = field(default_factory=dict)

    def cleanup(self) -> None:
        """Remove the canonical copies (rcl has read them during ``rclpy.init``)."""
        if self.scratch is not None and self.scratch.exists():
            for child in self.scratch.iterdir():
                child.unlink()
            self.scratch.rmdir()
        self.scratch = None


#: The ROS arguments that take a value as the next token.
_VALUE_FLAGS = ('-p', '--param', '-r', '--remap', '--params-file', '--log-level', '-e',
                '--enclave', '--log-config-file')


def _ros_arguments(args: Sequence[str]) -> List[Tuple[int, str, str]]:
    """Return ``(index of the value, flag, value)`` of every valued ROS argument."""
    found = []
    inside = False
    i = 0
    while i < len(args):
        token = args[i]
        if token == '--ros-args':
            inside = True
        elif token == '--' and inside:
            inside = False
        elif inside and token in _VALUE_FLAGS:
            if i + 1 >= len(args):
                raise ParameterError(f'{token} at the end of the arguments: no value')
            found.append((i + 1, token, args[i + 1]))
            i += 1
        i += 1
    return found


def node_name(args: Sequence[str]) -> str:
    """Return the node's absolute name after ``__node`` and ``__ns`` remaps in ``args``."""
    name, namespace = NODE_NAME, '/'
    for _index, flag, value in _ros_arguments(args):
        if flag in ('-r', '--remap'):
            key, _, target = value.partition(':=')
            if key == '__node':
                name = target
            elif key == '__ns':
                namespace = target if target.startswith('/') else '/' + target
    return namespace.rstrip('/') + '/' + name


def prepare(args: Sequence[str]) -> PreparedArguments:
    """
    Check the node's parameter files and ``-p`` values; return the arguments for rclpy.

    :param args: the process arguments (``sys.argv``).
    :raises ParameterError: one line naming the file or the parameter at fault.
    """
    node = node_name(args)
    prepared = PreparedArguments(list(args))
    try:
        for index, flag, value in _ros_arguments(args):
            if flag == '--params-file':
                prepared.args[index] = _checked_file(prepared, value, node)
                prepared.parameter_files.append(value)
            elif flag in ('-p', '--param'):
                prepared.args[index] = _checked_override(value, prepared.values)
    except BaseException:
        prepared.cleanup()
        raise
    return prepared


def _checked_file(prepared: PreparedArguments, path: str, node: str) -> str:
    sections = []
    for pattern, values in read_parameter_sections(path):
        if section_applies(pattern, node):
            values = check_values(values, source=path)
            prepared.values.update(values)
        sections.append((pattern, values))
    if prepared.scratch is None:
        # Named, then made: an interrupt while it is made leaves nothing (core.atomic).
        prepared.scratch = scratch_name(tempfile.gettempdir(), 'power_estimator_params_')
        try:
            prepared.scratch.mkdir(mode=0o700)
        except OSError:
            prepared.scratch = None  # nothing of this node's to remove
            raise
    handle, name = tempfile.mkstemp(dir=prepared.scratch, suffix='.yaml')
    with os.fdopen(handle, 'w', encoding='utf-8') as stream:
        stream.write(rosyaml.dump_sections(sections))
    return name


def _checked_override(text: str, values: Dict[str, Any]) -> str:
    name, sep, raw = text.partition(':=')
    if not sep or not name:
        raise ParameterError(f'-p {text!r}: expected NAME:=VALUE')
    if not raw.strip():
        raise ParameterError(f'-p {name}: no value')
    value = rosyaml.load(raw, source=f'-p {name}')
    if isinstance(value, dict) or value is None:
        raise ParameterError(f'-p {name}: expected a single value, got {raw!r}')
    checked = check_values({name: value}, source='-p')[name]
    values[name] = checked
    return f'{name}:={rosyaml.literal(checked)}'
