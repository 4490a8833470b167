"""The pack's resistances at a temperature (core.battery_temperature), and plan's use."""

import math
from pathlib import Path

import pytest
from support.qgc_plans import at, plan, TAKEOFF

from uav_power_estimator.core.battery_circuit import Circuit
from uav_power_estimator.core.battery_parameters import GENERIC_LIPO_CELL_CURVE_V
from uav_power_estimator.core.battery_temperature import (
    GAS_CONSTANT_J_PER_MOL_K, resistance_factor, with_resistance_factor)
from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.mission.plan import parse_qgc_plan
from uav_power_estimator.core.mission.report import plan_report

TABLE1 = Path(__file__).resolve().parents[2] / 'config' / 'paper_table1.yaml'
PACK = ['battery.cells=6', 'battery.capacity_ah=5.0', 'battery.internal_resistance_ohm=0.05',
        'battery.branch_resistance_ohm=0.02', 'battery.reserve_time_s=60']
#: The activation energy that doubles a resistance from 25 to 0 C, worked by hand.
DOUBLING_KJ = GAS_CONSTANT_J_PER_MOL_K * math.log(2.0) / (1 / 273.15 - 1 / 298.15) / 1000.0


def test_the_arrhenius_factor_against_values_worked_by_hand():
    assert DOUBLING_KJ == pytest.approx(18.774, abs=1e-3)
    assert resistance_factor(0.0, reference_c=25.0,
                             activation_kj_per_mol=DOUBLING_KJ) == pytest.approx(2.0)
    assert resistance_factor(25.0, reference_c=25.0, activation_kj_per_mol=40.0) == 1.0
    assert resistance_factor(-20.0, reference_c=25.0, activation_kj_per_mol=0.0) == 1.0
    # Warmer than the reference: less; 40 kJ/mol from 25 to 45 C is
    # exp(-4810.9 K x 2.1084e-4 /K) = exp(-1.0143) = 0.3626.
    assert resistance_factor(45.0, reference_c=25.0,
                             activation_kj_per_mol=40.0) == pytest.approx(0.36264, rel=1e-4)


def test_only_the_resistances_move_with_temperature():
    pack = Circuit(cells=6, capacity_ah=5.0, cell_curve_v=GENERIC_LIPO_CELL_CURVE_V,
                   resistance_ohm=0.05, branch_resistance_ohm=0.02)
    cold = with_resistance_factor(pack, resistance_factor(
        0.0, reference_c=25.0, activation_kj_per_mol=DOUBLING_KJ))
    assert cold.resistance_ohm == pytest.approx(0.1)
    assert cold.branch_resistance_ohm == pytest.approx(0.04)
    assert (cold.cell_curve_v, cold.capacity_ah, cold.cutoff_cell_v) == (
        pack.cell_curve_v, pack.capacity_ah, pack.cutoff_cell_v)


def _report(items, extra=(), **options):
    return plan_report(parse_qgc_plan(plan(items)), load_config(TABLE1, PACK + list(extra)),
                       **options)


def test_a_cold_pack_lands_lower_and_a_long_mission_no_longer_fits():
    items = [dict(TAKEOFF), at(1600, 0, 30), at(0, 0, 30), at(0, 0, 0, command=21)]
    warm = _report(items, state_of_charge=0.6).document()
    same = _report(items, state_of_charge=0.6, temperature_c=25.0).document()
    cold = _report(items, state_of_charge=0.6, temperature_c=-10.0).document()
    assert same['landing_voltage_v'] == pytest.approx(warm['landing_voltage_v'])
    assert warm['temperature_c'] is None and warm['temperature_note'] is None
    assert cold['temperature_c'] == -10.0
    assert 'x2.' in cold['temperature_note'] or 'x3.' in cold['temperature_note']
    # The sag of R0 x I doubles and more: the landing voltage falls by about R0 x I.
    assert cold['landing_voltage_v'] < warm['landing_voltage_v'] - 0.5
    assert cold['usable_energy_wh'] < warm['usable_energy_wh']
    assert warm['feasible'] and not cold['feasible']


def test_under_the_reserve_rule_the_temperature_is_not_used_and_says_so():
    items = [dict(TAKEOFF), at(300, 0, 30), at(0, 0, 0, command=21)]
    report = _report(items, ['battery.cells=0', 'battery.energy_wh=100'], temperature_c=-10.0)
    assert 'not used' in report.temperature_note
    assert report.document()['usable_energy_rule'] == 'reserve_fraction'
