"""
The parameter reference (docs/parameter_reference.md), generated from the parameter table.

``python -m uav_power_estimator.jobs.reference docs/parameter_reference.md`` writes it; the
suite fails when the file in the repository differs from what the table generates.
"""

import sys
from typing import List, Optional, Sequence

from ..core.atomic import atomic_output
from ..core.battery_parameters import BATTERY_PARAMETERS
from ..core.parameters import (ENVIRONMENT_PARAMETERS, ESTIMATOR_PARAMETERS,
                               LEARNING_PARAMETERS, MISSION_PARAMETERS, PARAMETERS,
                               ParameterSpec)

_HEADER = """# Parameter reference

Generated from `uav_power_estimator/core/parameters.py` (the battery's keys:
`battery_parameters.py`) by
`python -m uav_power_estimator.jobs.reference docs/parameter_reference.md`; do not edit by hand
(`test/jobs/test_reference.py` fails when this file is stale). How files are read:
[parameter files](parameters.md).
"""


def _range(spec: ParameterSpec) -> str:
    if spec.choices:
        return ', '.join(f'`{choice}`' for choice in spec.choices)
    if spec.minimum is None and spec.maximum is None:
        return ''
    low = '' if spec.minimum is None else (
        f'> {spec.minimum:g}' if spec.exclusive_minimum else f'>= {spec.minimum:g}')
    high = '' if spec.maximum is None else f'<= {spec.maximum:g}'
    return ', '.join(part for part in (low, high) if part)


def _default(spec: ParameterSpec) -> str:
    if spec.required:
        return 'required'
    if spec.kind is bool:
        return 'true' if spec.default else 'false'
    return f'`{spec.default}`' if spec.kind is str else repr(spec.default)


def _table(specs: Sequence[ParameterSpec]) -> List[str]:
    rows = ['| key | paper | type | unit | default | range | meaning |',
            '| --- | --- | --- | --- | --- | --- | --- |']
    for spec in specs:
        meaning = spec.description.replace('|', r'\|')
        if spec.read_only:
            meaning += ' (read-only in the node)'
        rows.append(f'| `{spec.name}` | {spec.paper_symbol} | {spec.kind.__name__} | '
                    f'{spec.unit or "-"} | {_default(spec)} | {_range(spec)} | {meaning} |')
    return rows


def render_parameter_reference() -> str:
    """Return the Markdown reference of every parameter, grouped as the table groups them."""
    lines = [_HEADER]
    for title, specs in (('The airframe and the models', PARAMETERS),
                         ('The air: temperature, pressure, elevation', ENVIRONMENT_PARAMETERS),
                         ('Learning in flight ([learning](learning.md))', LEARNING_PARAMETERS),
                         ('Missions ([missions](missions.md))', MISSION_PARAMETERS),
                         ('The estimator and the diagnostics (node and replay)',
                          ESTIMATOR_PARAMETERS),
                         ('The battery ([battery](battery.md))', BATTERY_PARAMETERS)):
        lines += [f'## {title}', ''] + _table(specs) + ['']
    return '\n'.join(lines[:-1]) + '\n'


def main(argv: Optional[List[str]] = None) -> int:
    """Write the reference to the path given (``-`` for standard output)."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print('usage: python -m uav_power_estimator.jobs.reference OUT.md', file=sys.stderr)
        return 2
    with atomic_output(args[0]) as stream:
        stream.write(render_parameter_reference())
    return 0


if __name__ == '__main__':
    sys.exit(main())
