"""
The one-scan index of a text DataFlash log is DFReader_text's, for the types read.

On a real ArduCopter 3.1 log (with a type of no fields), on a synthetic ArduCopter 4 log
and on copies damaged in the ways logs are: the offsets, counts and formats of
:func:`text_index` equal pymavlink's ``DFReader_text`` ones for every type the reader
reads; where the scan does not vouch for a log it says None, and DFReader reads it.
"""

from pathlib import Path
import random

from pymavlink import DFReader
import pytest

from support.shared_logs import shared_log
from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.bags.synthetic import standard_segments
from uav_power_estimator.sources.logs import dataflash
from uav_power_estimator.sources.logs.dataflash import TYPES
from uav_power_estimator.sources.logs.synthetic import (
    dataflash_flight, DF_TYPES, write_dataflash_text)
from uav_power_estimator.sources.logs.text_index import text_index


def _same_as_dfreader(path: Path) -> int:
    index = text_index(path, TYPES)
    assert index is not None
    reader = DFReader.DFReader_text(str(path))
    for name in TYPES:
        assert index.offsets.get(name, []) == reader.offsets.get(name, []), name
        assert index.counts.get(name, 0) == reader.counts.get(name, 0), name
        mine, theirs = index.formats.get(name), reader.formats.get(name)
        assert (mine is None) == (theirs is None), name
        if mine is not None:
            assert (mine.columns, mine.format, mine.type) == \
                (theirs.columns, theirs.format, theirs.type), name
    assert index.data_map == reader.data_map[:]
    return sum(len(index.offsets.get(name, [])) for name in TYPES)


def _rows(repo_root: Path):
    model = build_power_model(load_config(repo_root / 'config' / 'dji_matrice100.yaml'))
    return dataflash_flight(model, standard_segments())


def _flight(repo_root: Path, tmp_path: Path) -> Path:
    return write_dataflash_text(tmp_path / 'flight.log', DF_TYPES, _rows(repo_root))


def test_a_real_arducopter_3_1_log_is_indexed_as_dfreader_indexes_it():
    assert _same_as_dfreader(shared_log('arducopter31_quad_cruise.log')) > 1000


def _damaged(source: Path, target: Path, damage) -> Path:
    random.seed(7)
    lines = source.read_bytes().split(b'\n')
    target.write_bytes(b'\n'.join(damage(lines)))
    return target


DAMAGES = {
    'crlf line ends': lambda lines: [line + b'\r' for line in lines],
    'cut lines': lambda lines: [line[:len(line) // 2] if random.random() < 0.05
                                and not line.startswith(b'FMT') else line for line in lines],
    'garbage fields': lambda lines: [line.replace(b', ', b', x', 1) if random.random() < 0.05
                                     else line for line in lines],
    'extra fields': lambda lines: [line + b', 7' if random.random() < 0.05 else line
                                   for line in lines],
    'longer names': lambda lines: [line.replace(b'XKF1,', b'XKF1X,', 1).replace(
        b'BAT,', b'BATX,', 1) if random.random() < 0.05 else line for line in lines],
    'blank lines': lambda lines: [line + b'\n' if random.random() < 0.05 else line
                                  for line in lines],
    'a type of no fields': lambda lines: lines[:2] + [b'FMT, 10, 3, STRT, , '] + lines[2:],
    'the end cut in a line': lambda lines: lines[:-1] + [b'BAT, 1'],
}


@pytest.mark.parametrize('damage', DAMAGES)
def test_a_damaged_text_log_is_indexed_as_dfreader_indexes_it(repo_root, tmp_path, damage):
    log = _damaged(_flight(repo_root, tmp_path), tmp_path / 'damaged.log', DAMAGES[damage])
    assert _same_as_dfreader(log) > 1000


def test_a_clean_synthetic_log_is_indexed_as_dfreader_indexes_it(repo_root, tmp_path):
    assert _same_as_dfreader(_flight(repo_root, tmp_path)) == len(_rows(repo_root))


@pytest.mark.parametrize('damage', [
    lambda lines: lines[:3] + [b'BAT, 1, \xe9'] + lines[3:],  # not ASCII
    lambda lines: [line.replace(b', QBfffB, ', b', QBfffB,', 1) for line in lines],
    lambda lines: [line.replace(b'FMT, 65,', b'FMT, x65,', 1) for line in lines],
])
def test_a_log_the_scan_does_not_vouch_for_goes_to_dfreader(repo_root, tmp_path, damage):
    log = _damaged(_flight(repo_root, tmp_path), tmp_path / 'odd.log', damage)
    assert text_index(log, TYPES) is None
    assert text_index(tmp_path / 'absent.log', TYPES) is None


@pytest.mark.parametrize('source', ['synthetic', 'ArduCopter 3.1'])
def test_replay_writes_the_same_csv_through_the_scan_and_through_dfreader(
        repo_root, tmp_path, monkeypatch, source):
    log = (_flight(repo_root, tmp_path) if source == 'synthetic'
           else shared_log('arducopter31_quad_cruise.log'))
    config = load_config(repo_root / 'config' / 'dji_matrice100.yaml')
    scanned = replay_bag(log, config, tmp_path / 'scan.csv')
    monkeypatch.setattr(dataflash, 'text_index', lambda path, names: None)
    read = replay_bag(log, config, tmp_path / 'dfreader.csv')
    assert scanned.rows == read.rows > 100
    assert (tmp_path / 'scan.csv').read_bytes() == (tmp_path / 'dfreader.csv').read_bytes()
