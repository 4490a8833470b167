"""Which reader a plan file goes to: by its suffix, else by its content."""

import json

import pytest

from uav_power_estimator.core.errors import InputError, ParameterError
from uav_power_estimator.core.mission.plan import read_mission
from uav_power_estimator.core.mission.waypoints import MAX_WAYPOINT_YAML_BYTES

CSV = 'east_m,north_m,up_m,speed_mps\n0,0,30,5\n100,0,30,5\n'
FLOW = ('{waypoints: [{east_m: 0, north_m: 0, up_m: 30, speed_mps: 5}, '
        '{east_m: 100, north_m: 0, up_m: 30, speed_mps: 5}]}\n')


@pytest.mark.parametrize('name, text', [
    ('points.txt', CSV), ('points', '\ufeff' + CSV), ('points.csv', CSV),
    ('flow.yaml', FLOW), ('flow.txt', FLOW),
    ('block.yaml', 'waypoints:\n' + ''.join(
        f'  - {{east_m: {e}, north_m: 0, up_m: 30, speed_mps: 5}}\n' for e in (0, 100))),
])
def test_a_waypoint_file_is_read_by_its_content_whatever_its_suffix(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text, encoding='utf-8')
    mission = read_mission(path)
    flown = [(s.east_m, s.north_m, s.up_m) for s in mission.steps if s.kind == 'fly']
    assert flown == [(0.0, 0.0, 30.0), (100.0, 0.0, 30.0)]


def test_json_without_the_plan_suffix_is_still_a_qgc_plan(tmp_path):
    path = tmp_path / 'mission.json'
    path.write_text(json.dumps({'fileType': 'Plan', 'version': 1}))
    with pytest.raises(InputError, match='mission.json'):
        read_mission(path)  # read as a QGC plan: one without a mission section


def test_a_yaml_waypoint_file_over_a_megabyte_reads_and_its_limit_names_it(tmp_path):
    rows = ''.join(f'  - {{east_m: {i % 500}, north_m: {i // 500}, up_m: 30, speed_mps: 5}}\n'
                   for i in range(30_000))
    path = tmp_path / 'big.yaml'
    path.write_text('waypoints:\n' + rows)
    assert path.stat().st_size > 1024 * 1024
    assert len(read_mission(path).steps) == 30_002
    huge = tmp_path / 'huge.yaml'
    huge.write_text('waypoints:\n' + rows * (MAX_WAYPOINT_YAML_BYTES // len(rows) + 1))
    with pytest.raises(ParameterError, match='too large for a YAML waypoint file'):
        read_mission(huge)
