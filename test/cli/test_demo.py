"""`uav-power demo`: the sample played into the live node over DDS."""

import subprocess

import pytest


@pytest.mark.ros
@pytest.mark.slow
def test_demo_plays_the_sample_into_the_live_node(repo_root, uav_power_cmd):
    done = subprocess.run([*uav_power_cmd, 'demo', '--bag',
                           str(repo_root / 'data' / 'sample' / 'flight_110'), '--params',
                           str(repo_root / 'config' / 'dji_matrice100.yaml'), '--rate', '20',
                           '--seconds', '3'], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert 'DDS: shared memory, localhost' in done.stdout
    summary = done.stdout.strip().splitlines()[-1]
    published = int(summary.split('published ')[1].split(' ')[0])
    assert published > 50, summary
    bad = subprocess.run([*uav_power_cmd, 'demo', '--bag', str(repo_root / 'nope'), '--params',
                          str(repo_root / 'config' / 'dji_matrice100.yaml')],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
