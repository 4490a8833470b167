"""A plan's legs, made as they are read, equal the list made at once."""

import json
from pathlib import Path

import pytest

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.jsonfile import encode_safe, iter_json, json_safe
from uav_power_estimator.core.mission.leg_rows import LegRows
from uav_power_estimator.core.mission.plan import parse_waypoint_csv, read_mission
from uav_power_estimator.core.mission.report import plan_report

ROOT = Path(__file__).resolve().parents[2]


def _reference(report):
    """Return the legs as the document built them before: a running sum, one by one."""
    energy, scale = report.energy, 1.0 + report.energy_error_mean
    legs, total = [], 0.0
    for leg, distance, duration, joules in zip(energy.flight.legs, energy.leg_distance_m,
                                               energy.leg_duration_s, energy.leg_energy_j):
        total += float(joules)
        legs.append({'kind': leg.kind, 'item': leg.item, 'distance_m': float(distance),
                     'duration_s': float(duration),
                     'energy_wh': float(joules) * scale / 3600.0,
                     'cumulative_energy_wh': total * scale / 3600.0,
                     'battery_fraction': (total * scale / report.full_j
                                          if report.full_j > 0.0 else None)})
    return legs


def _zigzag(points):
    rows = ''.join(f'{400.0 * ((i % 2) if (i // 2) % 2 == 0 else 1 - i % 2) + 0.37 * i},'
                   f'{30.0 * (i // 2)},{40 + i % 7},{5 + i % 9},{i % 3}\n'
                   for i in range(points))
    return parse_waypoint_csv('east_m,north_m,up_m,speed_mps,hold_s\n' + rows)


@pytest.mark.parametrize('mission', [
    pytest.param(lambda: read_mission(ROOT / 'test' / 'data' / 'survey.plan'), id='survey'),
    pytest.param(lambda: _zigzag(9000), id='more-legs-than-a-chunk')])
@pytest.mark.parametrize('params', ['dji_matrice100.yaml', 'paper_table1.yaml'])
def test_the_legs_equal_a_list_made_at_once(mission, params):
    report = plan_report(mission(), load_config(ROOT / 'config' / params))
    legs = report.document()['legs']
    assert isinstance(legs, LegRows)
    expected = _reference(report)
    assert len(legs) == len(expected) > 10
    assert list(legs) == expected  # bit for bit: the same arithmetic in the same order
    assert [legs[i] for i in (0, 7, -1, -len(expected))] == [
        expected[i] for i in (0, 7, -1, -len(expected))]
    assert legs[3:20:4] == expected[3:20:4]
    with pytest.raises(IndexError):
        legs[len(expected)]
    assert ''.join(iter_json(legs)) == ''.join(iter_json(expected))
    assert encode_safe({'legs': legs}) == encode_safe({'legs': expected})
    assert json_safe(legs) == json_safe(expected)
    assert json.loads(''.join(iter_json({'legs': legs})))['legs'] == json_safe(expected)
