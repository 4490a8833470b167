"""
YAML as ROS 2 reads parameters: bounded, without aliases, scalars typed the way rcl types them.

ROS 2 parses parameter files and ``-p name:=value`` with rcl_yaml_param_parser, not with a
YAML library's own resolver. So a value means what rcl makes of it, here as in the node:

- unquoted ``true``/``True``/``TRUE``/``yes``/``Yes``/``YES``/``y``/``Y``/``on``/``On``/
  ``ON`` are true, the matching ``false``/``no``/``n``/``off`` forms false;
- an unquoted integer as C's ``strtol(value, NULL, 0)`` reads it whole (decimal, ``0x``
  hex, a leading ``0`` for octal) and within int64;
- else an unquoted floating-point number as ``strtod`` reads it whole without a range
  error, and ``.inf``/``.nan`` with their sign and case variants;
- anything else, and every quoted scalar, is a string.

So ``1:00`` is the string ``'1:00'`` (YAML 1.1 would read 60), ``0x4`` is 4 (as in ROS),
and an integer of 400 digits is a string, which validation then refuses with one line.

A parameter file is untrusted input: it is refused in one line when it is larger than
:data:`MAX_FILE_BYTES`, nests deeper than :data:`MAX_DEPTH`, holds more than
:data:`MAX_NODES` values, or uses an alias (``*name``), which rcl refuses too ("Will not
support aliasing"). Without aliases a document cannot expand beyond its own size: no
billion laughs, no recursion.
"""

from fractions import Fraction
import math
import re
from typing import Any, Dict, List, Mapping, Optional, Sequence, Set, Tuple

import yaml

from .errors import ParameterError

#: The largest parameter file read, in bytes (an airframe file is about 12 KB).
MAX_FILE_BYTES = 1 << 20
#: The deepest nesting of mappings and sequences.
MAX_DEPTH = 32
#: The most values (mapping entries, sequence items and scalars) in one document.
MAX_NODES = 100_000

_TRUE = frozenset(('Y', 'y', 'yes', 'Yes', 'YES', 'true', 'True', 'TRUE', 'on', 'On', 'ON'))
_FALSE = frozenset(('N', 'n', 'no', 'No', 'NO', 'false', 'False', 'FALSE', 'off', 'Off',
                    'OFF'))
_SPECIAL_FLOATS = {f'{sign}.{word}': value
                   for word, value in (('inf', math.inf), ('Inf', math.inf), ('INF', math.inf))
                   for sign in ('', '+')}
_SPECIAL_FLOATS.update({f'-.{word}': -math.inf for word in ('inf', 'Inf', 'INF')})
_SPECIAL_FLOATS.update({f'.{word}': math.nan for word in ('nan', 'NaN', 'NAN')})
#: C's isspace in the "C" locale: what strtol and strtod skip first.
_C_SPACE = ' \t\n\v\f\r'
#: What strtol(value, &end, 0) consumes, leading white space included.
_STRTOL = re.compile(r'[ \t\n\v\f\r]*([+-]?)(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)')
#: What strtod consumes: decimal (mantissa as group 1), hexadecimal, infinity and NaN.
_STRTOD_DECIMAL = re.compile(
    r'[ \t\n\v\f\r]*[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?')
_STRTOD_HEX = re.compile(
    r'[ \t\n\v\f\r]*([+-]?)0[xX]([0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)'
    r'(?:[pP]([+-]?[0-9]+))?')
_STRTOD_WORDS = re.compile(
    r'[ \t\n\v\f\r]*[+-]?(?:inf(?:inity)?|nan(?:\([0-9A-Za-z_]*\))?)', re.IGNORECASE)
_INT64 = (-(1 << 63), (1 << 63) - 1)
#: The smallest positive normal double: strtod reports a range error below it.
_MIN_NORMAL = 2.2250738585072014e-308


#: libyaml's loader when PyYAML was built with it (about ten times faster), else Python's.
_SAFE_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


