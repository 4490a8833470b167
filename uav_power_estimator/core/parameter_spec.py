"""One key of the parameter table: its kind, unit, range and default, and its check."""

from dataclasses import dataclass
import math
from typing import Any, Optional, Tuple, Union

from .errors import ParameterError

Scalar = Union[bool, int, float, str]


class _Required:
    """Marker of a parameter that has no default and must be given."""

    def __repr__(self) -> str:
        return 'REQUIRED'


REQUIRED = _Required()


@dataclass(frozen=True)
class ParameterSpec:
    """
    Description of one parameter key.

    :ivar name: the full dotted key, as in the YAML file (``airframe.rotors``).
    :ivar kind: ``int``, ``float``, ``str`` or ``bool``.
    :ivar default: the default value, or :data:`REQUIRED`.
    :ivar unit: the SI unit (``''`` when dimensionless).
    :ivar description: one sentence of meaning.
    :ivar minimum: the smallest admissible value (numbers only), or None.
    :ivar maximum: the largest admissible value (numbers only), or None.
    :ivar exclusive_minimum: when True, ``minimum`` itself is not admissible.
    :ivar choices: the admissible values of a string parameter, or None.
    :ivar paper_symbol: the symbol of the paper's Table 1 or text, when there is one (the
        parameter reference shows it).
    :ivar read_only: the node takes it at start-up only (declared read-only).
    :ivar setting: the field of :class:`.settings.EstimatorSettings` it fills, or ``''``.
    """

    name: str
    kind: type
    default: Any
    unit: str
    description: str
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    exclusive_minimum: bool = False
    choices: Optional[Tuple[str, ...]] = None
    paper_symbol: str = ''
    read_only: bool = False
    setting: str = ''

    @property
    def required(self) -> bool:
        """Whether the key must be given (it has no default)."""
        return self.default is REQUIRED

    def validate(self, value: Any, *, source: str = '') -> Scalar:
        """
        Return ``value`` converted to this parameter's kind, or raise ParameterError.

        :param value: the raw value (from YAML, a ``NAME=VALUE`` override or a ROS parameter).
        :param source: where the value came from, for the message (a file name).
        """
        where = f'{source}: ' if source else ''
        converted = _convert(self, value, where)
        if self.kind in (int, float) and isinstance(converted, (int, float)):
            if not math.isfinite(converted):
                raise ParameterError(f'{where}{self.name} must be finite, got {value!r}')
            low_fails = self.minimum is not None and (
                converted <= self.minimum if self.exclusive_minimum
                else converted < self.minimum)
            if low_fails:
                relation = '>' if self.exclusive_minimum else '>='
                raise ParameterError(
                    f'{where}{self.name} must be {relation} {self.minimum:g}, got {value!r}')
            if self.maximum is not None and converted > self.maximum:
                raise ParameterError(
                    f'{where}{self.name} must be <= {self.maximum:g}, got {value!r}')
        if self.choices is not None and converted not in self.choices:
            raise ParameterError(
                f'{where}{self.name} must be one of {", ".join(self.choices)}, got {value!r}')
        return converted


def _convert(spec: ParameterSpec, value: Any, where: str) -> Scalar:
    """Convert a raw value to the spec's kind without silent truncation."""
    bad = ParameterError(
        f'{where}{spec.name} must be of type {spec.kind.__name__}, got {value!r}')
    if spec.kind is bool:
        if isinstance(value, bool):
            return value
        raise bad
    if isinstance(value, bool):
        raise bad
    if spec.kind is int:
        if isinstance(value, int):
            return value
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise bad
    if spec.kind is float:
        if isinstance(value, (int, float)):
            return float(value)
        raise bad
    if isinstance(value, str):
        return value
    raise bad


def spec(name: str, kind: type, default: Any, unit: str, description: str,
         **limits: Any) -> ParameterSpec:
    """Return the spec of one key (``limits`` are :class:`ParameterSpec`'s other fields)."""
    return ParameterSpec(name=name, kind=kind, default=default, unit=unit,
                         description=description, **limits)
