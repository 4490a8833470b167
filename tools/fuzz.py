#!/usr/bin/env python3
"""
Fuzz every command with damaged bags and parameter files; count the outcomes.

Damaged bags (bytes flipped, zeroed or cut, metadata.yaml broken) go through ``replay``
(with ``--bag-out``), ``fit``, ``play`` and ``fleet`` (beside the intact sample); damaged
parameter files (bytes flipped, lines cut or repeated, hostile values: huge integers,
aliases and alias bombs, NaN, typos) go through ``curve``, ``study``, ``replay`` and the
``power_estimator`` node, and, as the learned file a flight starts from
(``learning.initial_file``), through ``replay`` and the node; damaged
mission plans (a QGroundControl plan with a survey, values replaced by hostile ones, bytes
flipped or cut) go through ``plan`` and ``replay --mission``; and a fixed set of special
inputs (:func:`special_runs`: FIFOs, flights with no usable row, waypoint files by
content, a wrong plot suffix, absurd ``--jobs``, a full disk) goes through the commands
that take them. (``demo`` and
``import-cmu`` are not fuzzed here: the demo plays the sample into the node, and
import-cmu reads the CMU data set, which this script does not damage.) Every run is a whole
process with a time limit. It prints, per command, how many runs ended

- ``ok``: exit code 0;
- ``error``: exit code 2 with one error line and no traceback;
- ``listed`` (``fleet`` only): exit code 1, the damaged flight listed, its path named
  once (``failed: PATH: ...``, or a file in it), the intact one reported, every output
  written;
- ``traceback``: a Python traceback on stderr;
- ``other``: any other exit code, or output that is not one error line;
- ``hang``: still running at the time limit (killed);

and how many inputs were modified (SHA-256 of every input before and after). The goal is
zero tracebacks, zero hangs, zero other and zero inputs modified; the exit code is 1
otherwise. DDS stays on this machine (the network rule's variables are set below).

Usage: python tools/fuzz.py [--bags N] [--params N] [--plans N] [--seed S]
       [--timeout S]
"""

import argparse
import collections
import hashlib
import math
import os
from pathlib import Path
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, Sequence, Tuple

os.environ['FASTDDS_BUILTIN_TRANSPORTS'] = 'SHM'
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(96 + os.getpid() % 3))  # outside the suite's

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SAMPLE = ROOT / 'data' / 'sample' / 'flight_110'
FITTED = ROOT / 'config' / 'dji_matrice100.yaml'
BASE = ROOT / 'config' / 'dji_matrice100_base.yaml'
TABLE1 = ROOT / 'config' / 'paper_table1.yaml'
PLAN = ROOT / 'test' / 'data' / 'survey.plan'

HOSTILE_VALUES = ['9' * 400, '-' + '9' * 30, '.nan', '-.inf', '1:00', '0x4', '~', '[1, 2]',
                  '{a: 1}', '"4"', 'yes', '1e400', '*alias', '&anchor 4', "'", '? x']


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    for item in sorted(path.rglob('*')) if path.is_dir() else [path]:
        if item.is_file():
            h.update(str(item.relative_to(path.parent)).encode())
            h.update(item.read_bytes())
    return h.hexdigest()


def _classify(code: int, stderr: str) -> str:
    if 'Traceback' in stderr:
        return 'traceback'
    if code == 0:
        return 'ok'
    errors = [line for line in stderr.splitlines() if 'error' in line]
    if code == 2 and len(errors) == 1 and stderr.strip().splitlines()[-1] == errors[0]:
        return 'error'
    return 'other'


#: What ``uav-power fleet`` writes in its output folder.
FLEET_OUTPUTS = ('fitted.yaml', 'fit_report.json', 'flights.csv', 'flights.parquet', 'plots')


def _run(command: Sequence[str], timeout: float, *, failed: Path = None,
         out: Path = None, file_limit: int = 0) -> Tuple[str, str]:
    """
    Run a command; return (outcome, last stderr line).

    :param failed: the flight a ``fleet`` run may list as failed (exit code 1, ``listed``)
        when it writes every output into ``out``.
    :param file_limit: the largest file the command may write, bytes (0: no limit; a
        limit stands in for a full disk).
    """
    def limit() -> None:
        import resource
        resource.setrlimit(resource.RLIMIT_FSIZE, (file_limit, file_limit))
    process = subprocess.Popen([str(c) for c in command], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True, errors='replace',
                               preexec_fn=limit if file_limit else None)
    try:
        _out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.communicate()
        return 'hang', ''
    lines = err.strip().splitlines()
    last = lines[-1] if lines else ''
    if failed is not None and out is not None and process.returncode == 1 \
            and 'Traceback' not in err:
        listed = [line for line in lines if line.startswith('failed: ')]
        if len(listed) == 1 and listed[0].startswith(f'failed: {failed}') \
                and listed[0].count(str(failed)) == 1 \
                and all((out / name).exists() for name in FLEET_OUTPUTS):
            return 'listed', listed[0]
        return 'other', listed[0] if listed else last
    return _classify(process.returncode, err), last


