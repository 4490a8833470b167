"""The lock (constraints.txt): it pins the whole venv, and covers every range of setup.py."""

import importlib.util
from pathlib import Path
import subprocess
import sys

from packaging.requirements import Requirement
from packaging.version import Version
import pytest

ROOT = Path(__file__).resolve().parents[2]
LOCK = ROOT / 'constraints.txt'


def _check_lock():
    spec = importlib.util.spec_from_file_location('check_lock', ROOT / 'tools' / 'check_lock.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


check_lock = _check_lock()


def test_the_lock_pins_every_line_exactly():
    pins = check_lock.read_lock(LOCK)
    assert len(pins) > 100  # the ROS wheels alone pull in more than that
    assert {'numpy', 'mypy', 'rosbags', 'scipy-stubs', 'pip', 'uv'} <= pins.keys()


def test_a_range_instead_of_a_pin_is_refused(tmp_path):
    lock = tmp_path / 'constraints.txt'
    lock.write_text('numpy==2.0.0\nscipy>=1.10  # a range\n', encoding='utf-8')
    with pytest.raises(SystemExit, match=r'constraints.txt:2: not an exact pin'):
        check_lock.read_lock(lock)


def test_findings_name_each_disagreement():
    lock = {'numpy': Version('1.20'), 'scipy': Version('1.11'), 'stale': Version('1')}
    declared = [Requirement('numpy>=1.24'), Requirement('scipy>=1.10'),
                Requirement('pyarrow>=14')]
    present = {'numpy': Version('1.20'), 'scipy': Version('1.12'), 'extra': Version('3')}
    lines = check_lock.findings(lock, declared, present)
    assert lines == [
        'setup.py asks for numpy>=1.24 and the lock pins 1.20',
        'setup.py asks for pyarrow>=14 and the lock does not pin it',
        'extra 3 is installed and the lock does not pin it',
        'scipy 1.12 is installed and the lock pins 1.11',
        'the lock pins stale==1 and it is not installed',
    ]
    agreeing = {'numpy': Version('1.20'), 'scipy': Version('1.11'), 'stale': Version('1')}
    assert check_lock.findings(lock, declared[1:2], agreeing) == []


def test_moves_list_what_changed_between_two_locks():
    before = {'a': Version('1'), 'b': Version('2'), 'c': Version('3')}
    after = {'a': Version('1'), 'b': Version('2.1'), 'd': Version('4')}
    assert check_lock.moves(before, after) == ['b 2 -> 2.1', 'c removed 3', 'd added 4']


def test_this_venv_is_the_lock_and_the_lock_covers_setup_py():
    """What `make test` checks after every install, here for a venv someone changed by hand."""
    run = subprocess.run([sys.executable, str(ROOT / 'tools' / 'check_lock.py'),
                          '--lock', str(LOCK)], capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr


def test_every_extra_of_setup_py_is_declared_in_the_installed_metadata():
    """check_lock reads setup.py through the metadata: the extras must all be there."""
    declared = {Requirement(r).name for r in
                [text.split(';', 1)[0] for text in check_lock.metadata.requires(
                    check_lock.PROJECT) or []]}
    assert {'ros-jazzy-rclpy', 'pyulog', 'dask', 'cmake', 'mypy'} <= declared
