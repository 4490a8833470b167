"""
The fleet's report: each flight against the fleet model, the summary, plots and table.

The arithmetic of the figures and flags is :mod:`...core.fleet_report`'s.
"""

from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .job import FleetJob, FlightOutcome
from .store import SampleStore
from ..fit import Reduced
from ...core.battery_fit import PackFlight
from ...core.config import build_power_model, config_from_mapping
from ...core.fleet_report import (
    battery_reason, flag_flights, flag_resistance, likely_reason, MIN_BIAS_SD_PCT,
    MIN_RESISTANCE_SD_FRACTION, model_figures, percentiles)
from ...core.optimal_speeds import optimal_speeds
from ...core.pack_health import pack_health


#: The figures of ``uav-power fleet`` in its plots folder, in :func:`fleet_plot`'s order.
FLEET_PLOTS = ('energy_bias_by_date.png', 'wh_per_km.png', 'battery_resistance_by_date.png',
               'battery_capacity_by_date.png', 'battery_cycles_by_pack.png')


def fleet_plot(rows: Sequence['FleetRow'], which: int) -> bytes:
    """
    Draw the report's figure ``FLEET_PLOTS[which]`` as PNG (:func:`.plots.fleet_figure`).

    A worker runs it: the client passes this function, so that it never loads matplotlib.
    """
    from ..plots import fleet_figure
    return fleet_figure(rows, which)


def parquet_table(rows: Sequence['FleetRow']) -> bytes:
    """Return the rows as a Parquet file's bytes (pyarrow), :data:`ROW_COLUMNS` in order."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pa.Table.from_pylist([{c: getattr(row, c) for c in ROW_COLUMNS} for row in rows])
    buffer = pa.BufferOutputStream()
    pq.write_table(table, buffer)
    return bytes(buffer.getvalue().to_pybytes())


@dataclass
class FleetRow:
    """One flight of the report (see docs/fleet.md for each column)."""

    name: str
    file: str
    date: str
    battery: str
    airframe: str
    payload_kg: float
    duration_s: float
    airborne_s: float
    distance_m: float
    energy_wh: float
    wh_per_km: float
    mean_power_w: float
    mean_speed_mps: float
    samples: int
    power_mape_pct: float = math.nan
    energy_bias_pct: float = math.nan
    hover_bias_pct: float = math.nan
    forward_bias_pct: float = math.nan
    robust_z: float = math.nan
    flagged_bias: str = ''
    flagged: bool = False
    likely_reason: str = ''
    battery_resistance_mohm: float = math.nan
    battery_resistance_z: float = math.nan
    battery_flagged: bool = False
    battery_reason: str = ''
    battery_capacity_ah: float = math.nan
    battery_cycles: float = math.nan
    pack_flagged: bool = False


#: The columns of flights.csv and flights.parquet, in order.
ROW_COLUMNS = tuple(FleetRow.__dataclass_fields__)


@dataclass
class FleetResult:
    """
    What ``uav-power fleet`` found.

    :ivar reduced: the fit (values to write, report).
    :ivar rows: one per flight read, in the fleet's order.
    :ivar failed: ``(path, reason)`` of each flight that could not be read.
    :ivar summary: the fitted hover power and best-range speed with their spread.
    :ivar worker_peak_mb: the largest peak memory a worker reported.
    :ivar fit_samples: the samples the fit used.
    :ivar seconds: wall time of each step: ``map`` (reading the flights) and ``reduce``
        (the fit, the rows and the summary); ``uav-power fleet`` adds ``outputs``.
    :ivar cpu_seconds: the client's CPU time (every thread's) in each of those steps.
    """

    reduced: Reduced
    rows: List[FleetRow]
    failed: List[Tuple[str, str]]
    summary: Dict[str, Any] = field(default_factory=dict)
    worker_peak_mb: float = math.nan
    fit_samples: int = 0
    seconds: Dict[str, float] = field(default_factory=dict)
    cpu_seconds: Dict[str, float] = field(default_factory=dict)


def flight_rows(outcomes: Sequence[FlightOutcome], store: SampleStore, reduced: Reduced,
                job: FleetJob, flag_sd: float) -> List[FleetRow]:
    """Return each read flight's row against the fleet model of its payload, flagged."""
    models: Dict[float, Any] = {}
    rows, figures = [], []
    for outcome in outcomes:
        payload = outcome.payload_kg
        if payload not in models:
            models[payload] = build_power_model(config_from_mapping(
                dict(reduced.values, **{'airframe.payload_kg': max(payload, 0.0)}),
                source=job.source))
        air = store.get(outcome.index)
        predicted = models[payload].power_array(air.horizontal_speed_mps,
                                                air.vertical_speed_mps)[0]
        fit = model_figures(air, np.asarray(predicted, dtype=np.float64))
        figures.append(fit)
        f = outcome.figures
        assert f is not None
        rows.append(FleetRow(
            Path(outcome.path.rstrip('/')).name, outcome.path, outcome.date,
            outcome.battery, job.source, payload, outcome.duration_s, f.airborne_s,
            f.distance_m, f.energy_wh, f.wh_per_km, f.mean_power_w, f.mean_speed_mps,
            f.samples, fit.power_mape_pct, fit.energy_bias_pct, fit.hover_bias_pct,
            fit.forward_bias_pct))
    z, which, flagged = flag_flights(figures, k=flag_sd)
    hover = percentiles([f.hover_bias_pct for f in figures])['p50']
    forward = percentiles([f.forward_bias_pct for f in figures])['p50']
    for row, fit, score, bias, flag in zip(rows, figures, z, which, flagged):
        row.robust_z = float(score)
        row.flagged_bias = bias
        row.flagged = bool(flag)
        if flag:
            row.likely_reason = likely_reason(fit, bias, hover, forward)
    resistance = [outcome.battery_resistance_mohm for outcome in outcomes]
    fleet_mohm = percentiles(resistance)['p50']
    scores, flags = flag_resistance(resistance, k=flag_sd)
    for row, value, score, flag in zip(rows, resistance, scores, flags):
        row.battery_resistance_mohm = float(value)
        row.battery_resistance_z = float(score)
        row.battery_flagged = bool(flag)
        if flag:
            row.battery_reason = battery_reason(value, fleet_mohm, float(score))
            if row.flagged and row.energy_bias_pct > 0.0:  # its larger current loses more
                row.likely_reason += (f'; and its pack sags more than the median pack '
                                      f'({value:.0f} mOhm)')
    return rows


