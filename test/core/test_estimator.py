"""The estimator shared by the node and the replay (pure core, no ROS)."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.core.estimator import (
    BatterySample, Estimator, VelocitySample, WindSample)
from uav_power_estimator.core.gong import total_power

NAN = float('nan')


@pytest.fixture()
def make(repo_root):
    def build(*overrides):
        return Estimator(load_config(repo_root / 'config' / 'paper_table1.yaml',
                                     ['model.vertical_variant=continuous', *overrides]))
    return build


def _predicted(estimator, h, v):
    return float(total_power(estimator.config.airframe, h, v, variant='continuous'))


def test_prediction_equals_core_model_enu_and_ned(make):
    enu = make()
    update = enu.add_velocity(VelocitySample(10.0, 3.0, 4.0, 1.0))
    assert update.horizontal_speed_mps == pytest.approx(5.0)
    assert update.vertical_speed_mps == 1.0
    assert update.predicted_power_w == pytest.approx(_predicted(enu, 5.0, 1.0), rel=1e-12)
    ned = make('velocity_frame=ned')
    update = ned.add_velocity(VelocitySample(10.0, 4.0, 3.0, 1.0))
    assert update.vertical_speed_mps == -1.0
    assert update.predicted_power_w == pytest.approx(_predicted(ned, 5.0, -1.0), rel=1e-12)


def test_descent_beyond_domain_is_flagged_and_clamped(make):
    est = make('airframe.rotors=12')
    update = est.add_velocity(VelocitySample(1.0, 0.0, 0.0, -3.5))
    assert not update.inside_model_domain
    assert math.isfinite(update.predicted_power_w)
    assert est.status(1.0).values['velocity_outside_model_domain'] == '1'


@pytest.mark.parametrize('sample, reason', [
    (VelocitySample(1.0, NAN, 0.0, 0.0), 'non_finite'),
    (VelocitySample(1.0, math.inf, 0.0, 0.0), 'non_finite'),
    (VelocitySample(0.0, 1.0, 0.0, 0.0), 'zero_stamp'),
    (VelocitySample(1.0, 100.0, 0.0, 0.0), 'absurd_speed'),
])
def test_bad_velocity_is_rejected_and_counted(make, sample, reason):
    est = make()
    assert est.add_velocity(sample) is None
    assert est.rejected_counts() == {f'velocity.{reason}': 1}
    assert est.add_velocity(VelocitySample(2.0, 1.0, 0.0, 0.0)) is not None


def test_out_of_order_and_duplicate_stamps(make):
    est = make()
    assert est.add_velocity(VelocitySample(2.0, 1.0, 0.0, 0.0))
    assert est.add_velocity(VelocitySample(2.0, 1.0, 0.0, 0.0)) is None
    assert est.add_velocity(VelocitySample(1.5, 1.0, 0.0, 0.0)) is None
    assert est.add_battery(BatterySample(3.0, 22.0, -10.0))
    assert est.add_battery(BatterySample(2.9, 22.0, -10.0)) is None
    assert est.rejected_counts() == {'velocity.duplicate_stamp': 1,
                                     'velocity.out_of_order': 1, 'battery.out_of_order': 1}


@pytest.mark.parametrize('sample, reason', [
    (BatterySample(1.0, -22.0, -10.0), 'non_positive_voltage'),
    (BatterySample(1.0, NAN, -10.0), 'non_finite'),
    (BatterySample(1.0, 22.0, math.inf), 'non_finite'),
    (BatterySample(1.0, 22.0, -10.0, percentage=math.inf), 'non_finite'),
    (BatterySample(1.0, 22.0, -10.0, design_capacity_ah=-math.inf), 'non_finite'),
    (BatterySample(1.0, 22.0, NAN, capacity_ah=math.inf), 'non_finite'),
    (BatterySample(0.0, 22.0, -10.0), 'zero_stamp'),
    (BatterySample(1.0, 22.0, -5000.0), 'absurd_current'),
    (BatterySample(1.0, 22.0, -10.0, percentage=55.0), 'percentage_out_of_range'),
    (BatterySample(1.0, 22.0, -10.0, charge_ah=-1.0), 'negative_charge'),
])
def test_bad_battery_is_rejected_and_counted(make, sample, reason):
    est = make()
    assert est.add_battery(sample) is None
    assert est.rejected_counts() == {f'battery.{reason}': 1}


@pytest.mark.parametrize('mode, current, expected', [
    ('ros', -10.0, 220.0), ('ros', 10.0, -220.0), ('positive_discharge', 10.0, 220.0),
    ('auto', -10.0, 220.0), ('auto', 10.0, 220.0)])
def test_current_sign(make, mode, current, expected):
    est = make(f'current_sign={mode}')
    update = est.add_battery(BatterySample(1.0, 22.0, current))
    assert update.measured_power_w == pytest.approx(expected)
    assert len(est.warnings) == (1 if (mode, current) == ('auto', 10.0) else 0)


def test_auto_sign_warns_once(make):
    est = make()
    for i in range(5):
        est.add_battery(BatterySample(1.0 + i, 22.0, 10.0))
    assert len(est.warnings) == 1


def test_mavros_unknown_values_are_unmeasured(make):
    est = make('battery.energy_wh=100')
    est.add_velocity(VelocitySample(1.0, 0.0, 0.0, 0.0))
    update = est.add_battery(BatterySample(1.0, 22.0, 0.01, percentage=-0.01))
    assert math.isnan(update.measured_power_w)
    assert est.status(1.0).values['energy_source'] == 'counted'
    assert est.status(1.0).values['ratio_measured_over_predicted'] == 'nan'


def _hover(est, stamp):
    return est.add_velocity(VelocitySample(stamp, 0.0, 0.0, 0.0))


def test_time_remaining_from_charge(make):
    est = make('battery.reserve_fraction=0.2')
    _hover(est, 1.0)
    hover = est.model.hover_power_w
    update = est.add_battery(BatterySample(1.1, 20.0, -hover / 20.0, charge_ah=2.0,
                                           capacity_ah=5.0))
    # The measured power equals the prediction: ratio 1.
    energy = 2.0 * 20.0 * 3600.0
    full = 5.0 * 20.0 * 3600.0
    assert update.time_remaining_s == pytest.approx((energy - 0.2 * full) / hover)
    assert update.range_remaining_m == pytest.approx(0.0)
    values = est.status(1.1).values
    assert values['energy_source'] == 'charge'
    assert float(values['state_of_energy']) == pytest.approx(0.4)


def test_time_remaining_from_percentage_and_capacity(make):
    est = make('battery.reserve_fraction=0.1', 'battery.nominal_voltage_v=22.2')
    est.add_velocity(VelocitySample(1.0, 6.0, 8.0, 0.0))
    predicted = _predicted(est, 10.0, 0.0)
    update = est.add_battery(BatterySample(1.1, 24.0, -predicted / 24.0, percentage=0.5,
                                           design_capacity_ah=4.5))
    usable = (0.5 - 0.1) * 4.5 * 22.2 * 3600.0
    assert update.time_remaining_s == pytest.approx(usable / predicted)
    assert update.range_remaining_m == pytest.approx(10.0 * usable / predicted)


def test_time_remaining_from_percentage_and_configured_energy(make):
    est = make('battery.energy_wh=99.9', 'battery.reserve_fraction=0.2',
               'learning.enabled=false')
    _hover(est, 1.0)
    hover = est.model.hover_power_w
    update = est.add_battery(BatterySample(1.1, 22.0, -2.0 * hover / 22.0, percentage=0.8))
    # Measured is twice the prediction: the first ratio is taken as is (clamped to 2).
    assert update.time_remaining_s == pytest.approx(0.6 * 99.9 * 3600.0 / (2.0 * hover))


def test_ratio_learns_in_the_air_only(make):
    # On the ground the motors idle far below the model: those samples leave the ratio
    # alone, and the first sample in the air sets it.
    est = make('battery.energy_wh=100', 'learning.enabled=false')
    hover = est.model.hover_power_w
    for i in range(20):
        _hover(est, 1.0 + 0.1 * i)
        est.add_battery(BatterySample(1.05 + 0.1 * i, 22.0, -5.0 / 22.0))
    assert est.power_estimate_w() == pytest.approx(hover)
    _hover(est, 3.0)
    est.add_battery(BatterySample(3.05, 22.0, -1.3 * hover / 22.0))
    assert est.power_estimate_w() == pytest.approx(1.3 * hover)


def test_ratio_starts_as_the_mean_of_the_first_ratios(make):
    # Until a time constant of flight has passed, the ratio is the plain mean so far.
    est = make('battery.energy_wh=100', 'estimator.ratio_time_constant_s=60.0',
               'learning.enabled=false')
    hover = est.model.hover_power_w
    for i, factor in enumerate((1.4, 1.0, 1.1, 1.3)):
        _hover(est, 1.0 + i)
        est.add_battery(BatterySample(1.05 + i, 22.0, -factor * hover / 22.0))
    assert est.power_estimate_w() == pytest.approx(1.2 * hover)


def test_endurance_uses_the_steady_power(make):
    # An acceleration raises the prediction (kinetic energy) but not what holding the
    # velocity costs: the time remaining follows the steady power.
    est = make('battery.energy_wh=100', 'battery.reserve_fraction=0.0',
               'model.kinetic_energy_gain=1.0', 'model.acceleration_window_s=1.0',
               'estimator.endurance_speed_time_constant_s=0')  # the latest speed alone
    first = est.add_velocity(VelocitySample(1.0, 0.0, 0.0, 0.0)).predicted_power_w
    update = est.add_velocity(VelocitySample(1.5, 2.0, 0.0, 0.0))
    steady = _predicted(est, 2.0, 0.0)
    assert update.steady_power_w == pytest.approx(steady, rel=1e-12)
    assert update.predicted_power_w > steady + 10.0
    battery = est.add_battery(BatterySample(1.55, 22.0, -update.predicted_power_w / 22.0,
                                            percentage=1.0))
    # Nor does an accelerating sample teach the ratio (it stays 1).
    assert first < update.predicted_power_w
    assert battery.time_remaining_s == pytest.approx(100.0 * 3600.0 / steady)
    assert est.power_estimate_w() == pytest.approx(steady)


def test_endurance_averages_the_level_power_over_the_speeds_flown_lately(make):
    # 60 s at 4 m/s, then 30 s at 12 m/s, at 10 Hz: with a 30 s time constant the 4 m/s
    # share is exp(-30 / 30) of the whole, the 12 m/s share the rest.
    est = make('battery.energy_wh=100', 'learning.enabled=false',
               'estimator.endurance_speed_time_constant_s=30')
    t = 1.0
    for speed, seconds in ((4.0, 60.0), (12.0, 30.0)):
        for _ in range(int(seconds * 10)):
            t += 0.1
            est.add_velocity(VelocitySample(t, speed, 0.0, 0.0))
    slow, fast = _predicted(est, 4.0, 0.0), _predicted(est, 12.0, 0.0)
    share = math.exp(-30.0 / 30.0)
    assert est.power_estimate_w() == pytest.approx(share * slow + (1 - share) * fast,
                                                   rel=2e-3)
    assert slow != pytest.approx(fast, rel=0.03)  # the two speeds cost differently
    # With 0, the latest speed alone.
    latest = make('battery.energy_wh=100', 'learning.enabled=false',
                  'estimator.endurance_speed_time_constant_s=0')
    latest.add_velocity(VelocitySample(1.0, 4.0, 0.0, 0.0))
    latest.add_velocity(VelocitySample(1.1, 12.0, 0.0, 0.0))
    assert latest.power_estimate_w() == pytest.approx(fast, rel=1e-9)


def test_the_speed_mix_keeps_its_shares():
    from uav_power_estimator.core.speed_mix import SpeedMix
    mix = SpeedMix(10.0, top_mps=5.0)
    assert math.isnan(mix.mean_power(lambda v: v))
    mix.add(0.0, 2.0)
    assert mix.mean_power(lambda v: v) == pytest.approx(2.0)
    mix.add(10.0, 30.0)  # beyond the top: the last bin (5 m/s)
    keep = math.exp(-1.0)
    assert mix.mean_power(lambda v: v) == pytest.approx(keep * 2.0 + (1 - keep) * 5.0)
    mix.add(5.0, 1.0)  # a stamp out of order ages nothing
    assert mix.mean_power(lambda v: 1.0 + 0.0 * v) == pytest.approx(1.0)


def test_the_speed_mix_equals_decaying_every_share_at_every_sample():
    # The mix keeps its bins grown rather than decaying them all: over a long run of
    # irregular stamps (several rescales, and a gap that empties it), its shares are those
    # of the direct rule, each share times exp(-dt / tau) and the newest speed the rest.
    from uav_power_estimator.core.speed_mix import BIN_MPS, SpeedMix
    rng = np.random.default_rng(7)
    mix = SpeedMix(2.0, top_mps=12.0)
    direct = np.zeros(mix.speeds_mps.size)
    columns = np.vstack((mix.speeds_mps, mix.speeds_mps ** 2, np.ones_like(mix.speeds_mps)))
    mix.set_columns('test', columns)
    stamp = previous = 100.0
    for step in range(6000):
        stamp += 5000.0 if step == 3000 else float(rng.uniform(0.0, 0.6))
        speed = float(rng.uniform(0.0, 15.0))
        index = min(int(speed / BIN_MPS + 0.5), direct.size - 1)
        if step == 0 or step == 3000:
            direct[:] = 0.0
            direct[index] = 1.0
        else:
            keep = math.exp(-(stamp - previous) / 2.0)
            direct *= keep
            direct[index] += 1.0 - keep
        previous = stamp
        mix.add(stamp, speed)
        if step % 500 == 0 or step == 3000:
            shares = direct / direct.sum()
            np.testing.assert_allclose(mix.weights(), shares, rtol=1e-9, atol=1e-12)
            # The running means of the columns are those of the shares.
            np.testing.assert_allclose(mix.means(), columns @ shares, rtol=1e-9)
    assert stamp - 100.0 > 300.0 * 2.0 * 2  # the run rescaled more than once


@pytest.mark.parametrize('vertical_mps, learns', [(0.4, True), (-0.4, True), (1.0, False),
                                                  (-2.0, False)])
def test_ratio_learns_in_level_flight_only(make, vertical_mps, learns):
    est = make('battery.energy_wh=100', 'estimator.ratio_max_vertical_speed_mps=0.5',
               'learning.enabled=false')
    update = est.add_velocity(VelocitySample(1.0, 3.0, 0.0, vertical_mps))
    est.add_battery(BatterySample(1.05, 22.0, -1.25 * update.predicted_power_w / 22.0))
    expected = 1.25 if learns else 1.0
    level = _predicted(est, 3.0, 0.0)
    assert est.power_estimate_w() == pytest.approx(expected * level)


def test_time_remaining_holds_the_horizontal_speed_level(make):
    # A climb ends with the altitude: the time remaining is that of level flight at the
    # same horizontal speed, while the prediction is the climb's.
    est = make('battery.energy_wh=100', 'battery.reserve_fraction=0.0')
    update = est.add_velocity(VelocitySample(1.0, 4.0, 3.0, 2.0))
    assert update.predicted_power_w > _predicted(est, 5.0, 0.0) + 20.0
    battery = est.add_battery(BatterySample(1.05, 22.0, -update.predicted_power_w / 22.0,
                                            percentage=0.5))
    time_s = 0.5 * 100.0 * 3600.0 / _predicted(est, 5.0, 0.0)
    assert battery.time_remaining_s == pytest.approx(time_s)
    assert battery.range_remaining_m == pytest.approx(5.0 * time_s)


def test_counting_from_full_battery(make):
    est = make('battery.energy_wh=50', 'battery.reserve_fraction=0.0')
    for i in range(11):
        _hover(est, 1.0 + i)
        est.add_battery(BatterySample(1.05 + i, 25.0, -8.0))
    consumed = 200.0 * 10.0
    values = est.status(11.05).values
    assert values['energy_source'] == 'counted'
    assert float(values['energy_consumed_wh']) == pytest.approx(consumed / 3600.0, abs=1e-3)
    assert float(values['energy_remaining_wh']) == pytest.approx(50.0 - consumed / 3600.0,
                                                                 abs=1e-2)


def test_no_energy_information_gives_nan_with_reason(make):
    est = make()
    _hover(est, 1.0)
    update = est.add_battery(BatterySample(1.1, 22.0, -10.0))
    assert math.isnan(update.time_remaining_s) and math.isnan(update.range_remaining_m)
    assert 'no energy information' in update.reason
    assert est.status(1.1).level == 'ERROR'


def test_reserve_reached_gives_zero_never_negative(make):
    est = make('battery.reserve_fraction=0.5')
    _hover(est, 1.0)
    update = est.add_battery(BatterySample(1.1, 22.0, -10.0, charge_ah=1.0, capacity_ah=5.0))
    assert update.time_remaining_s == 0.0


def test_ratio_responds_within_seconds(make):
    """A regime change shows in the power estimate within a few time constants."""
    est = make('battery.energy_wh=100', 'estimator.ratio_time_constant_s=2.0',
               'learning.enabled=false')
    hover = est.model.hover_power_w
    t = 1.0
    for _ in range(50):  # 5 s with measured = 1.2 x predicted
        _hover(est, t)
        est.add_battery(BatterySample(t + 0.05, 22.0, -1.2 * hover / 22.0))
        t += 0.1
    assert est.power_estimate_w() == pytest.approx(1.2 * hover, rel=1e-3)
    for _ in range(60):  # the correction changes to 1.5: 6 s later it has followed
        _hover(est, t)
        est.add_battery(BatterySample(t + 0.05, 22.0, -1.5 * hover / 22.0))
        t += 0.1
    assert est.power_estimate_w() == pytest.approx(1.5 * hover, rel=0.02)


def test_stale_inputs(make):
    est = make('battery.energy_wh=100', 'estimator.stale_timeout_s=1.0')
    assert est.status(0.0).level == 'STALE'
    _hover(est, 1.0)
    est.add_battery(BatterySample(1.1, 22.0, -9.3, percentage=0.9))
    assert est.status(1.5).level == 'OK'
    status = est.status(3.0)
    assert status.level == 'STALE' and 'velocity stale' in status.message
    update = est.add_battery(BatterySample(3.0, 22.0, -9.3, percentage=0.9))
    assert math.isnan(update.time_remaining_s) and update.reason == 'velocity stale'


def test_status_warns_on_residual_and_low_time(make):
    est = make('battery.energy_wh=100', 'diagnostics.residual_warn_fraction=0.2')
    _hover(est, 1.0)
    hover = est.model.hover_power_w
    est.add_battery(BatterySample(1.1, 22.0, -1.5 * hover / 22.0, percentage=0.9))
    status = est.status(1.1)
    assert status.level == 'WARN' and 'differs from predicted' in status.message
    est = make('battery.energy_wh=100', 'diagnostics.time_remaining_warn_s=600')
    _hover(est, 1.0)
    est.add_battery(BatterySample(1.1, 22.0, -hover / 22.0, percentage=0.25))
    status = est.status(1.1)
    assert status.level == 'WARN' and 'flight time left' in status.message


def test_status_error_after_invalid_message(make):
    est = make('battery.energy_wh=100')
    _hover(est, 1.0)
    est.add_battery(BatterySample(1.1, 22.0, -10.0, percentage=0.9))
    est.add_velocity(VelocitySample(1.2, NAN, 0.0, 0.0))
    status = est.status(1.2)
    assert status.level == 'ERROR' and 'velocity' in status.message
    assert status.values['rejected.velocity'] == '1'
    assert status.values['rejected.velocity.non_finite'] == '1'


def test_wind_makes_velocity_air_relative(make):
    est = make('use_wind=true')
    assert est.add_wind(WindSample(1.0, 2.0, 0.0, 0.0))
    update = est.add_velocity(VelocitySample(1.0, 5.0, 0.0, 0.0))
    assert update.horizontal_speed_mps == 5.0
    assert update.predicted_power_w == pytest.approx(_predicted(est, 3.0, 0.0), rel=1e-12)
    off = make()
    off.add_wind(WindSample(1.0, 2.0, 0.0, 0.0))
    update = off.add_velocity(VelocitySample(1.0, 5.0, 0.0, 0.0))
    assert update.predicted_power_w == pytest.approx(_predicted(off, 5.0, 0.0), rel=1e-12)
    assert not est.add_wind(WindSample(0.5, 1.0, 0.0, 0.0))


def test_reconfigure_changes_prediction_keeps_counts(make, repo_root):
    est = make()
    before = est.add_velocity(VelocitySample(1.0, 5.0, 0.0, 0.0)).predicted_power_w
    est.reconfigure(load_config(repo_root / 'config' / 'paper_table1.yaml',
                                ['model.vertical_variant=continuous',
                                 'airframe.payload_kg=1.0']))
    after = est.add_velocity(VelocitySample(2.0, 5.0, 0.0, 0.0)).predicted_power_w
    assert after > before
    assert after == pytest.approx(_predicted(est, 5.0, 0.0), rel=1e-12)
    assert est.accepted_counts()['velocity'] == 2


def test_flood_of_bad_messages_then_correct(make):
    est = make('battery.energy_wh=100')
    for i in range(10_000):
        est.add_velocity(VelocitySample(1.0, NAN, i, 0.0))
        est.add_battery(BatterySample(1.0, -1.0, -10.0))
    update = est.add_velocity(VelocitySample(2.0, 3.0, 4.0, 0.0))
    assert update.predicted_power_w == pytest.approx(_predicted(est, 5.0, 0.0), rel=1e-12)
    assert est.rejected_counts() == {'velocity.non_finite': 10_000,
                                     'battery.non_positive_voltage': 10_000}


def test_default_zero_charge_is_not_an_empty_pack(make):
    """A driver that leaves BatteryState's default 0 charge and capacity."""
    est = make('battery.energy_wh=100', 'battery.reserve_fraction=0.0')
    _hover(est, 1.0)
    hover = est.model.hover_power_w
    update = est.add_battery(BatterySample(1.1, 22.0, -hover / 22.0, charge_ah=0.0,
                                           capacity_ah=0.0, design_capacity_ah=0.0,
                                           percentage=0.5))
    assert update.time_remaining_s == pytest.approx(0.5 * 100 * 3600 / hover)
    empty = est.add_battery(BatterySample(1.2, 22.0, -hover / 22.0, charge_ah=0.0,
                                          capacity_ah=4.5, percentage=0.5))
    assert empty.time_remaining_s == 0.0


