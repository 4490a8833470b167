#!/usr/bin/env python3
"""
Time the vectorised generic model (B5) against a plain Python loop over the same samples.

Prints the samples per second of each and their ratio. The point: the model costs a
fraction of a microsecond per sample vectorised, and microseconds per call one sample at
a time, so it never limits the node or the replay.

Usage: python benchmarks/model_throughput.py [--samples N] [--params FILE]
"""

import argparse
from pathlib import Path
import sys
import time

import numpy as np

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.gong import total_power

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--samples', type=int, default=1_000_000)
    parser.add_argument('--params', default=str(ROOT / 'config' / 'paper_table1.yaml'))
    parser.add_argument('--repeats', type=int, default=3)
    args = parser.parse_args()
    config = load_config(args.params, ['model.vertical_variant=continuous'])
    airframe, variant = config.airframe, config.vertical_variant
    rng = np.random.default_rng(1)
    horizontal = rng.uniform(0.0, 15.0, args.samples)
    vertical = rng.uniform(-2.0, 5.0, args.samples)

    vector_times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        vectorised = total_power(airframe, horizontal, vertical, variant=variant)
        vector_times.append(time.perf_counter() - start)
    vector_time = min(vector_times)

    start = time.perf_counter()
    looped = np.empty(args.samples)
    for i in range(args.samples):
        looped[i] = total_power(airframe, float(horizontal[i]), float(vertical[i]),
                                variant=variant)
    loop_time = time.perf_counter() - start

    if not np.allclose(looped, vectorised, rtol=1e-12, atol=0.0):
        print('error: the loop and the vectorised model disagree', file=sys.stderr)
        return 1
    n = args.samples
    print(f'samples                         {n:>14,d}')
    print(f'vectorised (best of {args.repeats})           {n / vector_time:>14,.0f} samples/s'
          f'  {vector_time / n * 1e9:9.1f} ns/sample')
    print(f'plain Python loop               {n / loop_time:>14,.0f} samples/s'
          f'  {loop_time / n * 1e6:9.2f} us/sample')
    print(f'ratio vectorised / loop         {loop_time / vector_time:>14,.1f} x')
    return 0


if __name__ == '__main__':
    sys.exit(main())
