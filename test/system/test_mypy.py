"""Type checks: mypy --strict on the pure core (the rosbags discipline), mypy on the rest."""

import pytest

pytestmark = [pytest.mark.linter, pytest.mark.slow]


def _mypy(repo_root, tmp_path, *arguments):
    api = pytest.importorskip('mypy.api', reason='mypy is part of the dev extra')
    return api.run(['--config-file', str(repo_root / 'setup.cfg'),
                    '--cache-dir', str(tmp_path / 'cache'), *arguments])


def test_mypy_strict_on_the_core(repo_root, tmp_path):
    out, err, code = _mypy(repo_root, tmp_path, '--strict',
                           str(repo_root / 'uav_power_estimator' / 'core'))
    assert code == 0, out + err


def test_mypy_on_the_whole_package(repo_root, tmp_path):
    out, err, code = _mypy(repo_root, tmp_path, str(repo_root / 'uav_power_estimator'))
    assert code == 0, out + err
