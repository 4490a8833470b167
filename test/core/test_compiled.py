"""
The compiled form of the per-message modules is used only when built from the sources there.

:func:`why_interpreted` on a copy of the core's sources, with stand-ins for the compiled
files: trusted with its manifest, and not after any change. Then the real thing, where the
core here is compiled: a copy of the package imports its compiled modules, and after one
source is edited, every one of them from its source.
"""

import json
import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

from uav_power_estimator.core import compiled
from uav_power_estimator.core.compiled import (
    COMPILED, GROUP, INTERPRETED_VARIABLE, MANIFEST, source_hashes, why_interpreted)

CORE = Path(compiled.__file__).resolve().parent
SUFFIX = '.cpython-311-x86_64-linux-gnu.so'


def _stand_in(tmp_path: Path) -> Path:
    folder = tmp_path / 'core'
    shutil.copytree(CORE, folder, ignore=shutil.ignore_patterns('__pycache__', '*.so',
                                                                MANIFEST))
    for name in (*COMPILED, f'{GROUP}__mypyc'):
        (folder / f'{name}{SUFFIX}').write_bytes(b'')
    (folder / MANIFEST).write_text(json.dumps({'sources': source_hashes(folder)}))
    return folder


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='the stand-ins are '
                    "named for CPython 3.11's Linux extension suffix")
def test_the_compiled_form_is_trusted_only_with_every_source_as_compiled(tmp_path):
    folder = _stand_in(tmp_path)
    assert why_interpreted(folder, environ={}) == ''
    assert why_interpreted(folder, environ={INTERPRETED_VARIABLE: '0'}) == ''
    assert why_interpreted(folder, environ={INTERPRETED_VARIABLE: '1'}) == \
        f'{INTERPRETED_VARIABLE} is set'
    # A source the compiled code imports, not itself compiled, counts too.
    samples = folder / 'samples.py'
    text = samples.read_text()
    samples.write_text(text + '# edited\n')
    assert why_interpreted(folder, environ={}) == 'samples.py changed since it was compiled'
    samples.write_text(text)
    assert why_interpreted(folder, environ={}) == ''
    (folder / 'mission' / 'new_module.py').write_text('')
    assert why_interpreted(folder, environ={}) == \
        'mission/new_module.py changed since it was compiled'
    (folder / 'mission' / 'new_module.py').unlink()
    (folder / f'estimator{SUFFIX}').unlink()
    assert why_interpreted(folder, environ={}) == 'no compiled estimator'
    (folder / f'estimator{SUFFIX}').write_bytes(b'')
    for broken in ('{', '[]', '{"sources": 3}'):
        (folder / MANIFEST).write_text(broken)
        assert why_interpreted(folder, environ={}) == 'not compiled'
    (folder / MANIFEST).unlink()
    assert why_interpreted(folder, environ={}) == 'not compiled'


def _forms(root: Path) -> str:
    """Import every compiled module from a copy of the package; return their files."""
    code = ('import importlib; from uav_power_estimator.core import compiled; '
            f'names = {list(COMPILED)!r}; '
            'files = [importlib.import_module("uav_power_estimator.core." + n).__file__ '
            'for n in names]; print(compiled.form()); '
            'print(sorted({f.rsplit(".", 1)[-1] for f in files}))')
    env = {k: v for k, v in os.environ.items() if k != INTERPRETED_VARIABLE}
    env['PYTHONPATH'] = str(root)
    return subprocess.run([sys.executable, '-c', code], check=True, capture_output=True,
                          text=True, env=env, cwd=root).stdout


@pytest.mark.slow
@pytest.mark.skipif(compiled.WHY_INTERPRETED != '',
                    reason=f'the core runs from its sources here ({compiled.WHY_INTERPRETED}); '
                    '`make test` compiles it first')
def test_a_copy_imports_compiled_and_after_an_edit_every_module_from_its_source(tmp_path):
    package = tmp_path / 'uav_power_estimator'
    shutil.copytree(CORE.parent, package, ignore=shutil.ignore_patterns('__pycache__'))
    assert _forms(tmp_path) == "compiled\n['so']\n"
    learning = package / 'core' / 'learning.py'
    learning.write_text(learning.read_text() + '# edited\n')
    assert _forms(tmp_path) == \
        "interpreted (learning.py changed since it was compiled)\n['py']\n"


@pytest.mark.slow
def test_a_build_that_cannot_compile_leaves_the_package_pure_python(repo_root, tmp_path):
    # As on a stock ROS 2 machine with mypyc but no working C compiler: a warning, exit 0,
    # no manifest, and the copy runs from its sources.
    for name in ('setup.py', 'setup.cfg'):
        shutil.copy(repo_root / name, tmp_path / name)
    shutil.copytree(repo_root / 'uav_power_estimator', tmp_path / 'uav_power_estimator',
                    ignore=shutil.ignore_patterns('__pycache__', '*.so', MANIFEST))
    env = {k: v for k, v in os.environ.items()
           if k not in (INTERPRETED_VARIABLE, 'UAV_POWER_REQUIRE_COMPILED')}
    done = subprocess.run([sys.executable, 'setup.py', 'build_ext', '--inplace'],
                          cwd=tmp_path, env=dict(env, CC='/bin/false'), capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    assert 'warning: uav_power_estimator stays pure Python: compiling failed' in done.stdout
    assert not (tmp_path / 'uav_power_estimator' / 'core' / MANIFEST).exists()
    assert _forms(tmp_path) == "interpreted (not compiled)\n['py']\n"
