"""
Check that the installed environment is exactly the lock, and the lock covers setup.py.

Run by the Makefile after every install (so by `make test`, and so by CI on a clean clone):

- every requirement that setup.py declares (install_requires and every extra, read from the
  installed package's own metadata) is pinned in the lock, at a version inside its range;
- every distribution installed in the environment is pinned in the lock, at that version;
- every pin of the lock is installed.

A disagreement prints one line per finding and exits 1: run `make lock` to move the lock.
"""

import argparse
from importlib import metadata
from pathlib import Path
import sys

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

PROJECT = 'uav_power_estimator'


def read_lock(path: Path) -> dict[str, Version]:
    """
    Return the lock's pins, by canonical name.

    :param path: the constraints file (``name==version`` lines, ``#`` comments).
    :returns: the pinned version of each distribution.
    :raises SystemExit: on a line that is not an exact pin.
    """
    pins: dict[str, Version] = {}
    for number, raw in enumerate(path.read_text(encoding='utf-8').splitlines(), start=1):
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        requirement = Requirement(line)
        specifiers = list(requirement.specifier)
        if len(specifiers) != 1 or specifiers[0].operator != '==':
            raise SystemExit(f'{path}:{number}: not an exact pin: {line}')
        pins[canonicalize_name(requirement.name)] = Version(specifiers[0].version)
    return pins


def declared_requirements() -> list[Requirement]:
    """
    Return what setup.py declares, install_requires and every extra alike.

    :returns: the requirements of the installed project's metadata, markers dropped.
    """
    return [Requirement(text.split(';', 1)[0])
            for text in metadata.requires(PROJECT) or []]


def installed() -> dict[str, Version]:
    """
    Return every distribution an installer put here but the project itself, by name.

    The ROS 2 wheels also carry their packages' own setuptools ``.egg-info`` folders, which
    no installer wrote (no INSTALLER file): those are not distributions of their own.

    :returns: the installed version of each distribution, by canonical name.
    """
    found: dict[str, Version] = {}
    for distribution in metadata.distributions():
        if distribution.read_text('INSTALLER') is None:
            continue
        name = canonicalize_name(distribution.metadata['Name'])
        if name != canonicalize_name(PROJECT):
            found[name] = Version(distribution.version)
    return found


def findings(lock: dict[str, Version], declared: list[Requirement],
             present: dict[str, Version]) -> list[str]:
    """
    Return every disagreement between the lock, setup.py and the environment.

    :param lock: the lock's pins.
    :param declared: what setup.py declares.
    :param present: what is installed.
    :returns: one line per disagreement, empty when they agree.
    """
    lines = []
    for requirement in declared:
        name = canonicalize_name(requirement.name)
        if name not in lock:
            lines.append(f'setup.py asks for {requirement} and the lock does not pin it')
        elif not requirement.specifier.contains(lock[name], prereleases=True):
            lines.append(f'setup.py asks for {requirement} and the lock pins {lock[name]}')
    for name, version in sorted(present.items()):
        if name not in lock:
            lines.append(f'{name} {version} is installed and the lock does not pin it')
        elif lock[name] != version:
            lines.append(f'{name} {version} is installed and the lock pins {lock[name]}')
    lines.extend(f'the lock pins {name}=={version} and it is not installed'
                 for name, version in sorted(lock.items()) if name not in present)
    return lines


def moves(before: dict[str, Version], after: dict[str, Version]) -> list[str]:
    """
    Return what moved between two locks, a line per distribution.

    :param before: the older lock's pins.
    :param after: the newer lock's pins.
    :returns: ``name old -> new``, ``name added new`` or ``name removed old`` lines.
    """
    lines = []
    for name in sorted(before.keys() | after.keys()):
        if name not in before:
            lines.append(f'{name} added {after[name]}')
        elif name not in after:
            lines.append(f'{name} removed {before[name]}')
        elif before[name] != after[name]:
            lines.append(f'{name} {before[name]} -> {after[name]}')
    return lines


def main() -> int:
    """
    Check the environment against the lock; print each finding.

    :returns: 0 when they agree, 1 otherwise.
    """
    parser = argparse.ArgumentParser(description=(__doc__ or '').strip().splitlines()[0])
    parser.add_argument('--lock', type=Path, default=Path('constraints.txt'))
    parser.add_argument('--moved-from', type=Path,
                        help='only list what moved from this older lock to --lock')
    arguments = parser.parse_args()
    lock = read_lock(arguments.lock)
    if arguments.moved_from is not None:
        for line in moves(read_lock(arguments.moved_from), lock) or ['nothing moved']:
            print(line)
        return 0
    lines = findings(lock, declared_requirements(), installed())
    for line in lines:
        print(f'check_lock: {arguments.lock}: {line}', file=sys.stderr)
    if lines:
        print('check_lock: the lock and setup.py or the environment disagree; '
              'run `make lock` to move the lock', file=sys.stderr)
        return 1
    print(f'check_lock: the {len(lock)} pins of {arguments.lock} are installed exactly, '
          'every requirement of setup.py among them')
    return 0


if __name__ == '__main__':
    sys.exit(main())
