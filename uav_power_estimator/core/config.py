"""
The loader: a ROS 2 parameter file plus ``NAME=VALUE`` overrides to a validated model.

The node, the replay tool and the command line all build their model through
:func:`load_config` (or :func:`config_from_mapping` for values that are already parsed,
such as ROS parameters), so that one file means the same everywhere.
"""

from dataclasses import dataclass, field
import difflib
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

import yaml

from .airframe import Airframe
from .coefficients import Coefficients, FittedCoefficients
from .errors import ParameterError
from .liu2017 import Liu2017Coefficients
from .parameters import ALL_PARAMETERS, PARAMETERS_BY_NAME, Scalar
from .settings import EstimatorSettings, SETTINGS_PARAMETER_NAMES

#: Key prefixes owned by the core: an unknown key under one of them is a typo.
CORE_NAMESPACES = tuple(sorted({spec.name.split('.')[0] + '.' for spec in ALL_PARAMETERS
                               if '.' in spec.name}))


@dataclass(frozen=True)
class ModelConfig:
    """
    Everything the power models need, validated.

    :ivar airframe: the physical parameters.
    :ivar vertical_variant: ``paper`` or ``continuous`` (see :mod:`.gong`).
    :ivar liu2017: coefficients of the Liu 2017 baseline.
    :ivar estimator: options of the estimator (node and replay).
    :ivar fitted: fitted coefficients when ``model.coefficients`` is ``fitted``, else None.
    :ivar values: every core parameter by full name, defaults filled in.
    :ivar extra: keys of the file outside the core namespaces (for example node options).
    :ivar warnings: notes for the user that do not stop the load (an odd rotor count).
    :ivar source: the file the values came from, or ``''``.
    """

    airframe: Airframe
    vertical_variant: str
    liu2017: Liu2017Coefficients
    estimator: EstimatorSettings
    fitted: Optional[FittedCoefficients]
    values: Mapping[str, Scalar]
    extra: Mapping[str, Any] = field(default_factory=dict)
    warnings: Tuple[str, ...] = ()
    source: str = ''


def _flatten(tree: Mapping[str, Any], prefix: str = '') -> Dict[str, Any]:
    flat: Dict[str, Any] = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            flat.update(_flatten(value, name + '.'))
        else:
            flat[name] = value
    return flat


