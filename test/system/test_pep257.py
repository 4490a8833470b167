"""ament_pep257 docstring conventions on the package."""

from pathlib import Path

from ament_pep257.main import main
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=[str(ROOT / 'uav_power_estimator'), str(ROOT / 'test'),
                    str(ROOT / 'benchmarks'), str(ROOT / 'evaluation'),
                    str(ROOT / 'tools')])
    assert rc == 0, 'Found code style errors / warnings'