def test_kinetic_energy_term_adds_m_a_dot_v(make):
    est = make('model.kinetic_energy_gain=1.0', 'model.acceleration_window_s=1.0')
    mass = est.config.airframe.mass_kg + est.config.airframe.payload_kg
    first = est.add_velocity(VelocitySample(10.0, 2.0, 0.0, 0.0))
    assert first.predicted_power_w == pytest.approx(_predicted(est, 2.0, 0.0), rel=1e-12)
    # 0.5 s later at 3 m/s east and 1 m/s up: a = (2, 0, 2) m/s^2.
    second = est.add_velocity(VelocitySample(10.5, 3.0, 0.0, 1.0))
    expected = _predicted(est, 3.0, 1.0) + mass * (2.0 * 3.0 + 2.0 * 1.0)
    assert second.predicted_power_w == pytest.approx(expected, rel=1e-12)
    # Decelerating gives power back: a.v < 0 lowers the prediction below the steady one.
    # Over the last second (from t = 10): a = (-1, 0, 0) at v = (1, 0, 0).
    third = est.add_velocity(VelocitySample(11.0, 1.0, 0.0, 0.0))
    assert third.predicted_power_w == pytest.approx(_predicted(est, 1.0, 0.0) - mass,
                                                    rel=1e-12)


