"""Outputs that appear whole or not at all, and never over an input (core/atomic.py)."""

import os
from pathlib import Path
import threading

import pytest

from uav_power_estimator.core.atomic import (
    all_or_nothing, atomic_output, check_distinct, output_folder, output_target,
    publish_folder)
from uav_power_estimator.core.errors import OutputError


def _leftovers(folder: Path):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith('.tmp'))


def test_a_file_appears_whole_when_the_block_succeeds(tmp_path):
    target = tmp_path / 'out.csv'
    with atomic_output(target) as stream:
        stream.write('a,b\n')
        assert not target.exists()
    assert target.read_text() == 'a,b\n'
    assert oct(target.stat().st_mode & 0o777) == oct(0o644)
    assert not _leftovers(tmp_path)


def test_a_failed_block_leaves_the_old_file_untouched_and_no_temporary(tmp_path):
    target = tmp_path / 'out.csv'
    target.write_text('old')
    with pytest.raises(RuntimeError):
        with atomic_output(target) as stream:
            stream.write('new, half')
            raise RuntimeError('cut off')
    assert target.read_text() == 'old'
    assert not _leftovers(tmp_path)


def test_a_symlink_is_followed_and_replaced_at_its_target(tmp_path):
    real = tmp_path / 'real.txt'
    real.write_text('old')
    link = tmp_path / 'link.txt'
    link.symlink_to(real)
    with atomic_output(link) as stream:
        stream.write('new')
    assert link.is_symlink() and real.read_text() == 'new'


def test_a_fifo_is_written_directly_once_complete(tmp_path):
    fifo = tmp_path / 'pipe'
    os.mkfifo(fifo)
    assert output_target(fifo) == (fifo, True)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    with atomic_output(fifo) as stream:
        stream.write('through the pipe')
    reader.join(10.0)
    assert got == ['through the pipe']


def test_folders_and_missing_parents_are_refused_in_one_line_naming_the_option(tmp_path):
    with pytest.raises(OutputError, match=r'^--csv .*: is a folder, expected a file$'):
        output_target(tmp_path, option='--csv')
    with pytest.raises(OutputError, match='folder does not exist'):
        output_target(tmp_path / 'no' / 'file.csv', option='--csv')


def test_all_or_nothing_publishes_every_output_together_or_none(tmp_path):
    first, second = tmp_path / 'a.json', tmp_path / 'b.csv'
    with pytest.raises(KeyboardInterrupt):
        with all_or_nothing():
            with atomic_output(first) as stream:
                stream.write('{}')
            folder = output_folder(tmp_path / 'new' / 'plots')
            assert folder.is_dir()
            raise KeyboardInterrupt
    assert not first.exists() and not (tmp_path / 'new').exists()
    assert not _leftovers(tmp_path)
    with all_or_nothing():
        with atomic_output(first) as stream:
            stream.write('{}')
        with atomic_output(second) as stream:
            stream.write('x\n')
        assert not first.exists()  # staged until the block ends
    assert first.read_text() == '{}' and second.read_text() == 'x\n'


def test_a_block_inside_another_is_part_of_it(tmp_path):
    # replay's own block inside the command's: a check after it fails, so nothing appears.
    inner = tmp_path / 'inner.csv'
    with pytest.raises(RuntimeError):
        with all_or_nothing():
            with all_or_nothing():
                with atomic_output(inner) as stream:
                    stream.write('a\n')
            assert not inner.exists()  # not yet: the outer block has not ended
            raise RuntimeError('no row')
    assert not inner.exists() and not _leftovers(tmp_path)
    with all_or_nothing():
        with all_or_nothing():
            with atomic_output(inner) as stream:
                stream.write('b\n')
    assert inner.read_text() == 'b\n'


def test_a_folder_is_published_by_rename_and_never_over_an_existing_one(tmp_path):
    work = tmp_path / 'work'
    (work / 'bag').mkdir(parents=True)
    (work / 'bag' / 'metadata.yaml').write_text('m')
    publish_folder(work / 'bag', tmp_path / 'bag', cleanup=work)
    assert (tmp_path / 'bag' / 'metadata.yaml').read_text() == 'm' and not work.exists()
    (work / 'bag').mkdir(parents=True)
    with pytest.raises(OutputError, match='already exists'):
        publish_folder(work / 'bag', tmp_path / 'bag', cleanup=work)
    assert not work.exists()


def test_check_distinct_refuses_an_output_over_an_input_inside_a_bag_or_twice(tmp_path):
    bag = tmp_path / 'bag'
    bag.mkdir()
    params = tmp_path / 'p.yaml'
    params.write_text('x')
    link = tmp_path / 'link.yaml'
    link.symlink_to(params)
    inputs = [('BAG', bag), ('--params', params)]
    check_distinct(inputs, [('--csv', tmp_path / 'out.csv'), ('--json', '-')])
    with pytest.raises(OutputError, match=r'^--csv .*link.yaml would overwrite the input '
                                          r'--params'):
        check_distinct(inputs, [('--csv', link)])
    with pytest.raises(OutputError, match='would overwrite the input BAG'):
        check_distinct(inputs, [('--csv', bag / 'x.csv')])
    with pytest.raises(OutputError, match='are the same output'):
        check_distinct(inputs, [('--csv', tmp_path / 'o.csv'), ('--json', tmp_path / 'o.csv')])
    with pytest.raises(OutputError, match='standard output is already --csv'):
        check_distinct(inputs, [('--csv', '-'), ('--json', '-')])
    with pytest.raises(OutputError, match='are the same output'):
        check_distinct(inputs, [('--csv', tmp_path / 'out' / 'a.csv')],
                       folders=[('--bag-out', tmp_path / 'out')])


def test_an_interrupt_just_after_the_scratch_is_made_removes_it(tmp_path, monkeypatch):
    # A Ctrl-C or a SIGTERM (SystemExit in the CLI) that lands the moment the scratch file
    # exists: with tempfile.mkstemp it landed before the try that removes it, and the
    # scratch stayed behind.
    made = []
    real_open = os.open

    def open_then_interrupted(path, flags, mode=0o777, **kwargs):
        handle = real_open(path, flags, mode, **kwargs)
        if flags & os.O_CREAT and Path(path).parent == tmp_path:
            made.append(path)
            os.close(handle)
            raise KeyboardInterrupt
        return handle
    monkeypatch.setattr(os, 'open', open_then_interrupted)
    with pytest.raises(KeyboardInterrupt):
        with atomic_output(tmp_path / 'out.csv') as stream:
            stream.write('never')
    assert made and list(tmp_path.iterdir()) == []
