"""Figures in the style of the paper (matplotlib, Agg backend, files only)."""

from pathlib import Path
from typing import Union

import matplotlib

matplotlib.use('Agg')

import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from .atomic import atomic_output  # noqa: E402
from .core.study import CurveTable  # noqa: E402

_TITLES = {
    'hover': 'Hover',
    'forward': 'Forward flight',
    'ascent': 'Vertical ascent',
    'descent': 'Vertical descent',
    'forward-ascent': 'Forward ascent',
    'forward-descent': 'Forward descent',
}


def plot_curves(table: CurveTable, *, regime: str, variant: str,
                path: Union[str, Path]) -> None:
    """
    Plot power (Fig. 8) and energy per metre (Fig. 9) against speed, per rotor count.

    Points where the model does not hold are left out of the lines and marked along the
    speed axis. The PNG is written atomically.
    """
    figure, (power_axes, energy_axes) = plt.subplots(1, 2, figsize=(11, 4.2))
    for rotors in np.unique(table.rotors):
        rows = table.rotors == rotors
        speed = table.speed_mps[rows]
        label = f'n = {rotors}'
        marker = 'o' if speed.size < 3 else None
        line, = power_axes.plot(speed, table.power_w[rows], marker=marker, label=label)
        energy_axes.plot(speed, table.energy_per_metre_j[rows], marker=marker,
                         color=line.get_color(), label=label)
        invalid = rows & ~table.valid
        if np.any(invalid):
            power_axes.plot(table.speed_mps[invalid],
                            np.full(int(invalid.sum()), power_axes.get_ylim()[0]), 'x',
                            color=line.get_color())
    title = _TITLES.get(regime, regime)
    power_axes.set_title(f'{title}: power ({variant} vertical model)')
    power_axes.set_xlabel('speed (m/s)')
    power_axes.set_ylabel('power (W)')
    energy_axes.set_title(f'{title}: energy per metre')
    energy_axes.set_xlabel('speed (m/s)')
    energy_axes.set_ylabel('energy per metre (J/m, log scale)')
    energy_axes.set_yscale('log')
    for axes in (power_axes, energy_axes):
        axes.grid(True, alpha=0.3)
        axes.legend(fontsize='small')
    if np.any(~table.valid):
        power_axes.annotate('x: model does not hold (descent thrust <= 0)',
                            xy=(0.02, 0.02), xycoords='axes fraction', fontsize='small')
    figure.tight_layout()
    with atomic_output(path, mode='wb') as stream:
        figure.savefig(stream, format='png', dpi=110)
    plt.close(figure)


def plot_power_versus_rotors(rotors: np.ndarray, speeds: np.ndarray, power: np.ndarray, *,
                             regime: str, path: Union[str, Path]) -> None:
    """
    Plot power against rotor count, one line per speed, as in the paper's Fig. 8.

    ``power`` has shape (len(speeds), len(rotors)); NaN entries (outside the model's
    domain) leave gaps. The PNG is written atomically.
    """
    figure, axes = plt.subplots(figsize=(5.5, 4.2))
    for speed, row in zip(speeds, power):
        axes.plot(rotors, row, marker='o', label=f'{speed:g} m/s')
    axes.set_title(f'{_TITLES.get(regime, regime)}: power against rotor count')
    axes.set_xlabel('number of rotors n')
    axes.set_ylabel('power (W)')
    axes.set_xticks(rotors)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize='small', title='speed')
    figure.tight_layout()
    with atomic_output(path, mode='wb') as stream:
        figure.savefig(stream, format='png', dpi=110)
    plt.close(figure)
