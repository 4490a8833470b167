"""
The compiled core gives replay's CSV byte for byte as its Python sources give it.

``uav-power replay`` run twice on the same inputs, once as built (the per-message modules
compiled, :mod:`uav_power_estimator.core.compiled`) and once with
``UAV_POWER_INTERPRETED=1`` (every one of them from its source): on a real flight of the
sample with its plan, on the same flight from the unfitted base file, and on the shipped
PX4 ULog. Where the core here is not compiled, there is nothing to compare, and the test
says so.
"""

import os
import subprocess
import sys

import pytest

from uav_power_estimator.core import compiled

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(compiled.WHY_INTERPRETED != '', reason=(
        f'the core runs from its sources here ({compiled.WHY_INTERPRETED}); '
        '`make test` compiles it first')),
]


def _replay(args, csv, *, interpreted):
    env = {k: v for k, v in os.environ.items() if k != compiled.INTERPRETED_VARIABLE}
    if interpreted:
        env[compiled.INTERPRETED_VARIABLE] = '1'
    code = ('import sys; from uav_power_estimator.cli.main import main; '
            'from uav_power_estimator.core import compiled; '
            'code = main(sys.argv[1:]); print(compiled.form(), file=sys.stderr); '
            'sys.exit(code)')
    done = subprocess.run([sys.executable, '-c', code, 'replay', *args, '--csv', str(csv)],
                          capture_output=True, text=True, env=env, check=True)
    return done.stderr.strip().splitlines()[-1], csv.read_bytes()


@pytest.mark.parametrize('case', ['flight_060 with its plan', 'flight_020 base file',
                                  'PX4 ULog'])
def test_replay_writes_the_same_csv_compiled_and_from_the_sources(repo_root, tmp_path, case):
    sample = repo_root / 'data' / 'sample'
    args = {
        'flight_060 with its plan': [str(sample / 'flight_060'), '--params',
                                     str(repo_root / 'config' / 'dji_matrice100.yaml'),
                                     '--mission', str(sample / 'flight_060.plan')],
        'flight_020 base file': [str(sample / 'flight_020'), '--params',
                                 str(repo_root / 'config' / 'dji_matrice100_base.yaml')],
        'PX4 ULog': [str(repo_root / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg'),
                     '--params', str(repo_root / 'config' / 'dji_matrice100.yaml')],
    }[case]
    form, built = _replay(args, tmp_path / 'compiled.csv', interpreted=False)
    assert form == 'compiled'
    form, sources = _replay(args, tmp_path / 'sources.csv', interpreted=True)
    assert form == f'interpreted ({compiled.INTERPRETED_VARIABLE} is set)'
    assert built.count(b'\n') > 20
    assert built == sources