def read_parameter_file(path: Union[str, Path]) -> Dict[str, Any]:
    """
    Read a ROS 2 parameter YAML file into a flat ``{dotted.name: value}`` dict.

    The file holds one or more node sections (``/**`` or a node name), each with a
    ``ros__parameters`` mapping; nested mappings are joined with dots as ROS does. The
    sections are merged in file order, so a named node section after ``/**`` wins.

    :raises ParameterError: with a one-line message naming the file, when it cannot be read or
        is not a parameter file.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) and error.strerror else error
        raise ParameterError(f'{path}: cannot read parameter file: {reason}') from None
    try:
        document = safe_load_yaml(text)
    except yaml.YAMLError as error:
        mark = getattr(error, 'problem_mark', None)
        where = f' at line {mark.line + 1}' if mark is not None else ''
        raise ParameterError(f'{path}: not valid YAML{where}') from None
    if not isinstance(document, Mapping):
        raise ParameterError(f'{path}: not a ROS 2 parameter file (expected a mapping of '
                             'node names to ros__parameters)')
    flat: Dict[str, Any] = {}
    for node, section in document.items():
        if not isinstance(section, Mapping) or 'ros__parameters' not in section:
            raise ParameterError(f'{path}: section {node!r} has no ros__parameters mapping')
        parameters = section['ros__parameters']
        if not isinstance(parameters, Mapping):
            raise ParameterError(f'{path}: ros__parameters of {node!r} is not a mapping')
        flat.update(_flatten(parameters))
    return flat


#: libyaml's loader when PyYAML was built with it (about ten times faster), else Python's.
_SAFE_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


def safe_load_yaml(text: str) -> Any:
    """Parse a YAML document as ``yaml.safe_load`` does, with libyaml when available."""
    return yaml.load(text, Loader=_SAFE_LOADER)


def parse_override(text: str) -> Tuple[str, Any]:
    """
    Parse one ``NAME=VALUE`` override; VALUE is read as a YAML scalar (4, 0.5, paper).

    :raises ParameterError: when the text has no ``=``, an empty name, or a non-scalar value.
    """
    name, sep, raw = text.partition('=')
    name = name.strip()
    if not sep or not name:
        raise ParameterError(f'--param {text!r}: expected NAME=VALUE')
    try:
        value = yaml.safe_load(raw) if raw.strip() else ''
    except yaml.YAMLError:
        raise ParameterError(f'--param {name}: cannot parse value {raw!r}') from None
    if isinstance(value, (list, dict)) or value is None:
        raise ParameterError(f'--param {name}: expected a single value, got {raw!r}')
    return name, value


def _unknown_key_message(name: str, where: str) -> str:
    close = difflib.get_close_matches(name, PARAMETERS_BY_NAME.keys(), n=1)
    hint = f' (did you mean {close[0]}?)' if close else ''
    return f'{where}unknown parameter {name}{hint}'


def config_from_mapping(values: Mapping[str, Any], *, source: str = '') -> ModelConfig:
    """
    Validate flat ``{name: value}`` parameters and build the model configuration.

    :raises ParameterError: one line naming the first missing, unknown or invalid key.
    """
    where = f'{source}: ' if source else ''
    checked: Dict[str, Scalar] = {}
    extra: Dict[str, Any] = {}
    for name, value in values.items():
        if name in PARAMETERS_BY_NAME:
            checked[name] = PARAMETERS_BY_NAME[name].validate(value, source=source)
        elif name.startswith(CORE_NAMESPACES):
            raise ParameterError(_unknown_key_message(name, where))
        else:
            extra[name] = value
    for spec in ALL_PARAMETERS:
        if spec.name not in checked:
            if spec.required:
                raise ParameterError(f'{where}missing required parameter {spec.name}')
            checked[spec.name] = spec.default
    warnings: List[str] = []
    rotors = int(checked['airframe.rotors'])
    if rotors % 2:
        warnings.append(f'{where}airframe.rotors is {rotors}: the paper derives its models '
                        'for even rotor counts only')
    airframe = Airframe(**{name.split('.', 1)[1]: value for name, value in checked.items()
                           if name.startswith('airframe.')})
    liu = Liu2017Coefficients(**{name.split('.', 1)[1]: value
                                 for name, value in checked.items()
                                 if name.startswith('liu2017.')})
    settings = EstimatorSettings(**{field_name: checked[name] for field_name, name
                                    in SETTINGS_PARAMETER_NAMES.items()})
    fitted = _fitted(checked, airframe, where) if checked['model.coefficients'] == 'fitted' \
        else None
    return ModelConfig(airframe=airframe, vertical_variant=str(checked['model.vertical_variant']),
                       liu2017=liu, estimator=settings, fitted=fitted, values=checked,
                       extra=extra, warnings=tuple(warnings), source=source)


def _fitted(checked: Mapping[str, Scalar], airframe: Airframe, where: str
            ) -> FittedCoefficients:
    forward = [float(checked[f'model.forward.c{i}']) for i in range(1, 6)]
    if forward[0] + forward[2] <= 0.0:
        raise ParameterError(f'{where}model.coefficients is fitted but model.forward.c1 + '
                             'model.forward.c3 (the hover power) is 0')
    sets = []
    for regime in ('ascent', 'descent'):
        vertical = [float(checked[f'model.{regime}.c{i}']) for i in range(6, 10)]
        if vertical[1] <= 0.0:
            raise ParameterError(f'{where}model.coefficients is fitted but '
                                 f'model.{regime}.c7 (W / 2) is 0')
        sets.append(Coefficients(*forward, *vertical))
    reference = (float(checked['model.reference_weight_n'])
                 or airframe.mass_kg * airframe.gravity_mps2)
    return FittedCoefficients(forward=sets[0], ascent=sets[0], descent=sets[1],
                              reference_weight_n=reference)


def apply_overrides(values: Mapping[str, Any], overrides: Iterable[str]) -> Dict[str, Any]:
    """Return ``values`` updated with ``NAME=VALUE`` overrides (core names only)."""
    merged = dict(values)
    for text in overrides:
        name, value = parse_override(text)
        if name not in PARAMETERS_BY_NAME:
            raise ParameterError(_unknown_key_message(name, '--param: '))
        merged[name] = value
    return merged


def load_config(path: Union[str, Path], overrides: Iterable[str] = ()) -> ModelConfig:
    """
    Load a parameter file, apply ``NAME=VALUE`` overrides, and validate the whole.

    :raises ParameterError: one line naming the file or the key at fault.
    """
    values = apply_overrides(read_parameter_file(path), overrides)
    return config_from_mapping(values, source=str(path))
