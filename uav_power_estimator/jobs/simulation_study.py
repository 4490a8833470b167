"""
``uav-power study``: the paper's simulation study (Section IV-D, Fig. 8 and Fig. 9).

Writes the curves of every regime for several rotor counts (CSV and PNG) and the
power-against-rotor-count panels of Fig. 8, and returns the tables the command prints.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import numpy as np

from .curve_csv import write_curve_csv
from ..core.config import ModelConfig
from ..core.gong import hover_power
from ..core.optimal_speeds import OptimalSpeeds, regime_optimal_speeds
from ..core.study import parse_speed_range, regime_curve

#: Speed grid (START:STOP:STEP) of each regime's curves, after Section IV-D.
CURVE_SPEEDS: Dict[str, str] = {
    'forward': '0:15:0.25',
    'ascent': '0:6:0.1',
    'descent': '0:3:0.05',
    'forward-ascent': '0:16:0.25',
    'forward-descent': '0:16:0.25',
}

#: Speeds of the Fig. 8 panels: the lines of power against rotor count.
FIG8_SPEEDS: Dict[str, Tuple[float, ...]] = {
    'forward': (3.0, 6.0, 9.0, 12.0, 15.0),
    'ascent': (1.0, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0),
    'descent': (0.5, 1.0, 2.0, 3.0),
    'forward-ascent': (4.0, 8.0, 12.0, 16.0),
    'forward-descent': (4.0, 8.0, 12.0, 16.0),
}


def study_file_names() -> List[str]:
    """Return the names of the files the study writes into its folder."""
    names = [f'{regime}.{kind}' for regime in CURVE_SPEEDS for kind in ('csv', 'png')]
    return names + [f'fig8_{regime}.png' for regime in FIG8_SPEEDS]


def fig8_table(config: ModelConfig, regime: str, speeds: Sequence[float],
               rotors: Sequence[int]) -> np.ndarray:
    """Power at each (speed, rotor count) of one Fig. 8 panel; NaN outside the domain."""
    table = regime_curve(config, regime, speeds, rotors=rotors)
    return table.power_w.reshape(len(rotors), len(speeds)).T


@dataclass(frozen=True)
class StudyResult:
    """
    What the study wrote and the tables it prints.

    :ivar written: the file names written, in order.
    :ivar hover_power_w: the hover power of each rotor count.
    :ivar fig8: per regime, each Fig. 8 speed with the power of each rotor count (NaN
        outside the model's domain).
    :ivar optimal: the airframe's optimal speeds per regime.
    """

    written: List[str]
    hover_power_w: List[float]
    fig8: Dict[str, List[Tuple[float, List[float]]]]
    optimal: Dict[str, OptimalSpeeds]


def write_study(config: ModelConfig, rotors: Sequence[int], out: Path) -> StudyResult:
    """Write the study's tables and figures into the folder ``out``."""
    from .plots import plot_curves, plot_power_versus_rotors
    written: List[str] = []
    for regime, speeds in CURVE_SPEEDS.items():
        table = regime_curve(config, regime, parse_speed_range(speeds), rotors=rotors)
        write_curve_csv(table, out / f'{regime}.csv')
        plot_curves(table, regime=regime, variant=config.vertical_variant,
                    path=out / f'{regime}.png')
        written += [f'{regime}.csv', f'{regime}.png']
    fig8: Dict[str, List[Tuple[float, List[float]]]] = {}
    for regime, fig8_speeds in FIG8_SPEEDS.items():
        power = fig8_table(config, regime, fig8_speeds, rotors)
        plot_power_versus_rotors(np.asarray(rotors), np.asarray(fig8_speeds), power,
                                 regime=regime, path=out / f'fig8_{regime}.png')
        written.append(f'fig8_{regime}.png')
        fig8[regime] = [(speed, [float(v) for v in row])
                        for speed, row in zip(fig8_speeds, power)]
    return StudyResult(
        written=written,
        hover_power_w=[float(hover_power(config.airframe.with_rotors(n))) for n in rotors],
        fig8=fig8,
        optimal=regime_optimal_speeds(config.airframe, variant=config.vertical_variant))
