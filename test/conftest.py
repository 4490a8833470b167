"""
Test set-up: DDS never leaves this machine, and shared fixtures.

The environment is set here, before any test module can import rclpy: Fast DDS uses
shared memory only (no UDP socket at all), discovery is limited to localhost, and the
suite runs in a ROS domain of its own.
"""

import os
from pathlib import Path

os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(60 + os.getpid() % 40))

import pytest  # noqa: E402

from uav_power_estimator.core.config import load_config, ModelConfig  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CONFIG_DIR = REPO / 'config'


@pytest.fixture(scope='session')
def repo_root() -> Path:
    """Return the repository root."""
    return REPO


@pytest.fixture(scope='session')
def table1() -> ModelConfig:
    """Return the paper's Table 1 configuration (config/paper_table1.yaml)."""
    return load_config(CONFIG_DIR / 'paper_table1.yaml')


@pytest.fixture(scope='session')
def uav_power_cmd() -> list:
    """
    Return the command that starts ``uav-power``: the installed console script.

    The console script beside the running interpreter (``.venv/bin/uav-power``) is what a
    user runs; without it the test fails rather than falling back to the module.
    """
    import sys
    script = Path(sys.executable).parent / 'uav-power'
    assert script.exists(), f'console script missing: {script} (run pip install -e .)'
    return [str(script)]
