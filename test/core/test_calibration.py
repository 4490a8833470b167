"""The fits and the calibration on in-memory flights of known power (no bag, no CLI)."""

from dataclasses import replace
import math
from pathlib import Path

import numpy as np
import pytest

from uav_power_estimator.core.calibration import (
    calibrate, choose, fit_all, optimal_speed_report, start_coefficients)
from uav_power_estimator.core.config import build_power_model, load_config, ModelConfig
from uav_power_estimator.core.dataset import AlignedFlight, classify, concatenate
from uav_power_estimator.core.evaluation import binned_metrics
from uav_power_estimator.core.fitting import (
    fit_forward, fit_generic, fit_liu2017, fit_vertical, FitOptions, predict_fitted)
from uav_power_estimator.core.liu2017 import liu2017_power
from uav_power_estimator.core.optimal_speeds import optimal_speeds
from uav_power_estimator.core.power_model import PowerModel
from uav_power_estimator.core.regimes import (
    regime_mask, regime_samples, regime_velocity, speed_axis)

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def truth() -> ModelConfig:
    """Load the shipped fitted Matrice 100: the power the synthetic flights draw."""
    return load_config(ROOT / 'config' / 'dji_matrice100.yaml')


@pytest.fixture(scope='module')
def base() -> ModelConfig:
    """Load the physical Matrice 100 the fits start from."""
    return load_config(ROOT / 'config' / 'dji_matrice100_base.yaml')


def flight(model: PowerModel, horizontal, vertical, *, weight_n: float, noise_w: float = 3.0,
           seed: int = 0) -> AlignedFlight:
    """Return samples at the given velocities, drawing the model's power plus noise."""
    h = np.asarray(horizontal, dtype=np.float64)
    v = np.asarray(vertical, dtype=np.float64)
    rng = np.random.default_rng(seed)
    power = model.power_array(h, v)[0] + rng.normal(0.0, noise_w, h.shape)
    return AlignedFlight(np.arange(h.size, dtype=np.float64), h, v, power,
                         np.full(h.shape, 20.0), np.full(h.shape, weight_n))


def mission(model: PowerModel, weight_n: float, *, seed: int = 0) -> AlignedFlight:
    """Hover, level flight from 0 to 14 m/s, climbs to 4 m/s and descents to 2.5 m/s."""
    each = 60
    parts = [flight(model, np.zeros(3 * each), np.zeros(3 * each), weight_n=weight_n,
                    seed=seed)]
    for i, speed in enumerate(np.arange(1.0, 15.0, 1.0)):
        parts.append(flight(model, np.full(each, speed), np.zeros(each), weight_n=weight_n,
                            seed=seed + 1 + i))
    for i, speed in enumerate(np.arange(0.5, 4.01, 0.5)):
        parts.append(flight(model, np.zeros(each), np.full(each, speed), weight_n=weight_n,
                            seed=seed + 20 + i))
    for i, speed in enumerate(np.arange(0.5, 2.51, 0.5)):
        parts.append(flight(model, np.zeros(each), np.full(each, -speed), weight_n=weight_n,
                            seed=seed + 40 + i))
    return concatenate(parts)


@pytest.fixture(scope='module')
def samples(truth) -> AlignedFlight:
    return mission(build_power_model(truth), truth.airframe.weight_n)


def relative_gap(model: PowerModel, reference: PowerModel, h, v) -> float:
    ours = model.power_array(h, v)[0]
    theirs = reference.power_array(h, v)[0]
    return float(np.max(np.abs(ours - theirs) / theirs))


def options(config: ModelConfig) -> FitOptions:
    return FitOptions(variant=config.vertical_variant, loss='linear')


def test_fit_forward_recovers_the_level_flight_curve(truth, base, samples):
    forward = regime_samples(samples, classify(samples))['forward']
    result = fit_forward(forward, start_coefficients(base), options(base))
    assert result.coefficients is not None, result.reason
    assert set(result.standard_errors) >= {'c1', 'c2', 'c3', 'c4', 'c5'}
    fitted = PowerModel(result.coefficients, variant=base.vertical_variant)
    speeds = np.linspace(0.0, 14.0, 29)
    assert relative_gap(fitted, build_power_model(truth), speeds, 0 * speeds) < 0.02


