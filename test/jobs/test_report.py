"""``uav-power report``: a real flight's page, opened in a real browser (headless Chromium)."""

import re
import subprocess

import numpy as np
import pytest
from support.bag_copies import with_a_second_pose
from support.browser import needs_chromium, opened

from uav_power_estimator.jobs.report_data import (
    leg_energies, phase_energies, PHASES, phases_of)


def _run(cmd, *args, cwd=None):
    return subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True,
                          check=False, timeout=600, cwd=cwd)


def test_the_phases_of_a_flight_by_hand():
    # Ground, climb, cruise, hover, descent, ground: 1 s rows.
    vertical = [0, 0, 2, 2, 0, 0, 0, 0, -1, -1, 0, 0]
    horizontal = [0, 0, 0, 0, 8, 8, 0.2, 0.2, 0, 0, 0, 0]
    measured = [20, 20, 500, 500, 450, 450, 470, 470, 400, 400, 20, 20]
    columns = {'stamp_s': np.arange(12.0), 'vertical_speed_mps': np.array(vertical, float),
               'horizontal_speed_mps': np.array(horizontal, float),
               'measured_power_w': np.array(measured, float),
               'predicted_power_w': np.full(12, 480.0)}
    phase = [PHASES[k] for k in phases_of(columns)]
    assert phase == ['ground'] * 2 + ['take-off'] * 2 + ['cruise'] * 2 + ['hover'] * 2 + \
        ['landing'] * 2 + ['ground'] * 2
    energies = phase_energies(columns, phases_of(columns))
    assert energies['cruise']['energy_wh'] == pytest.approx(900.0 / 3600.0)
    assert energies['cruise']['distance_m'] == pytest.approx(16.0)


def test_the_energy_by_leg_by_hand():
    # Rows 1 s apart at 360 W (0.1 Wh each): no leg, leg 1 twice, leg 2 once, leg 4 (none
    # of the plan's three) once, and the last row, whose share is nothing.
    columns = {'stamp_s': np.arange(6.0),
               'mission_leg': np.array([np.nan, 1, 1, 2, 4, 2], dtype=float)}
    energy = np.arange(6.0) * 360.0
    planned = [{'kind': 'takeoff', 'item': 0, 'energy_wh': 0.5, 'duration_s': 3.0},
               {'kind': 'fly', 'item': 1, 'energy_wh': 0.2, 'duration_s': 1.0},
               {'kind': 'land', 'item': 2, 'energy_wh': 0.1, 'duration_s': 1.0}]
    legs = leg_energies(columns, energy, planned)
    assert [leg['leg'] for leg in legs] == [1, 2, 3]
    assert [leg['flown_wh'] for leg in legs] == pytest.approx([0.2, 0.1, 0.0])
    assert [leg['flown_s'] for leg in legs] == pytest.approx([2.0, 1.0, 0.0])
    assert [leg['planned_wh'] for leg in legs] == [0.5, 0.2, 0.1]
    assert legs[0]['kind'] == 'takeoff' and legs[2]['item'] == 2


def test_a_real_flight_s_legs_hold_its_energy_in_the_air(repo_root):
    from uav_power_estimator.core.config import load_config
    from uav_power_estimator.core.mission.plan import read_mission
    from uav_power_estimator.jobs.report_data import flight_report
    sample = repo_root / 'data' / 'sample'
    config = load_config(repo_root / 'config' / 'dji_matrice100.yaml',
                         overrides=["learning.output_file=''"])
    report = flight_report(sample / 'flight_110', config,
                           mission=read_mission(sample / 'flight_110.plan'))
    flown = sum(leg['flown_wh'] for leg in report.legs)
    in_air = sum(p['energy_wh'] for name, p in report.phases.items() if name != 'ground')
    planned = sum(leg['planned_wh'] for leg in report.legs)
    assert len(report.legs) > 3
    assert flown == pytest.approx(in_air, rel=0.1)  # the legs span the flight in the air
    assert flown == pytest.approx(planned, rel=0.15)  # and the plan's total holds it
    cruise = max(report.legs, key=lambda leg: leg['planned_wh'])
    assert cruise['flown_wh'] == pytest.approx(cruise['planned_wh'], rel=0.3)


@pytest.fixture(scope='module')
def page(tmp_path_factory, repo_root, uav_power_cmd):
    """Write the report of flight 110 of the sample, with its plan."""
    out = tmp_path_factory.mktemp('report') / 'flight_110.html'
    sample = repo_root / 'data' / 'sample'
    result = _run(uav_power_cmd, 'report', sample / 'flight_110', '--params',
                  repo_root / 'config' / 'dji_matrice100.yaml', '--html', out, '--mission',
                  sample / 'flight_110.plan')
    assert result.returncode == 0, result.stderr
    return out, result


