"""Figures in the style of the paper (matplotlib, Agg backend, files only)."""

from pathlib import Path
from typing import Any, List, Optional, Sequence, Union

import matplotlib

matplotlib.use('Agg')

import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from ..core.atomic import atomic_output  # noqa: E402
from ..core.regimes import (  # noqa: E402
    BIN_WIDTH, FIT_REGIMES, regime_samples, regime_velocity, speed_axis)
from ..core.study import CurveTable  # noqa: E402

_TITLES = {
    'hover': 'Hover',
    'forward': 'Forward flight',
    'ascent': 'Vertical ascent',
    'descent': 'Vertical descent',
    'forward-ascent': 'Forward ascent',
    'forward-descent': 'Forward descent',
}


def plot_curves(table: CurveTable, *, regime: str, variant: str,
                path: Union[str, Path], option: str = '') -> None:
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
    _dress(power_axes, f'{title}: power ({variant} vertical model)', 'speed (m/s)', 'power (W)')
    _dress(energy_axes, f'{title}: energy per metre', 'speed (m/s)',
           'energy per metre (J/m, log scale)')
    energy_axes.set_yscale('log')
    if np.any(~table.valid):
        power_axes.annotate('x: model does not hold (descent thrust <= 0)',
                            xy=(0.02, 0.02), xycoords='axes fraction', fontsize='small')
    figure.tight_layout()
    _save(figure, path, option=option)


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
    _dress(axes, f'{_TITLES.get(regime, regime)}: power against rotor count',
           'number of rotors n', 'power (W)', legend_title='speed')
    axes.set_xticks(rotors)
    figure.tight_layout()
    _save(figure, path)


def fit_plot_files(folder: Path, bags: Sequence[Union[str, Path]]) -> List[Path]:
    """Return every file :func:`plot_fit` may write into ``folder`` for these bags."""
    names = [f'fig11_{regime}.png' for regime in FIT_REGIMES]
    names += [f'fig9_{regime}.png' for regime in FIT_REGIMES]
    names += [f'timeseries_{Path(bag).name}.png' for bag in bags]
    return [folder / name for name in names]


def plot_fit(result, samples, flights, config, folder: Path, *, variant: str) -> None:
    """
    Write the figures of ``uav-power fit`` into ``folder``.

    ``fig11_<regime>.png``: box plots of measured power per speed bin with the fitted
    curves of the proposed and Liu models (the paper's Fig. 11); ``fig9_<regime>.png``:
    energy per metre against speed (Fig. 9); ``timeseries_<bag>.png``: predicted against
    measured power over each flight.
    """
    from ..core.dataset import classify, speed_bins
    from ..core.fitting import predict_fitted, predict_proposed
    from ..core.liu2017 import liu2017_power

    chosen = result.proposed
    weight = float(np.median(samples.weight_n))
    parts = regime_samples(samples, classify(samples))
    for regime in FIT_REGIMES:
        part = parts[regime]
        if len(part) == 0:
            continue
        speed = speed_axis(regime, part)
        width = BIN_WIDTH[regime]
        bins = speed_bins(speed, width)
        centres = np.unique(bins)
        data = [part.measured_power_w[bins == c] for c in centres]
        grid = np.linspace(0.0, max(float(speed.max()), width), 200)
        h, v = regime_velocity(regime, grid)
        ratio = np.full(grid.shape, weight / chosen.reference_weight_n)
        proposed = predict_proposed(chosen.forward, chosen.ascent, chosen.descent, h, v, ratio,
                                    variant=variant)
        liu = liu2017_power(result.liu2017, weight, h, v)
        figure, axes = plt.subplots(figsize=(6.5, 4.2))
        axes.boxplot(data, positions=centres, widths=0.6 * width, manage_ticks=False,
                     showfliers=False)
        axes.plot(grid, proposed, color='tab:blue', label='proposed (fitted)')
        axes.plot(grid, liu, color='tab:pink', label='Liu 2017 (fitted)')
        _dress(axes, f'{_TITLES[regime]}: measured power per {width:g} m/s bin',
               'speed (m/s)', 'power (W)')
        figure.tight_layout()
        _save(figure, folder / f'fig11_{regime}.png')

        figure, axes = plt.subplots(figsize=(6.5, 4.2))
        moving = centres > 0
        medians = np.array([np.median(d) for d in data])
        axes.plot(centres[moving], medians[moving] / centres[moving], 'o-', color='tab:blue',
                  label='measured (bin medians)')
        positive = grid > 0
        axes.plot(grid[positive], proposed[positive] / grid[positive], ':', color='tab:pink',
                  label='proposed model')
        axes.set_yscale('log')
        _dress(axes, f'{_TITLES[regime]}: energy per metre', 'speed (m/s)',
               'energy per metre (J/m, log scale)')
        figure.tight_layout()
        _save(figure, folder / f'fig9_{regime}.png')

    for flight in flights:
        s = flight.samples
        if len(s) == 0:
            continue
        predicted = predict_fitted(chosen, s, variant=variant)
        figure, axes = plt.subplots(figsize=(9, 3.6))
        t = s.stamp_s - s.stamp_s[0]
        axes.plot(t, s.measured_power_w, lw=0.8, label='measured')
        axes.plot(t, predicted, lw=0.8, label='predicted (fitted model)')
        _dress(axes, f'{flight.path.name}: power over the flight', 'time (s)', 'power (W)')
        figure.tight_layout()
        _save(figure, folder / f'timeseries_{Path(flight.path).name}.png')


