"""Write a complete, commented ROS 2 parameter file (robot_localization style)."""

from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Set, Tuple, Union

from .atomic import atomic_output
from .parameters import ALL_PARAMETERS, PARAMETERS_BY_NAME, ParameterSpec
from .rosyaml import literal


def _literal(spec: ParameterSpec, value: Any) -> str:
    """Return the YAML text of a value, of its parameter's kind (:func:`.rosyaml.literal`)."""
    return literal(spec.kind(value))


def generated_comment(spec: ParameterSpec) -> str:
    """Return the comment :func:`render_parameter_file` writes: meaning [unit] (default)."""
    unit = f' [{spec.unit}]' if spec.unit else ''
    default = 'required' if spec.required else repr(spec.default)
    return f'{spec.description}{unit} ({default}).'


def _wrap(text: str, indent: str, width: int = 92) -> Iterable[str]:
    line = indent + '#'
    for word in text.split():
        if len(line) + 1 + len(word) > width and line.strip() != '#':
            yield line
            line = indent + '#'
        line += ' ' + word
    yield line


def render_parameter_file(values: Mapping[str, Any], *, header: Iterable[str] = (),
                          notes: Optional[Mapping[str, str]] = None) -> str:
    """
    Render every parameter of the table with its value and a comment above it.

    :param values: value per parameter name; missing ones get their default.
    :param header: comment lines at the top of the file.
    :param notes: extra comment per parameter name (for example a source).
    """
    notes = dict(notes or {})
    lines = [f'# {line}' if line else '#' for line in header]
    lines += ['/**:', '  ros__parameters:']
    groups: Dict[str, List[Tuple[ParameterSpec, str]]] = {}
    for spec in ALL_PARAMETERS:
        group, _, leaf = spec.name.rpartition('.')
        groups.setdefault(group, []).append((spec, leaf))
    opened: List[str] = []
    closed: Set[str] = set()
    for group, members in groups.items():
        parts = group.split('.') if group else []
        common = 0
        while common < min(len(parts), len(opened)) and parts[common] == opened[common]:
            common += 1
        for i in range(common, len(opened)):
            closed.add('.'.join(opened[:i + 1]))
        for i in range(common, len(parts)):
            path = '.'.join(parts[:i + 1])
            if path in closed:
                raise ValueError(f'parameter group {path} would be opened twice')
            lines.append('  ' * (2 + i) + f'{parts[i]}:')
        opened = parts
        indent = '  ' * (2 + len(parts))
        for spec, leaf in members:
            value = values.get(spec.name, spec.default)
            text = generated_comment(spec)
            if spec.name in notes:
                text += ' ' + notes[spec.name]
            lines.extend(_wrap(text, indent))
            lines.append(f'{indent}{leaf}: {_literal(spec, value)}')
    return '\n'.join(lines) + '\n'


def write_parameter_file(path: Union[str, Path], values: Mapping[str, Any], *,
                         header: Iterable[str] = (), notes: Optional[Mapping[str, str]] = None,
                         option: str = '') -> None:
    """Write :func:`render_parameter_file` to ``path`` atomically (``option`` names it)."""
    text = render_parameter_file(values, header=header, notes=notes)
    with atomic_output(path, option=option) as stream:
        stream.write(text)


def parameter_comments(path: Union[str, Path]) -> Dict[str, str]:
    """
    Return the comment above each parameter key of a parameter file, by full name.

    The file is read in the layout of :func:`render_parameter_file` (``/**:``,
    ``ros__parameters:``, then groups indented by two spaces); the comment lines right
    above a key are joined with spaces.

    :param path: a parameter file.
    """
    comments: Dict[str, str] = {}
    stack: List[str] = []
    comment: List[str] = []
    for raw in Path(path).read_text(encoding='utf-8').splitlines():
        stripped = raw.strip()
        indent = (len(raw) - len(raw.lstrip(' '))) // 2
        if stripped.startswith('#'):
            comment.append(stripped[1:].strip())
            continue
        if not stripped or ':' not in stripped:
            comment = []
            continue
        key, _, value = stripped.partition(':')
        # Indent 0 is '/**', 1 is 'ros__parameters'; parameter groups start at 2.
        stack = stack[:max(indent - 2, 0)]
        if indent >= 2 and not value.strip():
            stack.append(key)
        elif indent >= 2:
            comments['.'.join(stack + [key])] = ' '.join(comment)
        comment = []
    return comments


def read_parameter_header(path: Union[str, Path]) -> List[str]:
    """
    Return a parameter file's header: its comment lines before the first key, unmarked.

    The inverse of :func:`render_parameter_file`'s ``header``.

    :param path: a parameter file.
    """
    header: List[str] = []
    for line in Path(path).read_text(encoding='utf-8').splitlines():
        if not line.startswith('#'):
            break
        header.append(line[2:] if line.startswith('# ') else line[1:])
    return header


def read_parameter_notes(path: Union[str, Path]) -> Dict[str, str]:
    """
    Return the extra comment of each parameter in a file that render_parameter_file wrote.

    The inverse of its ``notes``: the comment above a key, less the generated text
    (meaning, unit, default). So a fitted file can carry the sources of its base file.

    :param path: a parameter file in the layout of :func:`render_parameter_file`.
    """
    notes: Dict[str, str] = {}
    for name, text in parameter_comments(path).items():
        spec = PARAMETERS_BY_NAME.get(name)
        generated = generated_comment(spec) if spec is not None else ''
        if generated and text.startswith(generated) and text != generated:
            notes[name] = text[len(generated):].strip()
    return notes