def test_the_page_is_one_file_that_fetches_nothing(page):
    out, result = page
    html = out.read_text(encoding='utf-8')
    assert out.stat().st_size < 5_000_000
    assert f'wrote {out}' in result.stdout
    # Every script inline: no src or href that leaves the file.
    assert not re.search(r'<script[^>]+src=', html)
    assert not re.search(r'<link[^>]+href="https?:', html)
    for title in ('Flight energy report', 'Energy by phase', 'time left: as published',
                  'the energy to finish the mission', 'return margin', 'battery',
                  'track from above', 'uav_power_estimator', 'energy by leg',
                  "R0 as the flight's current steps measure it"):
        assert title in html, title


@needs_chromium
def test_the_page_opens_in_a_browser_with_no_error_and_no_request(page, tmp_path):
    out, _ = page
    with opened(out) as (view, requests, problems):
        canvases = view.locator('canvas').count()
        shot = tmp_path / 'page.png'
        view.screenshot(path=str(shot), full_page=True)
    assert problems == []
    assert [url for url in requests if url != out.as_uri()] == []
    assert canvases >= 8  # the plots drew
    from PIL import Image
    pixels = np.asarray(Image.open(shot).convert('L'), dtype=float)
    assert pixels.std() > 10.0  # not a blank page
    # The plots' lines: many distinct shades, not only text on white.
    assert len(np.unique(pixels.astype(int))) > 50


def test_several_flights_write_a_page_each_and_the_list(uav_power_cmd, repo_root, tmp_path):
    sample = repo_root / 'data' / 'sample'
    out = tmp_path / 'reports'
    result = _run(uav_power_cmd, 'report', sample / 'flight_020', sample / 'flight_110',
                  '--params', repo_root / 'config' / 'dji_matrice100.yaml', '--out', out)
    assert result.returncode == 0, result.stderr
    assert {p.name for p in out.iterdir()} == {'flight_020.html', 'flight_110.html',
                                               'report.html'}
    index = (out / 'report.html').read_text(encoding='utf-8')
    assert 'flight_020.html' in index and 'flight_110.html' in index
    # The fleet's page, as fleet --out writes it: flags against a fit over these flights.
    assert 'Fleet energy report' in index and 'Flagged flights' in index
    assert 'wrote' in result.stdout and '(2 flights, 0 flagged)' in result.stdout


def test_without_a_fleet_fit_the_list_is_the_page_and_says_why(repo_root, monkeypatch):
    import argparse

    from uav_power_estimator.cli import report as report_cli
    from uav_power_estimator.core.errors import InputError
    import uav_power_estimator.jobs.fleet as fleet

    def no_fit(*args, **kwargs):
        raise InputError('none of the 1 flights could be read')
    monkeypatch.setattr(fleet, 'map_reduce', no_fit)
    sample = repo_root / 'data' / 'sample'
    args = argparse.Namespace(params=str(repo_root / 'config' / 'dji_matrice100.yaml'),
                              param=[])
    html, note = report_cli._fleet_index(args, [(sample / 'flight_020', sample / 'x.html')])
    assert html == '' and note == ('; no fleet fit (none of the 1 flights could be read): '
                                   'the list only')


@pytest.mark.parametrize('extra, words', [
    (['--html', 'a.html', '--out', 'b'], '--html OUT.html (one FLIGHT) or --out DIR'),
    ([], '--html OUT.html (one FLIGHT) or --out DIR'),
    (['--html', 'a.html', '--mission', 'missing.plan'], 'missing.plan'),
    (['--html', 'a.html', '--param', 'battery.cells=-1'], 'battery.cells'),
])
def test_report_options_are_one_line(uav_power_cmd, repo_root, tmp_path, extra, words):
    result = _run(uav_power_cmd, 'report', repo_root / 'data' / 'sample' / 'flight_110',
                  '--params', repo_root / 'config' / 'dji_matrice100.yaml', *extra,
                  cwd=tmp_path)
    assert result.returncode == 2 and words in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_a_flight_that_is_not_there_is_one_line_and_nothing_written(uav_power_cmd, repo_root,
                                                                    tmp_path):
    result = _run(uav_power_cmd, 'report', tmp_path / 'no_flight', '--params',
                  repo_root / 'config' / 'dji_matrice100.yaml', '--html', tmp_path / 'a.html')
    assert result.returncode == 2 and 'no_flight' in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / 'a.html').exists()


def test_a_flight_of_two_poses_is_reported_once_its_pose_is_named(uav_power_cmd, repo_root,
                                                                  tmp_path):
    """The page reads the track from the pose: with a second one, --pose-topic names it."""
    bag = with_a_second_pose(repo_root / 'data' / 'sample' / 'flight_110', tmp_path / 'two',
                             '/vrpn/m100/pose')
    params = repo_root / 'config' / 'dji_matrice100.yaml'
    refused = _run(uav_power_cmd, 'report', bag, '--params', params,
                   '--html', tmp_path / 'refused.html')
    assert refused.returncode == 2 and '--pose-topic' in refused.stderr, refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1
    assert not (tmp_path / 'refused.html').exists()
    done = _run(uav_power_cmd, 'report', bag, '--params', params, '--html',
                tmp_path / 'page.html', '--pose-topic', '/mavros/local_position/pose')
    assert done.returncode == 0, done.stderr
    assert (tmp_path / 'page.html').stat().st_size > 10_000