def _run_node(params: Path, timeout: float, *extra: str) -> Tuple[str, str]:
    """
    Start the node; it must exit 2 with one line, or start and stop cleanly on SIGINT.

    :param extra: more ``--ros-args`` (``-p name:=value``).
    """
    with tempfile.TemporaryFile('w+') as log:
        process = subprocess.Popen([str(BIN / 'power_estimator'), '--ros-args',
                                    '--params-file', str(params), *extra],
                                   stdout=subprocess.DEVNULL, stderr=log, text=True)
        deadline = time.monotonic() + timeout
        started = False
        while time.monotonic() < deadline and process.poll() is None:
            log.seek(0)
            if 'estimating with' in log.read():
                started = True
                break
            time.sleep(0.05)
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
                return 'hang', ''
        log.seek(0)
        err = log.read()
    if started and process.returncode == 0 and 'Traceback' not in err:
        return 'ok', ''
    lines = err.strip().splitlines()
    return _classify(process.returncode, err), lines[-1] if lines else ''


def damage_bag(source: Path, target: Path, rng: random.Random) -> str:
    """Copy a bag and damage it; return how."""
    shutil.copytree(source, target)
    data_file = next(p for p in target.iterdir() if p.suffix in ('.mcap', '.db3'))
    how = rng.choice(['flip', 'zero', 'truncate', 'metadata'])
    if how == 'metadata':
        meta = target / 'metadata.yaml'
        text = bytearray(meta.read_bytes())
        choice = rng.choice(['binary', 'list', 'cut', 'flip'])
        if choice == 'binary':
            text = bytearray(b'\xff\xfe') + text
        elif choice == 'list':
            text = bytearray(b'- 1\n- 2\n')
        elif choice == 'cut':
            text = text[:rng.randrange(len(text))]
        else:
            for _ in range(rng.randint(1, 10)):
                text[rng.randrange(len(text))] = rng.randrange(256)
        meta.write_bytes(bytes(text))
        return f'metadata-{choice}'
    data = bytearray(data_file.read_bytes())
    if how == 'flip':
        for _ in range(rng.randint(1, 40)):
            data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
    elif how == 'zero':
        start = rng.randrange(len(data))
        data[start:start + rng.randint(1, 4096)] = bytes(min(4096, len(data) - start))
    else:
        data = data[:rng.randrange(len(data))]
    data_file.write_bytes(bytes(data))
    return how


def damage_params(source: Path, target: Path, rng: random.Random) -> str:
    """Write a damaged copy of a parameter file; return how."""
    lines = source.read_text(encoding='utf-8').splitlines()
    how = rng.choice(['value', 'value', 'flip', 'cut', 'repeat', 'typo', 'bomb'])
    if how == 'value':
        candidates = [i for i, line in enumerate(lines)
                      if ':' in line and not line.strip().startswith('#')
                      and not line.rstrip().endswith(':')]
        i = rng.choice(candidates)
        key = lines[i].split(':', 1)[0]
        lines[i] = f'{key}: {rng.choice(HOSTILE_VALUES)}'
        text = '\n'.join(lines) + '\n'
    elif how == 'flip':
        data = bytearray('\n'.join(lines).encode())
        for _ in range(rng.randint(1, 10)):
            data[rng.randrange(len(data))] = rng.randrange(256)
        target.write_bytes(bytes(data))
        return how
    elif how == 'cut':
        text = '\n'.join(lines[:rng.randrange(len(lines))]) + '\n'
    elif how == 'repeat':
        i = rng.randrange(len(lines))
        text = '\n'.join(lines[:i + 1] + lines[i:]) + '\n'
    elif how == 'typo':
        candidates = [i for i, line in enumerate(lines)
                      if ':' in line and not line.strip().startswith('#')]
        i = rng.choice(candidates)
        key, _, rest = lines[i].partition(':')
        cut = rng.randrange(len(key.strip()))
        stripped = key.strip()
        lines[i] = key[:len(key) - len(stripped)] + stripped[:cut] + stripped[cut + 1:] + \
            ':' + rest
        text = '\n'.join(lines) + '\n'
    else:
        text = '\n'.join(lines) + '\n    bomb0: &b0 ["lol", "lol", "lol", "lol"]\n' + ''.join(
            f'    bomb{k}: &b{k} [*b{k - 1}, *b{k - 1}, *b{k - 1}, *b{k - 1}]\n'
            for k in range(1, 30))
    target.write_text(text, encoding='utf-8')
    return how


