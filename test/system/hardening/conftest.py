"""
The fixtures of the hostile-input tests: the paper's parameter file and a short flight.

``table1`` here is the file's path (the suite's own ``table1`` is the loaded config).
"""

import pytest

from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.sources.bags.synthetic import Segment, write_flight


@pytest.fixture(scope='module')
def table1(repo_root):
    return repo_root / 'config' / 'paper_table1.yaml'


@pytest.fixture(scope='module')
def bag(tmp_path_factory, table1):
    path = tmp_path_factory.mktemp('bags') / 'flight'
    write_flight(path, build_power_model(load_config(table1)),
                 [Segment(1.0, ground=True), Segment(4.0, vertical_mps=1.0),
                  Segment(4.0, horizontal_mps=5.0)], storage='mcap', noise_w=1.0)
    return path
