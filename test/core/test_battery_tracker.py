"""The pack in flight (core.battery_tracker) and the cutoff rule in the estimator."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.battery_circuit import advance, Circuit, terminal_v
from uav_power_estimator.core.battery_parameters import GENERIC_LIPO_CELL_CURVE_V
from uav_power_estimator.core.battery_tracker import PackTracker
from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.estimator import BatterySample, Estimator, VelocitySample
from uav_power_estimator.core.samples import PoseSample

PACK = Circuit(cells=6, capacity_ah=4.5, cell_curve_v=GENERIC_LIPO_CELL_CURVE_V,
               resistance_ohm=0.07, branch_resistance_ohm=0.01, branch_time_constant_s=60.0)


def _fly(pack, soc0, currents, *, dt=0.1, noise_v=0.0, seed=0):
    """Yield (t, loaded voltage, current) of the true pack drawing the currents."""
    rng = np.random.default_rng(seed)
    soc, branch = soc0, 0.0
    for k, current in enumerate(currents):
        yield k * dt, terminal_v(pack, soc, branch, current) + noise_v * rng.normal(), current
        soc, branch = advance(pack, soc, branch, current, dt)


def _true_soc(soc0, currents, dt=0.1):
    return soc0 - float(np.sum(currents)) * dt / (3600.0 * 4.5)


def test_voltage_and_current_alone_track_the_charge():
    # 5 minutes at about 21 A with steps (0.39 of the pack), noise of 0.05 V; the first
    # sample is under load.
    currents = np.where(np.arange(3000) % 300 < 150, 18.0, 24.0)
    tracker = PackTracker(PACK)
    for t, v, i in _fly(PACK, 0.9, currents, noise_v=0.05):
        tracker.update(t, v, i)
    assert tracker.soc == pytest.approx(_true_soc(0.9, currents), abs=0.03)
    assert tracker.soc_sd < 0.15


def test_a_stuck_percentage_is_passed_over():
    currents = np.full(3000, 22.0)  # 5 minutes: 0.41 of the pack
    tracker = PackTracker(PACK)
    for t, v, i in _fly(PACK, 0.9, currents):
        tracker.update(t, v, i, 0.9)  # the gauge never moves
    truth = _true_soc(0.9, currents)
    assert tracker.percentage_stuck
    assert tracker.soc == pytest.approx(truth, abs=0.04)
    assert abs(tracker.soc - 0.9) > 0.1


def test_a_coarse_percentage_helps_a_flat_curve():
    currents = np.full(2000, 20.0)
    with_gauge, without = PackTracker(PACK), PackTracker(PACK)
    for t, v, i in _fly(PACK, 0.6, currents, noise_v=0.2, seed=1):
        truth = 0.6 - 20.0 * t / (3600.0 * 4.5)
        with_gauge.update(t, v, i, round(truth, 2))
        without.update(t, v, i)
    assert with_gauge.soc_sd < without.soc_sd
    assert with_gauge.soc == pytest.approx(_true_soc(0.6, currents), abs=0.02)


def test_the_resistance_is_learned_from_current_steps():
    currents = np.where(np.arange(4000) % 40 < 20, 15.0, 25.0)
    unknown = Circuit(cells=6, capacity_ah=4.5, cell_curve_v=GENERIC_LIPO_CELL_CURVE_V,
                      resistance_ohm=0.0)
    tracker = PackTracker(unknown)
    assert math.isnan(tracker.measured_resistance_ohm)
    for t, v, i in _fly(PACK, 0.8, currents):
        tracker.update(t, v, i)
    # The steps see R0 (0.07) and the branch's share of a 0.1 s step (tiny).
    assert tracker.measured_resistance_ohm == pytest.approx(0.07, rel=0.05)
    assert tracker.resistance_ohm == tracker.measured_resistance_ohm


@pytest.fixture()
def cutoff_estimator(repo_root):
    config = load_config(repo_root / 'config' / 'paper_table1.yaml', [
        'battery.cells=6', 'battery.capacity_ah=4.5', 'battery.energy_wh=99.9',
        'battery.nominal_voltage_v=22.2', 'battery.internal_resistance_ohm=0.07',
        'learning.enabled=false'])
    return Estimator(config)


def _feed(estimator, soc0, currents, speed=5.0):
    updates = []
    for t, v, i in _fly(PACK, soc0, currents):
        estimator.add_velocity(VelocitySample(t, speed, 0.0, 0.0))
        estimator.add_pose(PoseSample(t, 200.0 + speed * t, 0.0, 30.0))
        updates.append(estimator.add_battery(BatterySample(t, v, -i, percentage=math.nan)))
    return updates


def test_the_time_remaining_divides_the_cutoff_rules_usable_energy(cutoff_estimator):
    updates = _feed(cutoff_estimator, 0.6, np.full(600, 20.0))
    last = updates[-1]
    assert cutoff_estimator.usable_energy_rule() == 'cutoff_voltage'
    assert last.time_remaining_s == pytest.approx(last.usable_energy_j / last.power_estimate_w)
    assert last.state_of_charge == pytest.approx(_true_soc(0.6, np.full(600, 20.0)), abs=0.05)
    assert last.internal_resistance_ohm == pytest.approx(0.07)
    # A return home now: the voltage at touchdown is below the loaded voltage now.
    assert 6 * 3.3 < last.voltage_at_landing_v < 6 * 4.2
    values = cutoff_estimator.status(60.0).values
    assert values['usable_energy_rule'] == 'cutoff_voltage'
    assert 'reaches the cutoff' in values['usable_energy_why']


def test_a_heavier_load_leaves_less_usable_energy_than_a_light_one(repo_root):
    usable = {}
    for speed in (0.0, 15.0):
        config = load_config(repo_root / 'config' / 'paper_table1.yaml', [
            'battery.cells=6', 'battery.capacity_ah=4.5', 'battery.internal_resistance_ohm=0.1',
            'learning.enabled=false'])
        usable[speed] = _feed(Estimator(config), 0.5, np.full(50, 20.0),
                              speed=speed)[-1].usable_energy_j
    assert 0.0 < usable[15.0] < usable[0.0]


def test_without_cells_the_reserve_rule_applies_and_says_so(repo_root):
    estimator = Estimator(load_config(repo_root / 'config' / 'paper_table1.yaml',
                                      ['battery.energy_wh=99.9']))
    update = _feed(estimator, 0.6, np.full(20, 20.0))[-1]
    assert math.isnan(update.state_of_charge)
    values = estimator.status(2.0).values
    assert values['usable_energy_rule'] == 'reserve_fraction'
    assert 'battery.cells is 0' in values['usable_energy_why']


def test_a_capacity_the_battery_reports_replaces_the_configured_one():
    # The pack is a faded one of 3 Ah, which the battery reports; the file says 4.5 Ah.
    faded = Circuit(cells=6, capacity_ah=3.0, cell_curve_v=GENERIC_LIPO_CELL_CURVE_V,
                    resistance_ohm=0.07, branch_resistance_ohm=0.01,
                    branch_time_constant_s=60.0)
    told, untold = PackTracker(PACK), PackTracker(PACK)
    currents = np.full(3000, 20.0)
    for t, v, i in _fly(faded, 0.9, currents):
        told.update(t, v, i, capacity_ah=3.0)
        untold.update(t, v, i)
    assert told.circuit.capacity_ah == 3.0 and told.configured.capacity_ah == 4.5
    truth = 0.9 - 20.0 * 300.0 / (3600.0 * 3.0)
    assert abs(told.soc - truth) < 0.02
    assert abs(told.soc - truth) < abs(untold.soc - truth)