#: Values a damaged plan puts where a plan's value was.
HOSTILE_JSON = (None, 'x', -1, 0, 1e308, -1e308, 'NaN', [], {}, True, 2 ** 70, 1e-300,
                [1, 2], 99999, -0.0)


def damage_plan(source: Path, target: Path, rng: random.Random) -> str:
    """Write a damaged copy of a QGroundControl plan; return how."""
    import json
    text = source.read_text(encoding='utf-8')
    how = rng.choice(['value', 'value', 'value', 'flip', 'cut'])
    if how == 'flip':
        data = bytearray(text.encode())
        for _ in range(rng.randint(1, 10)):
            data[rng.randrange(len(data))] = rng.randrange(256)
        target.write_bytes(bytes(data))
        return how
    if how == 'cut':
        target.write_text(text[:rng.randrange(len(text))], encoding='utf-8')
        return how
    document = json.loads(text)
    places = []

    def walk(node, path):
        places.append(path)
        children = (node.items() if isinstance(node, dict)
                    else enumerate(node) if isinstance(node, list) else ())
        for key, child in children:
            walk(child, path + (key,))
    walk(document, ())
    for _ in range(rng.randint(1, 3)):
        path = rng.choice(places[1:])
        node = document
        try:
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = rng.choice(HOSTILE_JSON)
        except (KeyError, IndexError, TypeError):
            continue
    target.write_text(json.dumps(document).replace('"NaN"', 'NaN'), encoding='utf-8')
    return how