def safe_load_yaml(text: str) -> Any:
    """Parse a YAML document as ``yaml.safe_load`` does, with libyaml when available."""
    return yaml.load(text, Loader=_SAFE_LOADER)


def ros_scalar(text: str, *, quoted: bool = False) -> Any:
    """
    Return a scalar typed as rcl_yaml_param_parser types it: bool, int, float or str.

    :param text: the scalar's text, as YAML gives it (quotes already removed).
    :param quoted: whether it was single- or double-quoted (then it is always a string).
    """
    if quoted:
        return text
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    match = _STRTOL.fullmatch(text)
    # int64 has at most 22 octal digits: a longer text is out of range (and would be slow).
    if match is not None and len(match.group(2)) <= 24:
        sign, digits = match.groups()
        if digits[:2] in ('0x', '0X'):
            value = int(digits[2:], 16)
        elif len(digits) > 1 and digits[0] == '0':
            value = int(digits[1:], 8)
        else:
            value = int(digits)
        value = -value if sign == '-' else value
        if _INT64[0] <= value <= _INT64[1]:
            return value
    if text in _SPECIAL_FLOATS:
        return _SPECIAL_FLOATS[text]
    number = _strtod(text)
    return text if number is None else number


def _strtod(text: str) -> Any:
    """Return strtod's reading of the whole text, or None (not a number, or a range error)."""
    if _STRTOD_WORDS.fullmatch(text):
        body = text.lstrip(_C_SPACE)
        value = math.inf if body.lstrip('+-')[:1] in 'iI' else math.nan
        return -value if body.startswith('-') else value
    hexadecimal = _STRTOD_HEX.fullmatch(text)
    decimal = None if hexadecimal else _STRTOD_DECIMAL.fullmatch(text)
    if hexadecimal is not None:
        sign, mantissa, exponent = hexadecimal.groups()
        try:
            value = float.fromhex(f'0x{mantissa}p{exponent or 0}')
        except OverflowError:
            return None  # overflow: ERANGE
        value = -value if sign == '-' else value
    elif decimal is not None:
        mantissa = decimal.group(1)
        value = float(text)
        if math.isinf(value):
            return None  # overflow: ERANGE
    else:
        return None
    if abs(value) < _MIN_NORMAL and mantissa.strip('0.'):
        # Below the normal range, strtod reports a range error unless the result is exact.
        # The exponent of a non-zero result there is bounded by the text's length, so the
        # exact value is cheap to build.
        if value == 0.0 or Fraction(abs(value)) != _exact(text, hexadecimal):
            return None
    return value


def _exact(text: str, hexadecimal: Optional['re.Match[str]']) -> Fraction:
    """Return the exact magnitude of a numeric text (for the underflow rule)."""
    if hexadecimal is None:
        return abs(Fraction(text.strip(_C_SPACE)))
    _sign, mantissa, exponent = hexadecimal.groups()
    whole, _, fraction = mantissa.partition('.')
    return (Fraction(int(whole + fraction, 16), 16 ** len(fraction))
            * Fraction(2) ** int(exponent or 0))


def load(text: str, *, source: str, max_bytes: int = MAX_FILE_BYTES,
         max_values: int = MAX_NODES, kind: str = 'parameter file') -> Any:
    """
    Parse one YAML document with ROS 2's typing and this module's limits.

    :param text: the document.
    :param source: the file (or option) it came from, for the message.
    :param max_bytes: a longer document is refused (a parameter file's limit by default).
    :param max_values: so is one of more values.
    :param kind: what the document is, for the message.
    :returns: dicts, lists and typed scalars; None for an empty document.
    :raises ParameterError: one line naming ``source``: not YAML, an alias, or too large.
    """
    if len(text) > max_bytes:
        raise ParameterError(f'{source}: larger than {max_bytes} bytes; too large for a '
                             f'{kind}')
    try:
        root = yaml.compose(text, Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader))
    except yaml.composer.ComposerError as error:
        raise ParameterError(f'{source}: {_problem(error)}') from None
    except yaml.YAMLError as error:
        raise ParameterError(f'{source}: not valid YAML{_where(error)}') from None
    if root is None:
        return None
    return _Builder(source, max_values).build(root, 0)


