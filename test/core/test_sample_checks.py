"""The battery check's hot path passes exactly the samples that its checks in order pass."""

import itertools
import math

import numpy as np

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.sample_checks import battery_problem, battery_reason
from uav_power_estimator.core.samples import BatterySample

NAN, INF = math.nan, math.inf


def test_the_hot_path_gives_the_reason_of_the_checks_in_order(repo_root):
    settings = load_config(repo_root / 'config' / 'dji_matrice100.yaml').estimator
    values = (NAN, INF, -INF, -1.0, 0.0, -0.5, 0.5, 1.0, 1.5, 25.0, 1e9)
    rng = np.random.default_rng(0)
    reasons = set()
    for last in (NAN, 10.0, 20.0):
        for stamp, voltage in itertools.product((NAN, INF, 0.0, -1.0, 10.0, 20.0),
                                                (NAN, INF, 0.0, -1.0, 24.0, 1e6)):
            for _ in range(40):
                current, charge, capacity, design, percentage = rng.choice(values, 5)
                sample = BatterySample(stamp, voltage, current, charge, capacity, design,
                                       percentage)
                reason = battery_reason(sample, settings, last)
                assert battery_problem(sample, settings, last) == reason, sample
                reasons.add(reason)
    assert '' in reasons and len(reasons) >= 8, reasons
