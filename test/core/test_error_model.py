"""The plans' error model: its 95th percentile grouped by day (core.mission.calibrate)."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.mission.calibrate import (
    day_grouped_p95, error_model, MIN_DAYS, student_t95)


def _days(generator, count, flights_per_day, day_sd, flight_sd):
    """Draw errors that share a day's share: (errors, day labels)."""
    errors, labels = [], []
    for day in range(count):
        share = generator.normal(0.0, day_sd)
        errors.extend(share + generator.normal(0.0, flight_sd, flights_per_day))
        labels.extend([f'2019-06-{day + 1:02d}'] * flights_per_day)
    return np.asarray(errors), labels


def test_grouping_by_day_covers_new_days_where_pooling_does_not():
    # Days that share most of their error: the pooled percentile treats the flights of a
    # day as independent and falls short on new days; the grouped one holds.
    generator = np.random.default_rng(7)
    pooled_cover, grouped_cover = [], []
    for _ in range(200):
        errors, labels = _days(generator, 10, 8, 0.05, 0.01)
        planned = np.full(errors.size, 100.0)
        pooled = error_model(planned, planned * (1.0 + errors))
        grouped = error_model(planned, planned * (1.0 + errors), days=labels)
        assert pooled['days'] == 0 and grouped['days'] == 10
        assert grouped['p95'] >= pooled['p95']
        new, _ = _days(generator, 20, 1, 0.05, 0.01)
        pooled_cover.append(np.mean(new <= pooled['p95']))
        grouped_cover.append(np.mean(new <= grouped['p95']))
    assert np.mean(grouped_cover) >= 0.94
    assert np.mean(pooled_cover) < np.mean(grouped_cover) - 0.02


def test_the_grouped_percentile_is_the_mixture_of_the_residuals_and_a_new_days_share():
    errors = np.array([0.0, 0.02, 0.10, 0.12, -0.05, -0.03, 0.04, 0.06])
    labels = ['a', 'a', 'b', 'b', 'c', 'c', 'd', 'd']
    p95, day_sd = day_grouped_p95(errors, labels)
    means = np.array([0.01, 0.11, -0.04, 0.05])
    within = 4 * 2 * 0.01 ** 2 / 4  # residuals of +-0.01, one degree of freedom a day
    shared = np.var(means, ddof=1) - within / 2
    sd = math.sqrt(shared * (1 + 1 / 4)) * student_t95(3) / 1.6448536269514722
    # The residuals, scaled by sqrt(2) for their day's mean: +-0.01 sqrt(2), half each.
    residual = 0.01 * math.sqrt(2.0)

    def below(x):
        return 0.5 * sum(0.5 * (1 + math.erf((x - errors.mean() - w) / (sd * math.sqrt(2))))
                         for w in (-residual, residual))
    assert below(p95) == pytest.approx(0.95, abs=1e-9)
    assert day_sd == pytest.approx(np.std(means, ddof=1))


def test_one_flight_far_out_is_one_residual_not_a_spread_for_every_flight():
    # Days alike, one flight 1.7 above the rest (it hovered before it landed): the
    # percentile stays that of the flights, where a normal spread would take it far up.
    generator = np.random.default_rng(3)
    errors, labels = _days(generator, 12, 10, 0.0, 0.03)
    errors[5] += 1.7
    p95, _ = day_grouped_p95(errors, labels)
    # A new flight's own 95th percentile is 1.645 x 0.03 = 0.049.
    assert np.quantile(errors, 0.95, method='higher') <= p95 < 0.1
    normal = errors.mean() + student_t95(11) * np.std(errors, ddof=1)
    assert normal > 2 * p95


def test_student_t_against_its_table():
    # Exact values (scipy.stats.t.ppf(0.95, n)) to 4 decimals.
    for freedom, exact in ((1, 6.3138), (3, 2.3534), (5, 2.0150), (8, 1.8595),
                           (14, 1.7613), (100, 1.6602)):
        assert student_t95(freedom) == pytest.approx(exact, abs=1e-3)


def test_days_of_one_flight_give_no_residual_and_the_pooled_percentile_is_the_floor():
    errors = np.array([0.05, -0.02, 0.01, 0.03])
    # No residual: the spread is the days' means alone; far above the pooled 0.05 here.
    p95, day_sd = day_grouped_p95(errors, ['a', 'b', 'c', 'd'])
    assert p95 == pytest.approx(errors.mean() + student_t95(3) * day_sd * math.sqrt(1.25))
    # Identical days: no spread at all, and the pooled percentile is the floor.
    same = np.array([0.05, -0.02, 0.05, -0.02, 0.05, -0.02])
    p95, day_sd = day_grouped_p95(same, ['a', 'a', 'b', 'b', 'c', 'c'])
    assert day_sd == 0.0 and p95 >= np.quantile(same, 0.95, method='higher')


def test_fewer_days_than_the_minimum_pool_the_flights():
    planned = [100.0] * 6
    measured = [101.0, 103.0, 99.0, 110.0, 108.0, 112.0]
    labels = ['a', 'a', 'a', 'b', 'b', 'b']
    assert len(set(labels)) < MIN_DAYS
    assert error_model(planned, measured, days=labels) == error_model(planned, measured)


def test_flights_left_out_take_their_day_label_with_them():
    # A flight without a plan's energy is dropped with its day: the labels stay aligned.
    planned = [100.0, math.nan, 100.0, 100.0, 100.0, 100.0, 100.0]
    measured = [110.0, 100.0, 112.0, 95.0, 97.0, 100.0, 101.0]
    labels = ['a', 'x', 'a', 'b', 'b', 'c', 'c']
    model = error_model(planned, measured, days=labels)
    assert model['flights'] == 6 and model['days'] == 3
