"""The real flight logs of ../shared/data/logs, which the project may not all ship."""

from pathlib import Path

import pytest

SHARED_LOGS = Path(__file__).resolve().parents[3] / 'shared' / 'data' / 'logs'


def shared_log(name: str) -> Path:
    """Return a real log of ../shared/data/logs, or skip: the GPL ones are not shipped."""
    path = SHARED_LOGS / name
    if not path.is_file():
        pytest.skip(f'{path} is absent (real logs that may not be shipped live there)')
    return path