def _level_curve(model: Any) -> Callable[[Any], Any]:
    """Return the level-flight power curve of a model."""
    return lambda v: model.power_array(v, 0.0)[0]


def pack_rows(rows: Sequence[FleetRow], packs: Sequence[Optional[PackFlight]],
              reduced: Reduced, flag_sd: float) -> Dict[str, Any]:
    """
    Return each pack's health (:func:`..core.pack_health.pack_health`) for the report.

    Each row gets its flight's capacity (the charge drawn over its fall of charge) and
    whether its pack is flagged.
    """
    fleet = config_from_mapping(reduced.values).battery.circuit()
    health = pack_health(packs, [row.battery_resistance_mohm for row in rows], fleet=fleet,
                         k=flag_sd)
    for row, record in zip(rows, packs):
        if record is not None:
            fall = record.soc_start - record.soc_end
            if math.isfinite(fall) and fall > MIN_FALL:
                row.battery_capacity_ah = record.total_ah / fall
                row.battery_cycles = fall
        row.pack_flagged = bool(row.battery in health and health[row.battery].flagged)
    return {name: pack.document() for name, pack in health.items()}


#: A flight's own capacity is told when its charge falls by more than this.
MIN_FALL = 0.02


def fleet_summary(rows: Sequence[FleetRow], reduced: Reduced, flag_sd: float) -> Dict[str, Any]:
    """
    Return the fitted hover power and best-range speed with their spread over flights.

    The hover power's spread: the fleet model's, times each flight's measured over
    predicted energy in hover. The best-range speed's: the fleet model's at each flight's
    weight (its payload); its energy per metre's: times each flight's forward-flight ratio.
    """
    speeds: Dict[float, Tuple[float, float]] = {}
    for payload in sorted({row.payload_kg for row in rows}):
        config = config_from_mapping(dict(reduced.values,
                                          **{'airframe.payload_kg': max(payload, 0.0)}))
        model = build_power_model(config)
        best = optimal_speeds(_level_curve(model), config.airframe.max_forward_speed_mps)
        speeds[payload] = (best.max_range_speed_mps, best.max_range_energy_per_metre_j)
    base = config_from_mapping(reduced.values)
    model = build_power_model(base)
    best = optimal_speeds(_level_curve(model), base.airframe.max_forward_speed_mps)
    by_battery: Dict[str, List[float]] = {}
    for row in rows:
        if row.battery and math.isfinite(row.battery_resistance_mohm):
            by_battery.setdefault(row.battery, []).append(row.battery_resistance_mohm)
    return {
        'flights': len(rows), 'flagged': sum(row.flagged for row in rows),
        'never_in_the_air': [row.name for row in rows if row.samples == 0],
        'battery_flagged': sum(row.battery_flagged for row in rows),
        'battery_flag_rule': f'an internal resistance more than {flag_sd:g} robust SD (1.4826 '
                             f'MAD, at least {100 * MIN_RESISTANCE_SD_FRACTION:g} % of the '
                             "median) above the fleet's median",
        'battery_resistance_mohm_over_flights': percentiles(
            [row.battery_resistance_mohm for row in rows]),
        'battery_resistance_mohm_by_battery': {
            battery: {'flights': len(values), 'median': float(np.median(values))}
            for battery, values in sorted(by_battery.items())},
        'flag_rule': f'a bias (energy, hover or forward) more than {flag_sd:g} robust SD '
                     f"(1.4826 MAD, at least {MIN_BIAS_SD_PCT:g} %) from the fleet's median",
        'hover_power_w': model.hover_power_w,
        'hover_power_w_over_flights': percentiles(
            [model.hover_power_w * (1.0 + row.hover_bias_pct / 100.0) for row in rows]),
        'best_range_speed_mps': best.max_range_speed_mps,
        'max_forward_speed_mps': base.airframe.max_forward_speed_mps,
        'best_range_speed_mps_over_flights': percentiles(
            [speeds[row.payload_kg][0] for row in rows]),
        'best_range_energy_j_per_m': best.max_range_energy_per_metre_j,
        'best_range_energy_j_per_m_over_flights': percentiles(
            [speeds[row.payload_kg][1] * (1.0 + row.forward_bias_pct / 100.0)
             for row in rows]),
    }