def special_runs(work: Path, uav: str) -> Dict[str, Tuple[List[object], int]]:
    """
    Return the fixed hostile cases of the second hardening round: (command, file limit).

    FIFOs given as each input, flights that give no usable row, waypoint files by
    content, outputs of the wrong kind, absurd worker counts, schedulers no one can
    reach, an output inside an input, an endless hold and a full disk.
    """
    from uav_power_estimator.sources.bags.writer import (
        battery_state, twist_stamped, write_messages)
    for name in ('fifo.mcap', 'fifo.yaml', 'fifo.plan', 'fifo.ulg'):
        os.mkfifo(work / name)
    for name, stamp, voltage in (('zero_stamps', 0.0, 22.0), ('nan_voltage', None, math.nan)):
        messages = []
        for i in range(50):
            t = 1.0 + 0.1 * i
            messages.append(('/mavros/local_position/velocity_local',
                             'geometry_msgs/msg/TwistStamped', int(t * 1e9),
                             twist_stamped(t if stamp is None else stamp, 1.0, 0.0, 0.0)))
            messages.append(('/mavros/battery', 'sensor_msgs/msg/BatteryState',
                             int(t * 1e9) + 1, battery_state(t, voltage, -10.0)))
        write_messages(work / name, messages)
    csv = 'east_m,north_m,up_m,speed_mps\n0,0,30,5\n100,0,30,5\n'
    (work / 'bom_points').write_text('\ufeff' + csv, encoding='utf-8')
    (work / 'hold_inf.csv').write_text('east_m,north_m,up_m,speed_mps,hold_s\n'
                                       '0,0,30,5,inf\n100,0,30,5,0\n')
    (work / 'flow.txt').write_text('{waypoints: [{east_m: 0, north_m: 0, up_m: 30, '
                                   'speed_mps: 5}]}\n')
    plan = ['plan', PLAN, '--params', FITTED]
    return {
        'fifo flight': ([uav, 'replay', work / 'fifo.mcap', '--params', FITTED, '--csv',
                         work / 's1.csv'], 0),
        'fifo log': ([uav, 'replay', work / 'fifo.ulg', '--params', FITTED, '--csv',
                      work / 's2.csv'], 0),
        'fifo params': ([uav, 'replay', SAMPLE, '--params', work / 'fifo.yaml', '--csv',
                         work / 's3.csv'], 0),
        'fifo plan': ([uav, 'plan', work / 'fifo.plan', '--params', FITTED], 0),
        'zero stamps': ([uav, 'replay', work / 'zero_stamps', '--params', FITTED, '--csv',
                         work / 's4.csv'], 0),
        'nan voltages': ([uav, 'replay', work / 'nan_voltage', '--params', FITTED, '--csv',
                          work / 's5.csv', '--bag-out', work / 's5_bag'], 0),
        'csv, no suffix': ([uav, 'plan', work / 'bom_points', '--params', FITTED], 0),
        'flow yaml': ([uav, 'plan', work / 'flow.txt', '--params', FITTED], 0),
        'plot .xyz': ([uav, *plan, '--json', work / 's6.json', '--plot', work / 's6.xyz'], 0),
        'flown missing': ([uav, *plan, '--json', work / 's7.json', '--flown',
                           work / 'missing'], 0),
        'jobs 10^30': ([uav, 'fleet', SAMPLE, '--params', BASE, '--out', work / 's8',
                        '--jobs', '1' + '0' * 30], 0),
        'scheduler ftp': ([uav, 'fleet', SAMPLE, '--params', BASE, '--out', work / 's11',
                           '--scheduler', 'ftp://127.0.0.1:1'], 0),
        'scheduler no port': ([uav, 'fleet', SAMPLE, '--params', BASE, '--out', work / 's12',
                               '--scheduler', 'tcp://127.0.0.1'], 0),
        'scheduler port 99999': ([uav, 'fleet', SAMPLE, '--params', BASE, '--out',
                                  work / 's13', '--scheduler', '127.0.0.1:99999'], 0),
        'fleet out in input': ([uav, 'fleet', SAMPLE, '--params', BASE, '--out',
                                SAMPLE / 'report'], 0),
        'hold infinity': ([uav, 'plan', work / 'hold_inf.csv', '--params', FITTED], 0),
        'start voltage nan': ([uav, *plan, '--start-voltage', 'nan'], 0),
        'start voltage 1e9': ([uav, *plan, '--start-voltage', '1e9'], 0),
        'battery id alone': ([uav, *plan, '--battery-id', 'A'], 0),
        'fleet report missing': ([uav, *plan, '--battery-id', 'A', '--fleet-report',
                                  work / 'missing'], 0),
        'falling cell curve': ([uav, *plan, '--param', 'battery.cell_curve_v.soc_050=3.0'],
                               0),
        'full disk csv': ([uav, 'replay', SAMPLE, '--params', FITTED, '--csv',
                           work / 's9.csv'], 64 * 1024),
        'full disk bag': ([uav, 'replay', SAMPLE, '--params', FITTED, '--csv', '-',
                           '--bag-out', work / 's10_bag'], 64 * 1024),
    }