def _where(error: yaml.YAMLError) -> str:
    mark = getattr(error, 'problem_mark', None)
    return f' at line {mark.line + 1}' if mark is not None else ''


def _problem(error: yaml.YAMLError) -> str:
    text = ' '.join(str(getattr(error, 'problem', '') or error).split())
    return f'not valid YAML{_where(error)}: {text}'


class _Builder:
    """Turns a composed node graph into Python values, refusing aliases and excess."""

    def __init__(self, source: str, max_values: int = MAX_NODES) -> None:
        self.source = source
        self.max_values = max_values
        self.seen: Set[int] = set()

    def fail(self, node: yaml.Node, what: str) -> ParameterError:
        line = node.start_mark.line + 1 if node.start_mark is not None else 0
        return ParameterError(f'{self.source}: line {line}: {what}')

    def build(self, node: yaml.Node, depth: int) -> Any:
        if id(node) in self.seen:
            # A node met twice is an alias (*name); a recursive alias is a node inside
            # itself. ROS 2 refuses both.
            raise self.fail(node, 'this value is used again through an alias (*name); ROS 2 '
                            'does not support YAML aliases')
        self.seen.add(id(node))
        if len(self.seen) > self.max_values:
            raise self.fail(node, f'more than {self.max_values} values')
        if depth > MAX_DEPTH:
            raise self.fail(node, f'nested deeper than {MAX_DEPTH} levels')
        if isinstance(node, yaml.ScalarNode):
            return ros_scalar(node.value, quoted=node.style in ("'", '"'))
        if isinstance(node, yaml.SequenceNode):
            items: List[Any] = [self.build(item, depth + 1) for item in node.value]
            return items
        mapping: Dict[str, Any] = {}
        for key, value in node.value:
            if not isinstance(key, yaml.ScalarNode):
                raise self.fail(key, 'a mapping key that is not a plain name')
            self.build(key, depth + 1)
            name = key.value
            if name in mapping:
                raise self.fail(key, f'key {name!r} given twice')
            if isinstance(value, yaml.ScalarNode) and value.value == '' and not value.style:
                raise self.fail(value, f'no value for {name!r}')
            mapping[name] = self.build(value, depth + 1)
        return mapping


def literal(value: Any) -> str:
    """
    Return YAML text that rcl reads back as ``value``, with its type (bool, int, float, str).

    Floats always carry a point or an exponent, so that rcl never reads them as integers;
    strings are double-quoted, so that they stay strings.
    """
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return '.nan'
        if math.isinf(value):
            return '.inf' if value > 0 else '-.inf'
        if value != 0.0 and abs(value) < _MIN_NORMAL:
            return value.hex()  # exact: strtod reads a decimal subnormal as a range error
        text = repr(value)
        return text if any(c in text for c in '.en') else text + '.0'
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(literal(item) for item in value) + ']'
    return _quoted(str(value))


def _quoted(text: str) -> str:
    """Return ``text`` as a YAML double-quoted scalar, every non-printable escaped."""
    out = []
    for char in text:
        code = ord(char)
        if 0x20 <= code < 0x7f and char not in '"\\':
            out.append(char)
        elif code < 0x100:
            out.append(f'\\x{code:02x}')
        elif code < 0x10000:
            out.append(f'\\u{code:04x}')
        else:
            out.append(f'\\U{code:08x}')
    return '"' + ''.join(out) + '"'


def dump_sections(sections: Sequence[Tuple[str, Mapping[str, Any]]]) -> str:
    """Return a parameter file of ``(node name, flat values)`` sections in literal form."""
    lines: List[str] = []
    for node, values in sections:
        lines += [f'{_quoted(node)}:', '  ros__parameters:']
        lines += [f'    {_quoted(name)}: {literal(value)}' for name, value in values.items()]
    return '\n'.join(lines) + '\n'
