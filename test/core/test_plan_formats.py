"""Which reader a plan file goes to: by its suffix, else by its content."""

import json
from pathlib import Path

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


@pytest.mark.parametrize('text', [
    'east_m,north_m,up_m,speed_mps,hold_s\n0,0,30,5,0\n100,0,30,5,12.5\n\n100,50,40,8,0\n',
    'up_m, speed_mps, east_m, north_m\n30, 5, 0, 0\n35, 6, -20.5, 1e3\n',
    'east_m,north_m,up_m,speed_mps,hold_s\n' + ''.join(
        f'{(i % 7) * 13.25},{i * 2.5},{20 + i % 3},{3 + i % 5},{i % 2 * 4}\n'
        for i in range(300)),
])
def test_clean_csv_rows_read_at_array_speed_give_the_row_by_row_mission(text):
    import csv
    import io
    from uav_power_estimator.core.mission.waypoints import (
        _clean_rows_mission, _rows_to_mission, parse_waypoint_csv)
    reader = csv.reader(io.StringIO(text), skipinitialspace=True)
    header = [name.strip() for name in next(reader)]
    rows = [row for row in reader if row]
    fast = _clean_rows_mission(rows, header, 'w')
    assert fast is not None
    slow = _rows_to_mission([dict(zip(header, row)) for row in rows], 'w')
    assert fast == slow
    assert parse_waypoint_csv(text, source='w') == slow


@pytest.mark.parametrize('bad, words', [
    ('0,0,30,5,\n', None),                    # an empty hold: 0 s, by the row-by-row rule
    ('0,0,30,0,0\n', 'speed_mps'),
    ('0,0,30,5,-1\n', 'hold'),
    ('1e8,0,30,5,0\n', 'more than'),
    ('0,0,30,5\n', None),                     # a short row: its hold is absent
    ('0,0,x,5,0\n', 'up_m'),
])
def test_a_row_the_array_reading_passes_over_is_read_row_by_row(bad, words):
    from uav_power_estimator.core.mission.waypoints import parse_waypoint_csv
    text = 'east_m,north_m,up_m,speed_mps,hold_s\n0,0,30,5,0\n' + bad
    if words is None:
        assert len(parse_waypoint_csv(text, source='w').steps) == 4
    else:
        with pytest.raises(InputError, match=f'w: waypoint 2: {words}'):
            parse_waypoint_csv(text, source='w')


@pytest.mark.slow  # it reads a file of 250,000 waypoints
def test_a_mission_longer_than_the_limit_is_refused_in_one_line(tmp_path, monkeypatch):
    from uav_power_estimator.core.mission import steps
    limit = steps.MAX_MISSION_STEPS
    # A waypoint file: refused from its line count, before a row is parsed.
    rows = 'east_m,north_m,up_m,speed_mps\n' + '1,2,30,5\n' * (limit + 1)
    path = tmp_path / 'long.csv'
    path.write_text(rows)
    with pytest.raises(InputError, match=rf'long.csv: {limit + 1} waypoint rows, more than a '
                                         rf'mission may have \({limit} steps\)'):
        read_mission(path)
    # Blank lines are not rows: at the limit, the file is read.
    path.write_text('east_m,north_m,up_m,speed_mps\n' + '1,2,30,5\n\n' * (limit - 2))
    assert len(read_mission(path).steps) == limit
    # Any format: the mission's steps, take-offs, holds and landings counted.
    monkeypatch.setattr(steps, 'MAX_MISSION_STEPS', 4)
    survey = Path(__file__).resolve().parents[1] / 'data' / 'survey.plan'
    with pytest.raises(InputError, match=r'survey.plan: \d+ steps, more than a mission may '
                                         r'have \(4 steps\)'):
        read_mission(survey)
    yaml = tmp_path / 'w.yaml'
    yaml.write_text('waypoints:\n' + ''.join(
        f'  - {{east_m: {i}, north_m: 0, up_m: 30, speed_mps: 5}}\n' for i in range(1, 4)))
    with pytest.raises(InputError, match=r'w.yaml: 5 steps'):
        read_mission(yaml)
