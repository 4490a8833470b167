"""``uav-power curve`` and ``uav-power study`` as a user runs them (subprocesses)."""

import csv
import subprocess

import numpy as np
import pytest

from uav_power_estimator.core.gong import total_power

PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


def _run(cmd, *args, cwd=None):
    return subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


@pytest.fixture()
def table1_path(repo_root):
    return repo_root / 'config' / 'paper_table1.yaml'


def _rows(path):
    with open(path, newline='', encoding='utf-8') as stream:
        return list(csv.reader(stream))


def test_forward_curve_csv_and_plot(uav_power_cmd, table1_path, table1, tmp_path):
    out, plot = tmp_path / 'forward.csv', tmp_path / 'forward.png'
    result = _run(uav_power_cmd, 'curve', '--params', table1_path, '--regime', 'forward',
                  '--speeds', '0:15:0.5', '--rotors', '4,8', '--csv', out, '--plot', plot)
    assert result.returncode == 0, result.stderr
    rows = _rows(out)
    assert rows[0] == ['rotors', 'speed_mps', 'horizontal_speed_mps', 'vertical_speed_mps',
                       'power_w', 'energy_per_metre_j', 'valid']
    body = rows[1:]
    assert len(body) == 2 * 31
    assert body[0][:4] == ['4', '0.0', '0.0', '0.0'] and body[0][5] == ''
    for row in body:
        n, speed, power = int(row[0]), float(row[1]), float(row[4])
        expected = float(total_power(table1.airframe.with_rotors(n), speed, 0.0,
                                     variant='paper'))
        assert power == pytest.approx(expected, rel=1e-12)
        if speed > 0:
            assert float(row[5]) == pytest.approx(power / speed, rel=1e-12)
        assert row[6] == 'true'
    assert plot.read_bytes()[:8] == PNG_MAGIC


def test_mixed_regime_direction_and_ratio(uav_power_cmd, table1_path, tmp_path):
    out = tmp_path / 'fd.csv'
    result = _run(uav_power_cmd, 'curve', '--params', table1_path, '--regime',
                  'forward-descent', '--speeds', '1:3:1', '--ratio', '4', '--csv', out)
    assert result.returncode == 0, result.stderr
    for row in _rows(out)[1:]:
        speed, horizontal, vertical = map(float, row[1:4])
        assert vertical < 0
        assert horizontal / -vertical == pytest.approx(4.0)
        assert np.hypot(horizontal, vertical) == pytest.approx(speed)


def test_invalid_descent_rows(uav_power_cmd, table1_path, tmp_path):
    out = tmp_path / 'descent.csv'
    result = _run(uav_power_cmd, 'curve', '--params', table1_path, '--regime', 'descent',
                  '--speeds', '2.6:3:0.2', '--rotors', '12', '--csv', out)
    assert result.returncode == 0, result.stderr
    rows = _rows(out)[1:]
    assert [row[6] for row in rows] == ['true', 'false', 'false']
    assert rows[1][4] == '' and rows[1][5] == ''
    assert 'outside the model' in result.stdout


def test_hover_needs_no_speeds(uav_power_cmd, table1_path, tmp_path):
    out = tmp_path / 'hover.csv'
    result = _run(uav_power_cmd, 'curve', '--params', table1_path, '--regime', 'hover',
                  '--rotors', '4,6', '--csv', out)
    assert result.returncode == 0, result.stderr
    rows = _rows(out)[1:]
    assert [row[0] for row in rows] == ['4', '6'] and rows[0][1] == '0.0'


@pytest.mark.parametrize('args, message', [
    (['--regime', 'sideways', '--speeds', '0:1:1'], "--regime 'sideways'"),
    (['--regime', 'forward', '--speeds', '5:1:1'], 'START must not exceed STOP'),
    (['--regime', 'forward', '--speeds', '0:5:0'], 'STEP must be > 0'),
    (['--regime', 'forward', '--speeds', '0:5:-1'], 'STEP must be > 0'),
    (['--regime', 'forward', '--speeds', 'a:b'], 'expected START:STOP:STEP'),
    (['--regime', 'forward'], '--speeds is required'),
    (['--regime', 'forward', '--speeds', '0:1:1', '--rotors', 'four'], 'expected integers'),
    (['--regime', 'forward-ascent', '--speeds', '0:1:1', '--ratio', '-2'], '--ratio'),
    (['--regime', 'forward', '--speeds', '0:1:1', '--param', 'airframe.rotors=0'],
     'airframe.rotors must be >= 1'),
    (['--regime', 'forward', '--speeds', '0:1:1', '--param', 'airframe.wings=2'],
     'unknown parameter airframe.wings'),
    (['--speeds', '0:1:1'], 'the following arguments are required: --regime'),
])
def test_bad_arguments(uav_power_cmd, table1_path, tmp_path, args, message):
    out = tmp_path / 'out.csv'
    result = _run(uav_power_cmd, 'curve', '--params', table1_path, *args, '--csv', out)
    assert result.returncode == 2
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert 'Traceback' not in result.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_unreadable_params_file(uav_power_cmd, tmp_path):
    out = tmp_path / 'out.csv'
    result = _run(uav_power_cmd, 'curve', '--params', tmp_path / 'nope.yaml', '--regime',
                  'forward', '--speeds', '0:1:1', '--csv', out)
    assert result.returncode == 2
    assert 'nope.yaml: cannot read parameter file' in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_missing_output_folder(uav_power_cmd, table1_path, tmp_path):
    result = _run(uav_power_cmd, 'curve', '--params', table1_path, '--regime', 'forward',
                  '--speeds', '0:1:1', '--csv', tmp_path / 'no' / 'out.csv')
    assert result.returncode == 2 and 'folder does not exist' in result.stderr


def test_failed_run_keeps_the_previous_output(uav_power_cmd, table1_path, tmp_path):
    out = tmp_path / 'out.csv'
    out.write_text('previous\n', encoding='utf-8')
    result = _run(uav_power_cmd, 'curve', '--params', table1_path, '--regime', 'forward',
                  '--speeds', '0:1:1', '--param', 'airframe.rotors=-2', '--csv', out)
    assert result.returncode == 2
    assert out.read_text(encoding='utf-8') == 'previous\n'
    assert [p.name for p in tmp_path.iterdir()] == ['out.csv']


def test_study_writes_every_figure(uav_power_cmd, table1_path, tmp_path):
    result = _run(uav_power_cmd, 'study', '--params', table1_path, '--out', tmp_path / 's')
    assert result.returncode == 0, result.stderr
    names = sorted(p.name for p in (tmp_path / 's').iterdir())
    regimes = ['ascent', 'descent', 'forward', 'forward-ascent', 'forward-descent']
    expected = sorted([f'{r}.csv' for r in regimes] + [f'{r}.png' for r in regimes]
                      + [f'fig8_{r}.png' for r in regimes])
    assert names == expected
    assert 'forward: max endurance' in result.stdout
    assert '2.5 m/s    332.6    295.7    277.8    268.7    264.5' in result.stdout