def plot_plan(report, path: Union[str, Path], *, option: str = '') -> None:
    """
    Plot a plan's energy: cumulative energy over the mission, and the route by power.

    Left: the expected cumulative energy against time, with the usable energy and the
    reserve as lines and the legs' ends marked; under the cutoff rule, the pack's loaded
    voltage and the cutoff on a second axis. Right: the route seen from above,
    coloured by the power along it. The PNG is written atomically.
    """
    from ..core.mission.energy import sample_profile
    profile = sample_profile(report.energy, report.physics)
    scale = 1.0 + report.energy_error_mean
    figure, (energy_axes, route_axes) = plt.subplots(1, 2, figsize=(12, 4.6))
    energy_axes.plot(profile.time_s, profile.energy_j * scale / 3600.0, color='tab:blue',
                     label='expected energy')
    energy_axes.axhline(report.energy.upper_j / 3600.0, color='tab:blue', ls=':',
                        label='bound (95 %)')
    verdict = report.verdict
    if np.isfinite(verdict.usable_j):
        energy_axes.axhline(verdict.usable_j / 3600.0, color='tab:green',
                            label='usable energy')
        if report.pack is None:
            reserve = report.full_j * report.state_of_charge - verdict.usable_j
            energy_axes.axhline((verdict.usable_j + reserve) / 3600.0, color='tab:red',
                                ls='--', label='usable + reserve')
    if report.pack is not None:
        # The cutoff rule: the pack's loaded voltage beside the energy.
        volts = energy_axes.twinx()
        volts.plot(report.pack.whole.time_s, report.pack.whole.voltage_v, color='tab:orange',
                   lw=1.0, label='loaded voltage (expected)')
        volts.axhline(report.cutoff_v, color='tab:red', ls='--', label='cutoff voltage')
        volts.set_ylabel('pack voltage (V)')
        volts.legend(fontsize='small', loc='upper center')
    ends = np.cumsum(report.energy.leg_duration_s)
    for end in ends[:-1]:
        energy_axes.axvline(end, color='grey', lw=0.6, alpha=0.5)
    _dress(energy_axes, 'cumulative energy (legs marked)', 'time since take-off (s)',
           'energy (Wh)')
    points = route_axes.scatter(profile.east_m, profile.north_m, c=profile.power_w, s=6,
                                cmap='viridis')
    route_axes.plot([0.0], [0.0], 'k^', label='home')
    route_axes.set_aspect('equal', adjustable='datalim')
    _dress(route_axes, 'route from above, coloured by power', 'east (m)', 'north (m)')
    figure.colorbar(points, ax=route_axes, label='power (W)')
    figure.tight_layout()
    _save(figure, path, option=option)


def fleet_figure(rows, which: int) -> bytes:
    """
    Return one of the fleet's trends as PNG.

    0, the energy bias against date, 2, the battery's internal resistance against date,
    and 3, its capacity against date (the flights of a flagged pack named), each with its
    flagged flights named, one colour per battery where the flights name batteries; 1,
    Wh per km against the mean speed in the air, coloured by payload; 4, each pack's
    cycles in the flights read, the flagged packs red.
    Each renders on its own, so that the workers can draw them at once.
    """
    if which == 0:
        return _fleet_by_date(rows, 'energy_bias_pct', 'flagged',
                              'energy bias of each flight against the fleet model',
                              'energy bias, measured / fleet model - 1 (%)')
    if which == 2:
        return _fleet_by_date(rows, 'battery_resistance_mohm', 'battery_flagged',
                              "each flight's battery: internal resistance in the air",
                              'internal resistance (mOhm)')
    if which == 3:
        return _fleet_by_date(rows, 'battery_capacity_ah', 'pack_flagged',
                              "each flight's battery: charge drawn per unit of state of "
                              'charge', 'capacity (Ah)')
    if which == 4:
        return _cycles_by_pack(rows)
    figure, axis = plt.subplots(figsize=(7, 4.5))
    speed = np.array([row.mean_speed_mps for row in rows], dtype=float)
    per_km = np.array([row.wh_per_km for row in rows], dtype=float)
    payload = np.array([row.payload_kg for row in rows], dtype=float)
    points = axis.scatter(speed, per_km, c=payload, cmap='viridis', s=18)
    figure.colorbar(points, ax=axis, label='payload (kg)')
    _dress(axis, 'energy per km against speed and payload',
           'mean horizontal speed in the air (m/s)', 'Wh per km', legend=False)
    figure.tight_layout()
    return _png(figure)


