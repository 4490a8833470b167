"""The final landing timed from its slowing: the pose's drift does not move it."""

import math
from pathlib import Path

import pytest

from test_mission import synthetic_flight
from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.estimator import Estimator
from uav_power_estimator.core.mission.calibrate import flight_kinematics
from uav_power_estimator.core.mission.energy import Physics
from uav_power_estimator.core.mission.landing_clock import clock_weight, FAST_RUN_S, LandingClock
from uav_power_estimator.core.mission.return_home import ReturnEstimator
from uav_power_estimator.core.mission.settings import MissionSettings
from uav_power_estimator.core.samples import BatterySample, PoseSample, VelocitySample

ROOT = Path(__file__).resolve().parents[2]
SLOW_TIME_S = 24.0


def test_the_clock_runs_from_the_slowing_and_stops_in_a_hover():
    settings = MissionSettings(descent_speed_mps=3.0, land_speed_mps=1.0,
                               land_slow_time_s=SLOW_TIME_S)
    clock = LandingClock(settings)
    for t in range(10):
        clock.update(float(t), -3.0)
        assert math.isnan(clock.seconds_left(float(t)))  # still fast: not slowed yet
    clock.update(10.0, -1.0)
    assert clock.seconds_left(14.0) == pytest.approx(SLOW_TIME_S - 5.0)
    assert clock.seconds_left(100.0) == 0.0
    clock.update(16.0, -0.1)  # a hover stops it
    assert math.isnan(clock.seconds_left(16.0))
    clock.update(17.0, -1.0)  # a slow descent without a fast one before it: no moment
    assert math.isnan(clock.seconds_left(17.0))
    for t in (18.0, 19.0, 20.0):  # a burst shorter than FAST_RUN_S is no slowing
        clock.update(t, -3.0)
    clock.update(21.0, -1.0)
    assert FAST_RUN_S > 2.0
    assert math.isnan(clock.seconds_left(21.0))


@pytest.mark.parametrize('settings', [
    MissionSettings(descent_speed_mps=3.0, land_speed_mps=1.0),  # no time: off
    MissionSettings(descent_speed_mps=1.2, land_speed_mps=1.0, land_slow_time_s=24.0),
])
def test_without_a_time_or_a_slow_phase_there_is_no_clock(settings):
    clock = LandingClock(settings)
    for t in range(10):
        clock.update(float(t), -3.0)
    clock.update(11.0, -1.0)
    assert math.isnan(clock.seconds_left(12.0))


def test_the_fit_times_the_slow_phase_to_touchdown():
    # 20 m at 1 m/s after a descent at 2.5 m/s; the span ends 0.5 m above the ground.
    stats = flight_kinematics(synthetic_flight(drift=0.0), commanded_speed_mps=8.0)
    assert stats.slow_time_s == pytest.approx(19.5, abs=0.3)
    assert math.isnan(flight_kinematics(synthetic_flight(descent=1.0)).slow_time_s)
    # A fast burst low in a slow descent is no slowing: the fast run before it is timed.
    burst = synthetic_flight(drift=0.0)
    low = (burst.height_m < 10.0) & (burst.height_m > 8.0) & (burst.vertical_speed_mps < 0)
    burst.vertical_speed_mps[low] = -2.5
    assert flight_kinematics(burst).slow_time_s == pytest.approx(19.5, abs=0.3)


def _landing_returns(drift_m: float, *overrides: str):
    """Land over home: fast from 60 m, slowed at 24 m; return the return J per second."""
    config = load_config(ROOT / 'config' / 'dji_matrice100.yaml',
                         ['learning.enabled=false', *overrides])
    estimator = Estimator(config)
    settings = config.mission
    t, z, out = 100.0, 60.0, {}
    while z > 0.5:
        speed = settings.descent_speed_mps if z > 24.0 else settings.land_speed_mps
        estimator.add_velocity(VelocitySample(t, 0.0, 0.0, -speed))
        estimator.add_pose(PoseSample(t, 0.5, 0.0, z + drift_m))
        update = estimator.add_battery(BatterySample(t + 0.01, 22.0, -21.0, percentage=0.8))
        out[round(t - 100.0, 1)] = update.return_energy_j
        t, z = t + 0.1, z - 0.1 * speed
    slowed = round((60.0 - 24.0) / settings.descent_speed_mps, 1)
    return out, slowed, config


def test_a_drifting_pose_does_not_move_the_timed_landing():
    timed = (f'mission.land_slow_time_s={SLOW_TIME_S}', 'mission.land_clock_weight=1')
    true, slowed, config = _landing_returns(0.0, *timed)
    high, _, _ = _landing_returns(5.0, *timed)
    at = round(slowed + 5.0, 1)
    # Five seconds into the slow phase, the landing left is the clock's, whatever the pose.
    assert high[at] == pytest.approx(true[at], rel=1e-9)
    home = ReturnEstimator(config, Physics.of(config))
    expected = home.slow_landing(SLOW_TIME_S - 5.0) * (1.0 + config.mission.return_error_mean)
    assert true[at] == pytest.approx(expected, rel=0.02)
    # Without the clock, the pose's 5 m make it dearer: by 5 m of the landing (some of
    # them above the slow height, at the descent speed).
    untimed_true, _, _ = _landing_returns(0.0, 'mission.land_slow_time_s=0')
    untimed_high, _, _ = _landing_returns(5.0, 'mission.land_slow_time_s=0')
    # Blended, the clock takes its share and the height the rest.
    blend, _, _ = _landing_returns(5.0, timed[0], 'mission.land_clock_weight=0.25')
    assert blend[at] == pytest.approx(0.25 * high[at] + 0.75 * untimed_high[at], rel=1e-9)
    z = 24.0 - 5.0 * config.mission.land_speed_mps
    assert untimed_high[at] - untimed_true[at] == pytest.approx(
        (home.landing_energy(z + 5.0) - home.landing_energy(z))
        * (1.0 + config.mission.return_error_mean), rel=0.05)
    # Before the slowing, the clock changes nothing.
    early = round(slowed - 2.0, 1)
    assert true[early] == pytest.approx(untimed_true[early], rel=1e-9)


def test_the_clock_weight_is_the_blend_of_least_square_error():
    # Landing at 1 m/s from the slowing to 0.5 m: the height foretells a flight's time
    # within 0.5 s, the clock's 20 s within 2 s, their errors apart: 1.5 / (1.5 + 16).
    own = [18.0, 20.0, 22.0, 20.0, 18.0, 22.0]
    noise = [0.5, 0.5, 0.5, -0.5, -0.5, -0.5]
    weight, count = clock_weight(own, [o + n + 0.5 for o, n in zip(own, noise)],
                                 slow_time_s=20.0, land_speed_mps=1.0)
    assert count == 6 and weight == pytest.approx(1.5 / 17.5)
    # Errors apart and equal in size: half and half. A biased height: the clock alone.
    half, _ = clock_weight([20.0, 20.0, 20.0], [21.5, 21.5, 19.5],
                           slow_time_s=21.0, land_speed_mps=1.0)
    assert half == pytest.approx(0.5)
    assert clock_weight([20.0] * 3, [30.5] * 3, slow_time_s=20.0,
                        land_speed_mps=1.0)[0] == 1.0
    assert clock_weight([20.0] * 2, [20.5] * 2, slow_time_s=20.0,
                        land_speed_mps=1.0) == (1.0, 2)  # too few flights
