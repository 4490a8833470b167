"""The pack along a plan under the cutoff rule (core.mission.pack_plan), via plan_report."""

from pathlib import Path

import pytest
from support.qgc_plans import at, DELIVERY, plan, TAKEOFF

from uav_power_estimator.core.battery_circuit import energy_to_cutoff
from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.mission.plan import parse_qgc_plan
from uav_power_estimator.core.mission.report import plan_report

TABLE1 = Path(__file__).resolve().parents[2] / 'config' / 'paper_table1.yaml'
#: A 6-cell pack of 5 Ah with the generic curve.
PACK = ['battery.cells=6', 'battery.capacity_ah=5.0', 'battery.internal_resistance_ohm=0.05',
        'battery.reserve_time_s=60']


def _report(items, extra=(), **start):
    config = load_config(TABLE1, PACK + list(extra))
    return plan_report(parse_qgc_plan(plan(items)), config, **start)


def test_the_pack_is_simulated_along_the_plan_and_the_json_says_so():
    items = [dict(TAKEOFF), at(300, 0, 30), at(0, 0, 30), at(0, 0, 0, command=21)]
    document = _report(items, state_of_charge=0.9).document()
    assert document['usable_energy_rule'] == 'cutoff_voltage'
    assert document['cutoff_voltage_v'] == pytest.approx(6 * 3.3)
    assert document['cutoff_voltage_v'] < document['min_voltage_v'] <= \
        document['landing_voltage_v']
    assert document['min_voltage_at']['kind'] in ('fly', 'land', 'takeoff', 'home')
    # The charge drawn is about the energy over the mean voltage, of a 5 Ah pack.
    drawn = 0.9 - document['landing_state_of_charge']
    volts = 0.5 * (document['landing_voltage_v'] + 6 * 4.11)
    assert drawn == pytest.approx(document['energy_wh'] / volts / 5.0, rel=0.08)
    assert document['feasible'] and document['cutoff_leg'] is None
    reserve = document['usable_energy_wh'] - document['energy_upper_wh']
    assert reserve == pytest.approx(document['margin_wh'])


def test_a_heavy_flight_on_a_low_pack_reaches_the_cutoff_and_names_the_leg():
    items = [dict(TAKEOFF), at(3000, 0, 30), at(0, 0, 30), at(0, 0, 0, command=21)]
    report = _report(items, ['battery.internal_resistance_ohm=0.3'], state_of_charge=0.35)
    document = report.document()
    assert not document['feasible']
    assert document['cutoff_leg'] is not None
    assert document['margin_wh'] < 0.0
    # The reserve rule would have let it go: 35 % of the pack is above its 20 % reserve.
    full_wh = 5.0 * 6 * 3.84
    assert 0.35 * full_wh - 0.2 * full_wh > 0.0


def test_the_start_voltage_wins_over_the_state_of_charge_and_says_so():
    items = [dict(TAKEOFF), at(300, 0, 30), at(0, 0, 0, command=21)]
    report = _report(items, state_of_charge=0.9, start_voltage_v=6 * 3.80)
    assert report.state_of_charge == pytest.approx(0.4)
    assert 'wins' in report.start_note
    assert report.document()['start_state_of_charge_source'] == report.start_note


def test_each_flight_of_a_delivery_has_its_own_pack_and_verdict():
    document = _report(DELIVERY, state_of_charge=0.5).document()
    first, second = document['segments']
    assert first['landing_voltage_v'] is not None and second['landing_voltage_v'] is not None
    # The second flight starts on a full pack, so it lands higher than a flight of its
    # energy on the half pack would.
    assert second['landing_state_of_charge'] > first['landing_state_of_charge']


def test_the_margin_is_what_the_pack_gives_at_hover_after_touchdown_less_the_reserve():
    items = [dict(TAKEOFF), at(300, 0, 30), at(0, 0, 0, command=21)]
    config = load_config(TABLE1, PACK)
    report = plan_report(parse_qgc_plan(plan(items)), config, state_of_charge=0.8)
    assert report.pack is not None
    circuit = config.battery.circuit()
    assert circuit is not None
    hover = report.physics.model.hover_power_w * (1.0 + config.mission.energy_error_mean)
    # The bound's run ends below the expected run's state of charge.
    bound_soc = report.pack.whole.landing_state_of_charge - 0.002
    left = energy_to_cutoff(circuit, bound_soc, hover) - 60.0 * hover
    assert report.pack.whole.margin_j == pytest.approx(left, rel=0.05)