def test_acceleration_window_forgets_old_samples(make):
    est = make('model.kinetic_energy_gain=1.0', 'model.acceleration_window_s=1.0')
    mass = est.config.airframe.mass_kg + est.config.airframe.payload_kg
    for t in range(5):
        est.add_velocity(VelocitySample(10.0 + t, 2.0 + t, 0.0, 0.0))
    # Steady 1 m/s^2 over the last second, whatever came before it.
    update = est.add_velocity(VelocitySample(15.0, 7.0, 0.0, 0.0))
    assert update.predicted_power_w == pytest.approx(_predicted(est, 7.0, 0.0) + mass * 7.0,
                                                     rel=1e-12)


def test_power_lead_extrapolates_the_prediction(make):
    est = make('model.power_lead_s=0.5', 'model.acceleration_window_s=1.0')
    steady = make()
    for t in (10.0, 10.2, 10.4):
        lead = est.add_velocity(VelocitySample(t, 3.0, 4.0, 0.5))
        plain = steady.add_velocity(VelocitySample(t, 3.0, 4.0, 0.5))
        assert lead.predicted_power_w == pytest.approx(plain.predicted_power_w, rel=1e-12)
    # The slope over the window (back to t = 10.0, 0.9 s), times the lead, is added.
    update = est.add_velocity(VelocitySample(10.9, 5.0, 4.0, 1.0))
    now, then = _predicted(est, math.hypot(5.0, 4.0), 1.0), _predicted(est, 5.0, 0.5)
    assert update.predicted_power_w == pytest.approx(now + 0.5 * (now - then) / 0.9,
                                                     rel=1e-12)
    # The outputs keep the measured speeds.
    assert update.horizontal_speed_mps == pytest.approx(math.hypot(5.0, 4.0))
    assert update.vertical_speed_mps == 1.0


