"""``uav-power fleet --out DIR``: the fleet's page, from real CMU flights, in a real browser."""

import html as html_module
import re
import subprocess

import pytest
from support.browser import needs_chromium, opened

from uav_power_estimator.jobs.fleet.results import FleetRow
from uav_power_estimator.jobs.fleet_page import flag_lines

pytestmark = pytest.mark.slow


def _row(name, **flags):
    return FleetRow(name, name, '2019-06-05', 'PACK_A', 'f.yaml', 0.0, 100.0, 90.0, 500.0,
                    10.0, 20.0, 400.0, 5.0, 100, **flags)


def test_each_flagged_flight_gets_one_line_with_every_reason():
    rows = [_row('quiet'),
            _row('heavy', flagged=True, flagged_bias='energy', robust_z=4.2,
                 likely_reason='a heavier vehicle than recorded'),
            _row('sagging', battery_flagged=True, battery_reason='120 mOhm against 50',
                 pack_flagged=True)]
    assert flag_lines(rows) == [
        'heavy (2019-06-05): energy bias (robust z +4.2): a heavier vehicle than recorded',
        'sagging (2019-06-05): battery: 120 mOhm against 50; pack PACK_A flagged against '
        'its siblings']


@pytest.fixture(scope='module')
def fleet_out(tmp_path_factory, repo_root, uav_power_cmd):
    """Run the fleet on the five sample flights, with each flight's page."""
    out = tmp_path_factory.mktemp('fleet') / 'out'
    sample = repo_root / 'data' / 'sample'
    flights = sorted(p for p in sample.iterdir() if p.is_dir())
    done = subprocess.run([*uav_power_cmd, 'fleet', *map(str, flights), '--params',
                           str(repo_root / 'config' / 'dji_matrice100.yaml'), '--out',
                           str(out), '--pages'], capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    return out, flights, done


def test_the_fleet_page_names_the_flags_and_links_each_flight_page(fleet_out):
    out, flights, done = fleet_out
    assert 'report.html, flights/' in done.stdout
    html = (out / 'report.html').read_text(encoding='utf-8')
    assert not re.search(r'<script[^>]+src=', html)  # everything inline
    assert not re.search(r'<link[^>]+href="https?:', html)
    text = html_module.unescape(html)  # the Divs' HTML is held escaped in Bokeh's JSON
    flagged = [line.split('flagged: ', 1)[1].split(' ', 1)[0]
               for line in done.stdout.splitlines() if line.startswith('flagged: ')]
    assert flagged  # the sample has flights the fleet flags
    for name in flagged:
        assert re.search(rf'<li>{name} \(\d{{4}}-\d\d-\d\d\): \w+ bias', text), name
    for title in ('Fleet energy report', 'Flagged flights', 'energy bias against the fleet',
                  "each pack's capacity", 'Packs', 'AIRLAB.BAT004'):
        assert title in text, title
    for flight in flights:
        page = out / 'flights' / f'{flight.name}.html'
        assert page.stat().st_size > 100_000, page
        assert f'flights/{flight.name}.html' in html  # linked from the table
        assert 'fitted.yaml' in page.read_text(encoding='utf-8')  # with the fleet's fit


@needs_chromium
def test_the_fleet_page_opens_in_a_browser_and_its_links_lead_to_the_flights(fleet_out):
    out, flights, _ = fleet_out
    with opened(out / 'report.html') as (view, requests, problems):
        canvases = view.locator('canvas').count()
        links = view.locator('a[href^="flights/"]')
        hrefs = {links.nth(i).get_attribute('href') for i in range(links.count())}
        with view.expect_navigation():
            links.first.click()
        landed = view.url
    assert problems == []
    assert [url for url in requests if not url.startswith(out.as_uri())] == []
    assert canvases >= 4  # the four trend plots drew
    assert hrefs == {f'flights/{flight.name}.html' for flight in flights}
    assert landed.startswith((out / 'flights').as_uri()) and landed.endswith('.html')