def main(argv: Sequence[str] = None) -> int:
    """Fuzz the commands and print the outcome counts."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--bags', type=int, default=40, help='damaged bags (default 40)')
    parser.add_argument('--params', type=int, default=40,
                        help='damaged parameter files (default 40)')
    parser.add_argument('--plans', type=int, default=40,
                        help='damaged mission plans (default 40)')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--timeout', type=float, default=60.0,
                        help='seconds a run may take before it counts as a hang')
    args = parser.parse_args(argv)
    rng = random.Random(args.seed)
    outcomes: Dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    examples: Dict[Tuple[str, str], str] = {}
    modified: List[str] = []
    uav = str(BIN / 'uav-power')
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix='uav_power_fuzz_') as scratch:
        work = Path(scratch)
        for i in range(args.bags):
            bag = work / f'bag{i}'
            how = damage_bag(SAMPLE, bag, rng)
            inputs = [bag, FITTED, BASE, SAMPLE]
            before = [_digest(p) for p in inputs]
            runs = {
                'replay': [uav, 'replay', bag, '--params', FITTED, '--csv', work / f'r{i}.csv',
                           '--bag-out', work / f'out{i}'],
                'fit': [uav, 'fit', bag, '--params', BASE, '--out', work / f'f{i}.yaml',
                        '--report', work / f'f{i}.json'],
                'play': [uav, 'play', bag, '--rate', '50', '--duration', '2', '--wait', '0'],
            }
            for name, command in runs.items():
                outcome, line = _run(command, args.timeout)
                outcomes[name][outcome] += 1
                examples.setdefault((name, outcome), f'{how}: {line}')
            out = work / f'fleet{i}'
            outcome, line = _run([uav, 'fleet', bag, SAMPLE, '--params', BASE, '--out', out],
                                 args.timeout, failed=bag, out=out)
            outcomes['fleet'][outcome] += 1
            examples.setdefault(('fleet', outcome), f'{how}: {line}')
            modified += [str(p) for p, h in zip(inputs, before) if _digest(p) != h]
            shutil.rmtree(bag)
            shutil.rmtree(out, ignore_errors=True)
        for i in range(args.params):
            source = rng.choice([TABLE1, FITTED])
            params = work / f'params{i}.yaml'
            how = damage_params(source, params, rng)
            before = _digest(params)
            runs = {
                'curve': [uav, 'curve', '--params', params, '--regime', 'forward', '--speeds',
                          '0:10:1', '--csv', work / f'c{i}.csv'],
                'replay (params)': [uav, 'replay', SAMPLE, '--params', params, '--csv',
                                    work / f'p{i}.csv'],
                'study': [uav, 'study', '--params', params, '--out', work / f'study{i}'],
            }
            for name, command in runs.items():
                outcome, line = _run(command, args.timeout)
                outcomes[name][outcome] += 1
                examples.setdefault((name, outcome), f'{how}: {line}')
            outcome, line = _run_node(params, args.timeout)
            outcomes['power_estimator'][outcome] += 1
            examples.setdefault(('power_estimator', outcome), f'{how}: {line}')
            # The same file as the learned state a flight starts from.
            outcome, line = _run([uav, 'replay', SAMPLE, '--params', FITTED, '--param',
                                  f'learning.initial_file={params}', '--csv',
                                  work / f'l{i}.csv'], args.timeout)
            outcomes['replay (learned)'][outcome] += 1
            examples.setdefault(('replay (learned)', outcome), f'{how}: {line}')
            outcome, line = _run_node(FITTED, args.timeout, '-p',
                                      f'learning.initial_file:={params}')
            outcomes['node (learned)'][outcome] += 1
            examples.setdefault(('node (learned)', outcome), f'{how}: {line}')
            if _digest(params) != before:
                modified.append(str(params))
        special = work / 'special'
        special.mkdir()
        for name, (command, file_limit) in special_runs(special, uav).items():
            outcome, line = _run(command, args.timeout, file_limit=file_limit)
            outcomes['special inputs'][outcome] += 1
            examples.setdefault(('special inputs', outcome), f'{name}: {line}')
            # Only the runs that succeed leave outputs; the others none.
            left = sorted(p.name for p in special.iterdir() if p.name.startswith('s')
                          and p.name[1:2].isdigit())
            if outcome != 'ok' and left:
                outcomes['special inputs']['other'] += 1
                examples.setdefault(('special inputs', 'other'), f'{name}: left {left}')
            for name_left in left:
                if (special / name_left).is_dir():
                    shutil.rmtree(special / name_left)
                else:
                    (special / name_left).unlink()
        for i in range(args.plans):
            plan = work / f'plan{i}.plan'
            how = damage_plan(PLAN, plan, rng)
            before = _digest(plan)
            runs = {
                'plan': [uav, 'plan', plan, '--params', FITTED, '--json', work / f'j{i}.json',
                         '--plot', work / f'j{i}.png'],
                'replay --mission': [uav, 'replay', SAMPLE, '--params', FITTED, '--csv',
                                     work / f'm{i}.csv', '--mission', plan],
            }
            for name, command in runs.items():
                outcome, line = _run(command, args.timeout)
                outcomes[name][outcome] += 1
                examples.setdefault((name, outcome), f'{how}: {line}')
            if _digest(plan) != before:
                modified.append(str(plan))
    kinds = ('ok', 'error', 'listed', 'traceback', 'other', 'hang')
    print(f'{"command":>16} ' + ' '.join(f'{k:>9}' for k in kinds))
    for name, counts in outcomes.items():
        print(f'{name:>16} ' + ' '.join(f'{counts[k]:>9}' for k in kinds))
    bad = sum(counts[k] for counts in outcomes.values() for k in ('traceback', 'other', 'hang'))
    print(f'inputs modified: {len(modified)}; runs that broke the contract: {bad}; '
          f'{time.monotonic() - started:.0f} s (seed {args.seed})')
    for (name, outcome), text in sorted(examples.items()):
        if outcome in ('traceback', 'other', 'hang'):
            print(f'  {name} {outcome}: {text[:200]}')
    return 1 if bad or modified else 0


if __name__ == '__main__':
    sys.exit(main())