def test_reconfigure_restarts_the_dynamic_terms(repo_root):
    """A new payload at run time changes the prediction, with no spurious power lead."""
    path = repo_root / 'config' / 'dji_matrice100.yaml'
    est = Estimator(load_config(path))
    assert est.config.values['model.power_lead_s'] > 0.0
    for i in range(30):
        steady = est.add_velocity(VelocitySample(10.0 + 0.1 * i, 5.0, 0.0, 0.0))
    loaded = load_config(path, ['airframe.payload_kg=0.5'])
    est.reconfigure(loaded)
    after = est.add_velocity(VelocitySample(13.1, 5.0, 0.0, 0.0))
    expected = build_power_model(loaded).power(5.0, 0.0)[0]
    assert after.predicted_power_w == pytest.approx(expected, rel=1e-12)
    assert after.predicted_power_w > steady.predicted_power_w


def test_diagnostic_levels_are_those_of_diagnostic_msgs():
    from diagnostic_msgs.msg import DiagnosticStatus

    from uav_power_estimator.core.diagnostics import DIAGNOSTIC_LEVELS
    assert {name: bytes([level]) for name, level in DIAGNOSTIC_LEVELS.items()} == {
        name: getattr(DiagnosticStatus, name) for name in ('OK', 'WARN', 'ERROR', 'STALE')}
