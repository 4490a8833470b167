"""
Replay speed on flight logs, against the readers' own loops, timed in the same run.

- ULog: ``uav-power replay``'s work (read, estimator, CSV) against pyulog's own full
  parse of the same file (``pyulog.ULog(path)``). Goal: at most 1.0x.
- DataFlash: the same against a plain pymavlink loop over the message types the reader
  uses (``DFReader_binary(path)``, then ``recv_match(type=...)`` to the end). Goal: at
  most 1.0x. Text logs are measured too.

Files: the shipped ULog, the real logs of ``--logs`` (default ../shared/data/logs) when
present, and synthetic logs long enough to time (a 20-minute ArduCopter log with IMU at
400 Hz beside what the reader uses; a 20-minute PX4 ULog). The reader's loop and the
replay run in turn, ``--repeat`` pairs of them, so that the machine's noise falls on both:
the times are the medians, the ratio the median of the pairs' ratios, and beside it the
same of the CPU time (``time.process_time``), which other load disturbs less.

    python benchmarks/log_throughput.py [--repeat 5] [--logs DIR]
"""

import argparse
from pathlib import Path
import statistics
import sys
import tempfile
import time
from typing import Callable, List, Tuple

from uav_power_estimator.core.config import load_config
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.logs.dataflash import TYPES
from uav_power_estimator.sources.logs.synthetic import (
    write_dataflash_bin, write_dataflash_text, write_ulog)

REPO = Path(__file__).resolve().parents[1]


def paired(reference: Callable[[], object], work: Callable[[], object], repeat: int
           ) -> Tuple[float, float, float, float]:
    """
    Run ``reference`` and ``work`` in turn ``repeat`` times (after one of each, unmeasured).

    :returns: the median wall times of each, and the medians of the pairs' wall and CPU
        time ratios (work / reference).
    """
    reference()
    work()
    walls: List[Tuple[float, float]] = []
    cpus: List[float] = []
    for _ in range(repeat):
        pair = []
        for job in (reference, work):
            wall, cpu = time.perf_counter(), time.process_time()
            job()
            pair.append((time.perf_counter() - wall, time.process_time() - cpu))
        walls.append((pair[0][0], pair[1][0]))
        cpus.append(pair[1][1] / pair[0][1])
    return (statistics.median(a for a, _ in walls), statistics.median(b for _, b in walls),
            statistics.median(b / a for a, b in walls), statistics.median(cpus))


