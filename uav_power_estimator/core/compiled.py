"""
Which form of the per-message modules runs: compiled with mypyc, or their Python sources.

``setup.py build_ext`` compiles the modules of :data:`COMPILED` with mypyc when it can
(docs/benchmarks.md): the same sources, type-checked and turned into C, which give the
same floats (``test_compiled_replay.py`` holds replay's CSV byte for byte equal in both
forms) at a fraction of the cost per message. Beside them it writes :data:`MANIFEST`, the
hash of each source of this package when it compiled.

The compiled form is used only when it was built from the sources present: one edited
source of this package, a missing manifest or extension, or ``UAV_POWER_INTERPRETED=1``
in the environment loads every one of them from its source instead. All or none:
compiled, they call each other directly, so an edited one would be passed over by the
others.

This module imports the standard library only: setup.py reads :data:`COMPILED` from it.
"""

import hashlib
import importlib.machinery
import importlib.util
import json
import os
from pathlib import Path
import sys
from types import ModuleType
from typing import Dict, FrozenSet, Mapping, Optional, Sequence

#: The modules compiled, under this package: the path of every velocity and battery
#: message, from the checks to the endurance.
COMPILED = (
    'air_sensors', 'airborne', 'atmosphere', 'battery_circuit', 'battery_energy',
    'battery_tracker', 'diagnostics', 'dynamic_terms', 'endurance', 'estimator',
    'learned_model', 'learning', 'power_model', 'power_ratio', 'regime_rule',
    'replay_rows', 'sample_checks', 'speed_mix', 'thrust', 'velocity_run', 'wind_learning')
#: The compiled modules' group: mypyc builds their shared library as ``GROUP__mypyc``.
GROUP = 'compiled_group'
#: The manifest setup.py writes beside the compiled modules.
MANIFEST = 'compiled.json'
#: Set (to anything but '' or 0) in the environment, the sources run even when compiled.
INTERPRETED_VARIABLE = 'UAV_POWER_INTERPRETED'

FOLDER = Path(__file__).resolve().parent


def source_hashes(folder: Path) -> Dict[str, str]:
    """
    Return the SHA-256 of every Python source under ``folder``, by its relative path.

    Every one, not only the compiled: the compiled code holds what it was compiled
    against of the modules it imports (a NamedTuple's fields, a constant).
    """
    return {path.relative_to(folder).as_posix(): hashlib.sha256(path.read_bytes()).hexdigest()
            for path in sorted(folder.rglob('*.py'))}


def _extension(folder: Path, name: str) -> bool:
    return any((folder / f'{name}{suffix}').is_file()
               for suffix in importlib.machinery.EXTENSION_SUFFIXES)


def why_interpreted(folder: Path = FOLDER, environ: Optional[Mapping[str, str]] = None) -> str:
    """
    Return why the sources of ``folder`` run rather than their compiled form ('' if not).

    :param environ: the environment (default ``os.environ``).
    """
    environ = os.environ if environ is None else environ
    if environ.get(INTERPRETED_VARIABLE, '') not in ('', '0'):
        return f'{INTERPRETED_VARIABLE} is set'
    try:
        manifest = json.loads((folder / MANIFEST).read_text(encoding='utf-8'))
        built = dict(manifest['sources'])
    except (OSError, ValueError, TypeError, KeyError):
        return 'not compiled'
    missing = [name for name in (*COMPILED, f'{GROUP}__mypyc') if not _extension(folder, name)]
    if missing:
        return f'no compiled {missing[0]}'
    now = source_hashes(folder)
    if built != now:
        changed = sorted(set(built) ^ set(now)) or sorted(
            name for name in now if built[name] != now[name])
        return f'{changed[0]} changed since it was compiled'
    return ''


class _Sources:
    """A meta path finder of the compiled modules' Python sources, ahead of their extensions."""

    def __init__(self, package: str, folder: Path, names: FrozenSet[str]) -> None:
        self._package, self._folder, self._names = package, folder, names

    def find_spec(self, fullname: str, path: Optional[Sequence[str]] = None,
                  target: Optional[ModuleType] = None
                  ) -> Optional[importlib.machinery.ModuleSpec]:
        """Return the spec of a compiled module's source; None for any other module."""
        package, _, name = fullname.rpartition('.')
        if package != self._package or name not in self._names:
            return None
        return importlib.util.spec_from_file_location(fullname, self._folder / f'{name}.py')


#: Why the sources run ('' when the compiled form does): set by :func:`install`.
WHY_INTERPRETED = 'not installed'


def install(package: str, folder: Path = FOLDER) -> str:
    """
    Make the compiled modules of ``package`` load from their sources unless trusted.

    Called by the package's ``__init__``, before any of them is imported.

    :returns: why the sources run, or '' when the compiled form does.
    """
    global WHY_INTERPRETED
    WHY_INTERPRETED = why_interpreted(folder)
    if WHY_INTERPRETED and not any(isinstance(finder, _Sources) for finder in sys.meta_path):
        sys.meta_path.insert(0, _Sources(package, folder, frozenset(COMPILED)))
    return WHY_INTERPRETED


def form() -> str:
    """Return ``compiled`` or ``interpreted (why)``: what runs the per-message path."""
    return f'interpreted ({WHY_INTERPRETED})' if WHY_INTERPRETED else 'compiled'


__all__ = ['COMPILED', 'form', 'GROUP', 'install', 'INTERPRETED_VARIABLE', 'MANIFEST',
           'source_hashes', 'why_interpreted']
