"""ament_flake8 on the package, its tests and benchmarks (99 columns, single quotes)."""

from pathlib import Path

from ament_flake8.main import main_with_errors
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    names = ('uav_power_estimator', 'test', 'benchmarks', 'evaluation', 'tools', 'setup.py')
    paths = [str(ROOT / name) for name in names if (ROOT / name).exists()]
    rc, errors = main_with_errors(argv=paths)
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