def synthetic_ulog(path: Path, minutes: float) -> Path:
    """
    Write a PX4 flight logged at the rates of PX4's default logger profile.

    vehicle_local_position every 100 ms, battery_status every 200 ms (the topics read),
    and beside them vehicle_attitude every 50 ms, vehicle_angular_velocity and
    vehicle_rates_setpoint every 20 ms, sensor_combined at 100 Hz: 280 messages a second
    the reader passes over, as a real log has.
    """
    local = [('uint64_t', 'timestamp'), ('bool', 'xy_valid'), ('bool', 'z_valid'),
             ('bool', 'v_xy_valid'), ('bool', 'v_z_valid'), ('float', 'x'), ('float', 'y'),
             ('float', 'z'), ('float', 'vx'), ('float', 'vy'), ('float', 'vz')]
    battery = [('uint64_t', 'timestamp'), ('bool', 'connected'), ('float', 'voltage_v'),
               ('float', 'current_a'), ('float', 'discharged_mah'), ('float', 'remaining'),
               ('uint16_t', 'capacity')]
    vector = [('uint64_t', 'timestamp')] + [('float', f'a{i}') for i in range(6)]
    seconds = int(minutes * 60)

    def others(name: str, hz: int):
        return (name, vector, [
            dict({'timestamp': 1_000_000 + i * 1_000_000 // hz},
                 **{f'a{k}': 0.1 * k for k in range(6)}) for i in range(seconds * hz)])

    return write_ulog(path, [
        ('vehicle_local_position', local, [
            {'timestamp': 1_000_000 + i * 100_000, 'xy_valid': True, 'z_valid': True,
             'v_xy_valid': True, 'v_z_valid': True, 'x': 0.5 * i, 'y': 0.0, 'z': -20.0,
             'vx': 5.0 + (i % 100) * 0.05, 'vy': 0.0, 'vz': 0.0} for i in range(seconds * 10)]),
        ('battery_status', battery, [
            {'timestamp': 1_000_000 + i * 200_000, 'connected': True, 'voltage_v': 22.0,
             'current_a': 20.0, 'discharged_mah': i, 'remaining': 0.9, 'capacity': 10000}
            for i in range(seconds * 5)]),
        others('vehicle_attitude', 20), others('vehicle_angular_velocity', 50),
        others('vehicle_rates_setpoint', 50), others('sensor_combined', 100)])


DF_TYPES = [
    ('BAT', 65, 'QBfff', ['TimeUS', 'Inst', 'Volt', 'Curr', 'CurrTot']),
    ('XKF1', 66, 'QBffffff', ['TimeUS', 'C', 'VN', 'VE', 'VD', 'PN', 'PE', 'PD']),
    ('IMU', 67, 'QBffffff', ['TimeUS', 'I', 'GyrX', 'GyrY', 'GyrZ', 'AccX', 'AccY', 'AccZ']),
    ('MSG', 68, 'QZ', ['TimeUS', 'Message']),
    ('GPS', 69, 'QBBIHBcLLeffffB', ['TimeUS', 'I', 'Status', 'GMS', 'GWk', 'NSats', 'HDop',
                                    'Lat', 'Lng', 'Alt', 'Spd', 'GCrs', 'VZ', 'Yaw', 'U']),
    ('ATT', 70, 'Qccccccc', ['TimeUS', 'DesRoll', 'Roll', 'DesPitch', 'Pitch', 'DesYaw',
                             'Yaw', 'ErrRP']),
    ('RATE', 71, 'Qffffffffffff', ['TimeUS'] + [f'R{i}' for i in range(12)]),
]


def dataflash_rows(minutes: float) -> List:
    """
    Return an ArduCopter flight logged at the rates of its default log bitmask.

    XKF1 at 10 Hz on two EKF cores and BAT at 10 Hz (the types read), GPS at 5 Hz; beside
    them IMU at 50 Hz on two instances, ATT and RATE at 10 Hz.
    """
    rows: List = [('MSG', [0, 'ArduCopter V4.5.7'])]
    for i in range(int(minutes * 60 * 50)):
        t = 1_000_000 + i * 20_000
        for imu in (0, 1):
            rows.append(('IMU', [t + imu, imu, 0.0, 0.0, 0.0, 0.0, 0.0, -9.8]))
        if i % 5 == 0:
            for core in (0, 1):
                rows.append(('XKF1', [t + 2 + core, core, 5.0, 1.0, 0.0, 0.0, 0.0, -20.0]))
            rows.append(('BAT', [t + 4, 0, 22.0, 25.0, i * 0.01]))
            rows.append(('ATT', [t + 5, 0, 0, 0, 0, 0, 0, 0]))
            rows.append(('RATE', [t + 6] + [0.0] * 12))
        if i % 10 == 0:
            rows.append(('GPS', [t + 7, 0, 3, 100_000 + i * 20, 2300, 12, 0.8, -35.36,
                                 149.16, 584.0, 5.1, 11.3, 0.0, 0.0, 1]))
    return rows


def dfreader_loop(path: Path, binary: bool) -> int:
    """Read the reader's message types with a plain DFReader loop; return the count."""
    from pymavlink import DFReader
    reader = DFReader.DFReader_binary(str(path)) if binary else DFReader.DFReader_text(
        str(path))
    count = 0
    while reader.recv_match(type=list(TYPES)) is not None:
        count += 1
    return count


def main() -> int:
    """Print the figures; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeat', type=int, default=5)
    parser.add_argument('--logs', type=Path, default=REPO.parent / 'shared' / 'data' / 'logs')
    parser.add_argument('--minutes', type=float, default=20.0,
                        help='length of the synthetic logs (default 20)')
    args = parser.parse_args()
    from pyulog import ULog
    config = load_config(REPO / 'config' / 'dji_matrice100.yaml')
    work = Path(tempfile.mkdtemp(prefix='log_bench_'))
    csv = work / 'out.csv'
    ulogs = [REPO / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg']
    ulogs += sorted(p for p in args.logs.glob('*.ulg')
                    if p.name != ulogs[0].name) if args.logs.is_dir() else []
    ulogs.append(synthetic_ulog(work / f'synthetic_{args.minutes:g}min.ulg', args.minutes))
    print(f'ULog: replay (read + estimator + CSV) against pyulog.ULog(path), {args.repeat} '
          'pairs')
    print(f'{"file":42s} {"MB":>6s} {"pyulog s":>9s} {"replay s":>9s} {"ratio":>6s} '
          f'{"CPU ratio":>9s}')
    for path in ulogs:
        parse, replay, ratio, cpu = paired(lambda: ULog(str(path)),
                                           lambda: replay_bag(path, config, csv), args.repeat)
        print(f'{path.name:42s} {path.stat().st_size / 1e6:6.2f} {parse:9.3f} {replay:9.3f} '
              f'{ratio:6.2f} {cpu:9.2f}')
    rows = dataflash_rows(args.minutes)
    logs = [(write_dataflash_bin(work / f'synthetic_{args.minutes:g}min.bin', DF_TYPES, rows),
             True)]
    small = dataflash_rows(min(args.minutes, 3.0))
    logs.append((write_dataflash_text(work / 'synthetic_3min.log', DF_TYPES, small), False))
    real = args.logs / 'arducopter31_quad_cruise.log'
    if real.is_file():
        logs.append((real, False))
    print(f'\nDataFlash: replay against a plain DFReader loop over {",".join(TYPES)}, '
          f'{args.repeat} pairs')
    print(f'{"file":42s} {"MB":>6s} {"DFReader s":>10s} {"replay s":>9s} {"ratio":>6s} '
          f'{"CPU ratio":>9s}')
    for path, binary in logs:
        loop, replay, ratio, cpu = paired(lambda: dfreader_loop(path, binary),
                                          lambda: replay_bag(path, config, csv), args.repeat)
        print(f'{path.name:42s} {path.stat().st_size / 1e6:6.2f} {loop:10.3f} {replay:9.3f} '
              f'{ratio:6.2f} {cpu:9.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
