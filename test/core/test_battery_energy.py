"""The energy chain: the energy left by the best source the battery gives, and the reserve."""

import math

import pytest

from uav_power_estimator.core.battery_energy import (
    EnergyChain, MAVROS_UNKNOWN_CURRENT_A, MAVROS_UNKNOWN_PERCENTAGE, measured, usable_energy)
from uav_power_estimator.core.namespaces import BatterySettings
from uav_power_estimator.core.samples import BatterySample

NAN = math.nan
PACK = BatterySettings(energy_wh=100.0, reserve_fraction=0.2, initial_state_of_charge=1.0)


def test_usable_energy_keeps_the_reserve_of_the_full_pack_and_never_goes_below_zero():
    assert usable_energy(50.0, 100.0, 0.2) == 30.0
    assert usable_energy(10.0, 100.0, 0.2) == 0.0
    assert usable_energy(50.0, NAN, 0.2) == 50.0  # unknown pack: no reserve
    assert math.isnan(usable_energy(NAN, 100.0, 0.2))


def test_mavros_sentinels_and_non_finite_fields_are_unmeasured():
    assert math.isnan(measured(MAVROS_UNKNOWN_CURRENT_A, MAVROS_UNKNOWN_CURRENT_A))
    assert math.isnan(measured(MAVROS_UNKNOWN_PERCENTAGE, MAVROS_UNKNOWN_PERCENTAGE))
    assert math.isnan(measured(math.inf, 0.01))
    assert measured(0.5, MAVROS_UNKNOWN_PERCENTAGE) == 0.5


def test_power_is_integrated_by_the_trapezoid_and_a_gap_counts_at_most_max_step():
    chain = EnergyChain()
    chain.add_power(0.0, 100.0, max_step_s=5.0)
    chain.add_power(1.0, 300.0, max_step_s=5.0)
    assert chain.consumed_j == 200.0
    chain.add_power(2.0, NAN, max_step_s=5.0)  # no current: the last power is held
    assert chain.consumed_j == 500.0
    chain.add_power(102.0, 300.0, max_step_s=5.0)  # a 100 s gap counts 5 s
    assert chain.consumed_j == 500.0 + 5.0 * 300.0


def test_the_sources_in_order_charge_percentage_capacity_percentage_configured():
    wh = 3600.0
    chain = EnergyChain()
    chain.update(BatterySample(0.0, 20.0, charge_ah=2.0, capacity_ah=4.0, percentage=0.9),
                 PACK)
    assert (chain.source, chain.energy_j, chain.full_j) == ('charge', 40.0 * wh, 80.0 * wh)
    assert chain.usable_j == pytest.approx((40.0 - 0.2 * 80.0) * wh)
    chain.update(BatterySample(1.0, 20.0, capacity_ah=4.0, percentage=0.5), PACK)
    assert (chain.source, chain.energy_j) == ('percentage_capacity', 40.0 * wh)
    chain.update(BatterySample(2.0, 20.0, percentage=0.5), PACK)
    assert (chain.source, chain.energy_j, chain.full_j) == (
        'percentage_configured', 50.0 * wh, 100.0 * wh)
    # A nominal voltage replaces the measured one in the capacity's energy.
    chain.update(BatterySample(3.0, 20.0, capacity_ah=4.0, percentage=0.5),
                 BatterySettings(nominal_voltage_v=25.0))
    assert chain.energy_j == 50.0 * wh


def test_a_zero_charge_without_a_capacity_is_a_drivers_default_not_an_empty_pack():
    chain = EnergyChain()
    chain.update(BatterySample(0.0, 20.0, charge_ah=0.0, percentage=0.5), PACK)
    assert chain.source == 'percentage_configured'


def test_without_a_report_it_counts_on_from_the_last_known_energy():
    chain = EnergyChain()
    chain.update(BatterySample(0.0, 20.0, percentage=0.5), PACK)
    chain.add_power(0.0, 360.0, max_step_s=5.0)
    chain.add_power(1.0, 360.0, max_step_s=5.0)
    chain.update(BatterySample(1.0, 20.0), PACK)
    assert chain.source == 'counted'
    assert chain.energy_j == pytest.approx(50.0 * 3600.0 - 360.0)


def test_with_nothing_reported_it_counts_down_from_the_initial_state_of_charge():
    chain = EnergyChain()
    chain.add_power(0.0, 720.0, max_step_s=5.0)
    chain.add_power(5.0, 720.0, max_step_s=5.0)
    chain.update(BatterySample(5.0, 20.0), BatterySettings(
        energy_wh=100.0, reserve_fraction=0.25, initial_state_of_charge=0.5))
    assert chain.source == 'counted'
    assert chain.energy_j == pytest.approx(50.0 * 3600.0 - 3600.0)
    assert chain.usable_j == pytest.approx(25.0 * 3600.0 - 3600.0)
    assert chain.state_of_energy == pytest.approx(0.49)


def test_with_no_energy_known_anywhere_it_says_none():
    chain = EnergyChain()
    chain.update(BatterySample(0.0, 20.0), BatterySettings())
    assert chain.source == 'none' and math.isnan(chain.usable_j)
