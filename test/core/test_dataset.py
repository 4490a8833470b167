"""Section IV-B made robust: alignment, ground exclusion, regimes and speed bins."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.dataset import (
    airborne_mask, align, AlignedFlight, at_stamps, classify, speed_bins)
from uav_power_estimator.core.regime_rule import regime_of, Thresholds


def test_battery_sample_gets_the_mean_velocity_of_its_interval():
    # Velocity at 50 Hz, battery at 10 Hz: each battery interval holds 5 velocity samples.
    tv = np.arange(0.02, 2.0001, 0.02)
    h, v = tv * 10.0, -tv
    tb = np.arange(0.1, 2.0001, 0.1)
    flight = align(tv, h, v, tb, np.full(tb.shape, 400.0), weight_n=30.0)
    assert len(flight) == len(tb)
    for i in range(1, len(tb)):
        inside = (tv > tb[i - 1] + 1e-9) & (tv <= tb[i] + 1e-9)
        assert np.count_nonzero(inside) == 5
        assert flight.horizontal_speed_mps[i] == pytest.approx(h[inside].mean())
        assert flight.vertical_speed_mps[i] == pytest.approx(v[inside].mean())
    assert (flight.weight_n == 30.0).all() and np.isnan(flight.height_m).all()


def test_velocity_slower_than_battery_is_interpolated():
    tv = np.array([0.0, 1.0, 2.0])
    h, v = np.array([0.0, 4.0, 8.0]), np.array([0.0, 1.0, 0.0])
    tb = np.array([0.25, 0.5, 0.75, 1.25])
    flight = align(tv, h, v, tb, np.full(4, 500.0), weight_n=30.0)
    # The first interval, the second before 0.25, holds the sample at 0 s, and 1.25 the one
    # at 1 s in (0.75, 1.25]; 0.5 and 0.75 hold none and are interpolated.
    assert flight.horizontal_speed_mps.tolist() == pytest.approx([0.0, 2.0, 3.0, 4.0])
    assert flight.vertical_speed_mps.tolist() == pytest.approx([0.0, 0.5, 0.75, 1.0])


def test_alignment_drops_samples_outside_the_velocity_and_without_power():
    tv = np.array([1.0, 2.0, 3.0])
    tb = np.array([0.5, 1.5, 2.5, 3.5])
    power = np.array([400.0, math.nan, 410.0, 420.0])
    flight = align(tv, np.ones(3), np.zeros(3), tb, power, weight_n=30.0,
                   pose_stamp_s=np.array([0.0, 4.0]), pose_z_m=np.array([100.0, 140.0]))
    assert flight.stamp_s.tolist() == [2.5]
    assert flight.measured_power_w.tolist() == [410.0]
    assert flight.height_m.tolist() == pytest.approx([25.0])  # above the first pose


def test_ground_is_excluded_by_height_or_by_power():
    tb = np.arange(4.0)
    power = np.array([20.0, 300.0, 480.0, 30.0])
    with_pose = align(tb, np.zeros(4), np.zeros(4), tb, power, weight_n=30.0,
                      pose_stamp_s=tb, pose_z_m=np.array([0.0, 0.5, 5.0, 0.2]))
    high = airborne_mask(with_pose, hover_power_w=470.0, min_height_m=1.0,
                         ground_power_fraction=0.5)
    assert high.tolist() == [False, False, True, False]
    without = align(tb, np.zeros(4), np.zeros(4), tb, power, weight_n=30.0)
    assert airborne_mask(without, hover_power_w=470.0, min_height_m=1.0,
                         ground_power_fraction=0.5).tolist() == [False, True, True, False]


def test_regimes_follow_their_configurable_thresholds():
    tb = np.arange(6.0)
    h = np.array([0.2, 5.0, 0.3, 0.4, 3.0, 0.6])
    v = np.array([0.1, 0.1, 2.0, -2.0, 2.0, 0.0])
    flight = align(tb, h, v, tb, np.full(6, 450.0), weight_n=30.0)
    assert classify(flight).tolist() == ['hover', 'forward', 'ascent', 'descent', 'mixed',
                                         'forward']
    wide = Thresholds(hover_speed_mps=1.0, level_speed_mps=0.3, vertical_only_speed_mps=4.0)
    assert classify(flight, wide).tolist() == ['hover', 'forward', 'ascent', 'descent',
                                               'ascent', 'hover']


def test_one_samples_regime_is_the_classification_of_it():
    # Every velocity of a grid across the thresholds (and on them), and not a number.
    thresholds = Thresholds(hover_speed_mps=0.5, level_speed_mps=0.3,
                            vertical_only_speed_mps=1.0)
    speeds = [0.0, 0.2, 0.5, 0.7, 1.0, 1.5, 8.0, math.nan]
    climbs = [-3.0, -0.3, -0.2, 0.0, 0.2, 0.3, 3.0, math.nan]
    h = np.array([a for a in speeds for _ in climbs])
    v = np.array([b for _ in speeds for b in climbs])
    n = h.size
    flight = AlignedFlight(np.arange(n, dtype=float), h, v, np.full(n, 400.0),
                           np.full(n, 10.0), np.full(n, 30.0))
    assert list(classify(flight, thresholds)) == \
        [regime_of(a, b, thresholds) for a, b in zip(h, v)]
    assert {regime_of(a, b, thresholds) for a, b in zip(h, v)} == \
        {'hover', 'forward', 'ascent', 'descent', 'mixed'}


def test_speed_bins_are_the_papers():
    assert speed_bins(np.array([0.4, 0.6, 4.49, 4.51, 11.5]), 1.0).tolist() == [
        0.0, 1.0, 4.0, 5.0, 12.0]
    assert speed_bins(np.array([0.2, 0.3, 1.74, 1.76, 2.25]), 0.5).tolist() == [
        0.0, 0.5, 1.5, 2.0, 2.5]


def test_at_stamps_takes_a_trace_only_at_the_stamps_it_holds():
    got = at_stamps(np.array([1.0, 2.0, 2.5, 3.0, 9.0]), np.array([3.0, 1.0, 2.0]),
                    np.array([30.0, 10.0, 20.0]))
    assert got[[0, 1, 3]].tolist() == [10.0, 20.0, 30.0]
    assert np.isnan(got[[2, 4]]).all()
    assert np.isnan(at_stamps(np.array([1.0]), np.zeros(0), np.zeros(0))).all()
