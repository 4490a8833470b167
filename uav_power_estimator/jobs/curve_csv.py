"""The CSV of the paper's simulation study: one row per rotor count and speed."""

import csv
from pathlib import Path
from typing import Union

import numpy as np

from ..core.atomic import atomic_output
from ..core.study import CurveTable

#: CSV columns of ``uav-power curve``, in order.
CSV_COLUMNS = ('rotors', 'speed_mps', 'horizontal_speed_mps', 'vertical_speed_mps',
               'power_w', 'energy_per_metre_j', 'valid')


def _cell(value: float) -> str:
    return '' if not np.isfinite(value) else repr(float(value))


def write_curve_csv(table: CurveTable, path: Union[str, Path], *, option: str = '') -> None:
    """Write a curve table with :data:`CSV_COLUMNS`; undefined values are empty cells."""
    with atomic_output(path, option=option) as stream:
        writer = csv.writer(stream, lineterminator='\n')
        writer.writerow(CSV_COLUMNS)
        for i in range(table.speed_mps.size):
            writer.writerow((int(table.rotors[i]), _cell(table.speed_mps[i]),
                             _cell(table.horizontal_speed_mps[i]),
                             _cell(table.vertical_speed_mps[i]),
                             _cell(table.power_w[i]), _cell(table.energy_per_metre_j[i]),
                             'true' if table.valid[i] else 'false'))
