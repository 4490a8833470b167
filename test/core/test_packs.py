"""A mission's flights and the packs it needs (core.mission.packs), through plan_report."""

from pathlib import Path

import pytest
from support.qgc_plans import at, DELIVERY, plan, TAKEOFF

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.mission.plan import parse_qgc_plan
from uav_power_estimator.core.mission.report import plan_report

TABLE1 = Path(__file__).resolve().parents[2] / 'config' / 'paper_table1.yaml'


def _report(items, energy_wh, soc=1.0):
    config = load_config(TABLE1, [f'battery.energy_wh={energy_wh}',
                                  'battery.reserve_fraction=0.2'])
    return plan_report(parse_qgc_plan(plan(items)), config, state_of_charge=soc)


def test_a_delivery_is_two_flights_each_with_its_energy():
    report = _report(DELIVERY, 100.0)
    document = report.document()
    segments = document['segments']
    assert len(segments) == 2
    assert sum(s['energy_wh'] for s in segments) == pytest.approx(document['energy_wh'])
    assert sum(s['energy_upper_wh'] for s in segments) == \
        pytest.approx(document['energy_upper_wh'])
    assert [s['feasible'] for s in segments] == [True, True]
    assert segments[0]['first_leg'] == 0 and segments[1]['first_leg'] == \
        segments[0]['last_leg'] + 1
    assert document['runs_out'] is None
    assert document['packs_with_swaps_at_landings'] == 2


def test_where_the_pack_runs_out_and_how_many_packs_it_takes():
    # Out and back along one long line: 4 km east, 4 km back, land.
    items = [dict(TAKEOFF), at(4000, 0, 30), at(0, 0, 30), at(0, 0, 0, command=21)]
    whole = _report(items, 1000.0).document()['energy_upper_wh']
    # A pack whose usable energy (80 %) is 60 % of the bound: it runs out on the way back.
    pack = whole * 0.6 / 0.8
    document = _report(items, pack).document()
    assert not document['feasible']
    out = document['runs_out']
    legs = document['legs']
    assert legs[out['leg']]['kind'] == 'fly'
    # The bound reached by the legs before it fits the usable energy; with it, it does not.
    to_bound = document['energy_upper_wh'] / document['energy_wh']
    before = legs[out['leg'] - 1]['cumulative_energy_wh'] * to_bound if out['leg'] else 0.0
    after = legs[out['leg']]['cumulative_energy_wh'] * to_bound
    usable = document['usable_energy_wh']
    assert before <= usable < after
    assert out['share_of_leg'] == pytest.approx((usable - before) / (after - before))
    east, north, up = out['point_enu_m']
    assert 0.0 < east < 4000.0 and north == pytest.approx(0.0, abs=1e-6) and up == 30.0
    assert document['packs_with_swaps_at_landings'] is None  # one flight, too long
    assert document['packs_with_swaps_at_home_at_least'] == 2


def test_an_unknown_battery_judges_nothing():
    document = _report(DELIVERY, 0.0).document()
    assert [s['feasible'] for s in document['segments']] == [False, False]
    assert document['runs_out'] is None
    assert document['packs_with_swaps_at_landings'] is None
    assert document['packs_with_swaps_at_home_at_least'] is None
