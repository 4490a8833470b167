"""A 1 Hz px4 battery is not stale for a lost message or two (px4.battery_stale_timeout_s)."""

import pytest

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.estimator import BatterySample, Estimator, VelocitySample


@pytest.mark.parametrize('profile, silent_s, stale', [
    ('standard', 3.0, True), ('px4', 3.0, False), ('px4', 4.0, True)])
def test_a_1_hz_px4_battery_with_lost_messages_is_not_stale(repo_root, profile,
                                                            silent_s, stale):
    config = load_config(repo_root / 'config' / 'paper_table1.yaml', [
        f'input_profile={profile}', 'battery.energy_wh=100.0'])
    estimator = Estimator(config)
    for t in (0.0, 1.0):  # PX4's battery_status at 1 Hz (dds_topics.yaml rate_limit)
        estimator.add_velocity(VelocitySample(t, 1.0, 0.0, 0.0))
        estimator.add_battery(BatterySample(t, 22.0, -10.0, percentage=0.8))
    # The velocity keeps coming; the next two battery messages are lost.
    estimator.add_velocity(VelocitySample(1.0 + silent_s, 1.0, 0.0, 0.0))
    status = estimator.status(1.0 + silent_s)
    assert (status.level == 'STALE') == stale, status.message
    if stale:
        assert 'battery stale' in status.message