def _cycles_by_pack(rows) -> bytes:
    """Return each named pack's equivalent full cycles in the flights read, as PNG."""
    packs = sorted({row.battery for row in rows if row.battery})
    cycles = [float(np.nansum([row.battery_cycles for row in rows if row.battery == pack]))
              for pack in packs]
    flagged = [any(row.pack_flagged for row in rows if row.battery == pack) for pack in packs]
    figure, axis = plt.subplots(figsize=(max(6.0, 0.6 * len(packs) + 2.0), 4.5))
    axis.bar(range(len(packs)), cycles, color=['tab:red' if f else 'tab:blue' for f in flagged])
    axis.set_xticks(range(len(packs)), packs, rotation=45, ha='right', fontsize=7)
    _dress(axis, 'cycles of each pack in the flights read (red: flagged)', 'pack',
           'equivalent full cycles', legend=False)
    figure.tight_layout()
    return _png(figure)


def _dress(axes: Any, title: str, xlabel: str, ylabel: str, *, legend: bool = True,
           legend_title: Optional[str] = None) -> None:
    """Give axes their title, labels, a light grid and (``legend``) a small legend."""
    axes.set_title(title)
    axes.set_xlabel(xlabel)
    axes.set_ylabel(ylabel)
    axes.grid(True, alpha=0.3)
    if legend:
        axes.legend(fontsize='small', title=legend_title)


def _save(figure: Any, path: Union[str, Path], option: str = '') -> None:
    """Write a figure as PNG to ``path`` (atomically; ``option`` names it), and close it."""
    png = _png(figure)
    with atomic_output(path, mode='wb', option=option) as stream:
        stream.write(png)


def _png(figure: Any) -> bytes:
    """Return a figure as PNG bytes, and close it."""
    import io
    buffer = io.BytesIO()
    figure.savefig(buffer, format='png', dpi=110)
    plt.close(figure)
    return buffer.getvalue()


def _fleet_by_date(rows, column: str, flag: str, title: str, ylabel: str) -> bytes:
    """
    Return one column of each flight against date (or order) as PNG.

    A colour per battery where the flights name batteries (hollow for the flights that name
    none); the flights that ``flag`` (a boolean column) marks are ringed and named; the
    dashed line is the fleet's median.
    """
    import datetime
    dated = all(row.date for row in rows)
    x: List[Any] = ([datetime.date.fromisoformat(row.date) for row in rows] if dated
                    else list(range(len(rows))))
    value = np.array([getattr(row, column) for row in rows], dtype=float)
    figure, axis = plt.subplots(figsize=(9, 4.5))
    batteries = sorted({row.battery for row in rows if row.battery})
    if batteries:
        for battery in batteries:
            picked = [i for i, row in enumerate(rows) if row.battery == battery]
            axis.plot([x[i] for i in picked], value[picked], 'o', ms=4, label=battery)
        unnamed = [i for i, row in enumerate(rows) if not row.battery]
        if unnamed:
            axis.plot([x[i] for i in unnamed], value[unnamed], 'o', ms=4, color='k', mfc='none',
                      label='not named')
        axis.legend(title='battery', fontsize=7)
    else:
        axis.plot(x, value, 'o', ms=4, color='tab:blue', label='flight')
    flagged = [i for i, row in enumerate(rows) if getattr(row, flag)]
    axis.plot([x[i] for i in flagged], value[flagged], 'o', ms=9, mfc='none',
              color='tab:red', label='flagged')
    for i in flagged:
        axis.annotate(rows[i].name, (x[i], value[i]), fontsize=7, xytext=(4, 4),
                      textcoords='offset points')
    axis.axhline(float(np.nanmedian(value)) if np.any(np.isfinite(value)) else 0.0,
                 color='grey', lw=0.8, ls='--')
    _dress(axis, title, 'date' if dated else 'flight', ylabel, legend=False)
    figure.autofmt_xdate()
    figure.tight_layout()
    return _png(figure)