@pytest.mark.parametrize('descent', [False, True])
def test_fit_vertical_recovers_the_climb_and_descent_curves(truth, base, samples, descent):
    name = 'descent' if descent else 'ascent'
    part = regime_samples(samples, classify(samples))[name]
    start = start_coefficients(base)
    result = fit_vertical(part, start, options(base), descent=descent)
    assert result.coefficients is not None, result.reason
    top = 2.5 if descent else 4.0
    speeds = np.linspace(0.0, top, 11)
    hover = truth.fitted.forward
    c = result.coefficients
    # The fit holds C6..C9; the hover part comes from the forward fit, here the truth's.
    fitted = PowerModel(replace(c, c1=hover.c1, c2=hover.c2, c3=hover.c3, c4=hover.c4,
                                c5=hover.c5), variant=base.vertical_variant)
    h, v = regime_velocity(name, speeds)
    assert relative_gap(fitted, build_power_model(truth), h, v) < 0.02


def test_fit_generic_recovers_every_regime(truth, base, samples):
    result = fit_generic(samples, start_coefficients(base), options(base))
    assert result.coefficients is not None, result.reason
    fitted = PowerModel(result.coefficients, variant=base.vertical_variant)
    reference = build_power_model(truth)
    for name, top in (('forward', 14.0), ('ascent', 4.0), ('descent', 2.5)):
        h, v = regime_velocity(name, np.linspace(0.0, top, 11))
        assert relative_gap(fitted, reference, h, v) < 0.03, name


def test_fit_liu2017_recovers_its_own_curve(base):
    weight = base.airframe.weight_n
    truth_liu = replace(base.liu2017, k1=base.liu2017.k1 * 1.2, c4=base.liu2017.c4 * 0.8)
    h = np.repeat(np.arange(0.0, 15.0, 1.0), 40)
    rng = np.random.default_rng(3)
    measured = liu2017_power(truth_liu, weight, h, 0 * h) + rng.normal(0.0, 2.0, h.shape)
    samples = AlignedFlight(np.arange(h.size, dtype=np.float64), h, 0 * h, measured,
                            np.full(h.shape, 20.0), np.full(h.shape, weight))
    fitted, reason = fit_liu2017(samples, base.liu2017, options(base))
    assert fitted is not None, reason
    grid = np.linspace(0.0, 14.0, 15)
    ours = liu2017_power(fitted, weight, grid, 0 * grid)
    theirs = liu2017_power(truth_liu, weight, grid, 0 * grid)
    assert np.max(np.abs(ours - theirs) / theirs) < 0.02
    # ...where the base coefficients were off by more than that.
    start = liu2017_power(base.liu2017, weight, grid, 0 * grid)
    assert np.max(np.abs(start - theirs) / theirs) > 0.05


def test_too_few_samples_or_too_narrow_a_range_is_not_fitted(base, samples):
    start = start_coefficients(base)
    few = samples.select(np.arange(len(samples)) < 10)
    result = fit_forward(few, start, options(base))
    assert result.coefficients is None and 'fewer than' in result.reason
    narrow = samples.select(samples.horizontal_speed_mps <= 1.0)
    result = fit_forward(narrow, start, options(base))
    assert result.coefficients is None and 'populated bins' in result.reason
    assert fit_liu2017(few, base.liu2017, options(base))[0] is None


def test_calibrate_writes_a_model_that_predicts_the_truth(truth, base, samples):
    result = calibrate(samples, base, options=options(base), write='regimes')
    report = result.report
    assert report['written_coefficients'] == 'regimes'
    assert report['n_samples'] == len(samples)
    assert report['plausibility']['checked'] is True
    for name in ('forward', 'ascent', 'descent'):
        entry = report['regimes'][name]
        assert entry['proposed']['fitted'] is True, entry['proposed']['reason']
        # The truth lies in the proposed model's family: what is left is the 3 W noise.
        assert entry['proposed']['rmse_w'] < 3.5 < entry['constant']['rmse_w']
        assert entry['proposed']['bins'] >= 3
    predicted = predict_fitted(result.proposed, samples, variant=base.vertical_variant)
    truth_power = build_power_model(truth).power_array(samples.horizontal_speed_mps,
                                                       samples.vertical_speed_mps)[0]
    assert np.max(np.abs(predicted - truth_power) / truth_power) < 0.03
    assert result.values['model.coefficients'] == 'fitted'
    assert result.values['model.forward.c1'] == result.proposed.forward.c1
    assert result.values['model.descent.c7'] == result.proposed.descent.c7


