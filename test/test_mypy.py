"""Type checks: mypy --strict on the pure core (the rosbags discipline)."""

import pytest

pytestmark = [pytest.mark.linter, pytest.mark.slow]


def test_mypy_strict_on_the_core(repo_root, tmp_path):
    api = pytest.importorskip('mypy.api', reason='mypy is part of the dev extra')
    out, err, code = api.run(['--strict', '--cache-dir', str(tmp_path / 'cache'),
                              str(repo_root / 'uav_power_estimator' / 'core')])
    assert code == 0, out + err