def test_optimal_speeds_use_each_regime_s_own_fit(truth, base, samples):
    """Regression: the climb's optimum used the start's C7..C9, not the ascent fit's."""
    result = calibrate(samples, base, options=options(base), write='regimes')
    reported = optimal_speed_report(result.proposed, base.airframe,
                                    variant=base.vertical_variant)
    assert reported == result.report['optimal_speeds']
    reference = build_power_model(truth)
    bound = base.airframe.max_ascent_speed_mps

    def climb(speed):
        return reference.power_array(0 * speed, speed)[0]
    expected = optimal_speeds(climb, bound)
    # Energy per metre of climb depends on C7..C9, hover power on C1 + C3 only.
    assert reported['ascent']['max_range_energy_per_metre_j'] == pytest.approx(
        expected.max_range_energy_per_metre_j, rel=0.02)


def test_choose_falls_back_to_the_regimes_without_a_joint_fit(base, samples):
    fits = fit_all(samples, base, options=options(base))
    unfitted = replace(fits, generic=None)
    assert choose(unfitted, samples, write='generic', variant='continuous')[0] == 'regimes'
    name, chosen = choose(fits, samples, write='auto', variant=base.vertical_variant)
    other = fits.generic if name == 'regimes' else fits.per_regime

    def rmse(c):
        return float(np.sqrt(np.mean((predict_fitted(c, samples, variant=base.vertical_variant)
                                      - samples.measured_power_w) ** 2)))
    assert rmse(chosen) <= rmse(other)


def test_binned_metrics_by_hand():
    speed = np.array([0.1, 0.2, 0.9, 1.1, 1.2, 2.0, 2.1])
    measured = np.array([100.0, 102.0, 110.0, 112.0, 114.0, 130.0, 128.0])
    # Bins of 1 m/s: 0 (0.1, 0.2), 1 (0.9, 1.1, 1.2), 2 (2.0, 2.1); medians 101, 112, 129.
    curve = binned_metrics(speed, measured, lambda s: 100.0 + 10.0 * s, width=1.0,
                           min_samples=2)
    errors = np.array([100.0 - 101.0, 110.0 - 112.0, 120.0 - 129.0])
    assert curve['bins'] == 3
    assert curve['binned_mae_w'] == pytest.approx(np.mean(np.abs(errors)))
    assert curve['binned_rmse_w'] == pytest.approx(math.sqrt(np.mean(errors ** 2)))
    per_sample = binned_metrics(speed, measured, measured + 5.0, width=1.0, min_samples=3)
    assert per_sample['bins'] == 1 and per_sample['binned_mae_w'] == pytest.approx(5.0)
    empty = binned_metrics(speed, measured, measured, width=1.0, min_samples=10)
    assert empty['bins'] == 0 and math.isnan(empty['binned_mae_w'])


def test_regime_rules():
    samples = AlignedFlight(*(np.array(x, dtype=np.float64) for x in (
        [0, 1, 2, 3], [0.0, 5.0, 0.0, 0.0], [0.0, 0.0, 2.0, -1.5], [1, 1, 1, 1],
        [9, 9, 9, 9], [1, 1, 1, 1])))
    regimes = classify(samples)
    assert list(regimes) == ['hover', 'forward', 'ascent', 'descent']
    assert list(regime_mask(regimes, 'descent')) == [True, False, False, True]
    assert list(speed_axis('forward', samples)) == [0.0, 5.0, 0.0, 0.0]
    assert list(speed_axis('descent', samples)) == [0.0, 0.0, 2.0, 1.5]
    h, v = regime_velocity('descent', np.array([1.0, 2.0]))
    assert list(h) == [0.0, 0.0] and list(v) == [-1.0, -2.0]
    assert len(regime_samples(samples, regimes)['generic']) == 4
