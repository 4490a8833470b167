"""
The pack's circuit in ``uav-power fit`` and ``uav-power fleet``: from flights as read.

Each flight read gives its battery record (:func:`pack_flight_of`): the accepted battery
samples' voltage and current (the measured power over the voltage) and the state of
charge at its start and its end. Those come from the bag's metadata
(``state_of_charge_start`` and ``state_of_charge_end``, which ``import-cmu`` writes from
the flight sheet), else from the battery's own percentage (its first and last). The
circuit is then fitted by :func:`..core.battery_fit.fit_pack` and written as
``battery.*`` (:func:`circuit_values`), with what it rests on in the report.
"""

import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..core.battery_fit import fit_pack, PackFit, PackFlight
from ..core.battery_parameters import CURVE_KEYS
from ..core.namespaces import BatterySettings
from ..sources.bags.metadata import (
    bag_custom_data, BATTERY_ID_KEY, SOC_END_KEY, SOC_START_KEY)
from ..sources.flights import FlightData
from ..sources.logs.flight_log import is_flight_log


def _sheet_level(custom: Mapping[str, str], key: str) -> float:
    try:
        value = float(custom.get(key, 'nan'))
    except ValueError:
        return math.nan
    return value if 0.0 <= value <= 1.0 else math.nan


def _ends(percentage: np.ndarray) -> Tuple[float, float]:
    valid = percentage[np.isfinite(percentage) & (percentage >= 0.0) & (percentage <= 1.0)]
    return (float(valid[0]), float(valid[-1])) if valid.size else (math.nan, math.nan)


def pack_flight_of(flight: FlightData, *, day: str = '') -> Optional[PackFlight]:
    """Return a flight's battery record, or None without voltage, current or a start."""
    if flight.battery_voltage is None or flight.battery_power_w is None:
        return None
    stamps, volts = flight.battery_voltage
    power = flight.battery_power_w
    with np.errstate(invalid='ignore', divide='ignore'):
        current = power / volts
    keep = np.isfinite(stamps) & np.isfinite(volts) & np.isfinite(current) & (volts > 0.0)
    if np.count_nonzero(keep) < 10:
        return None
    custom = {} if is_flight_log(flight.path) else bag_custom_data(flight.path)
    start = _sheet_level(custom, SOC_START_KEY)
    end = _sheet_level(custom, SOC_END_KEY)
    if not math.isfinite(start) and flight.battery_percentage is not None:
        start, gauge_end = _ends(flight.battery_percentage[keep])
        end = end if math.isfinite(end) else gauge_end
    if not math.isfinite(start):
        return None
    return PackFlight(time_s=stamps[keep], voltage_v=volts[keep], current_a=current[keep],
                      soc_start=start, soc_end=end, pack=custom.get(BATTERY_ID_KEY, ''),
                      day=day)


def circuit_values(fit: PackFit) -> Dict[str, Any]:
    """Return the ``battery.*`` values of a fitted circuit."""
    c = fit.circuit
    values: Dict[str, Any] = {
        'battery.cells': c.cells, 'battery.capacity_ah': round(c.capacity_ah, 4),
        'battery.internal_resistance_ohm': round(c.resistance_ohm, 5),
        'battery.branch_resistance_ohm': round(c.branch_resistance_ohm, 5),
        'battery.branch_time_constant_s': c.branch_time_constant_s,
        'battery.rest_voltage_weight': round(fit.rest_voltage_weight, 3)}
    values.update(zip(CURVE_KEYS, c.cell_curve_v))
    return values


def fit_circuit(packs: Sequence[Optional[PackFlight]], battery: BatterySettings
                ) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    """
    Fit the circuit of the flights' pack; return the values to write and the report.

    Nothing is written without ``battery.cells`` (the cells cannot be told from voltages
    alone: a half-charged 6S reads as a full 5S) or without a flight that gives its start.
    """
    usable: List[PackFlight] = [p for p in packs if p is not None]
    report: Dict[str, Any] = {'flights_with_a_start': len(usable)}
    if battery.cells <= 0:
        report['written'] = False
        report['why'] = 'battery.cells is 0 in the base file: set it to fit the circuit'
        return {}, report
    fit = fit_pack(usable, cells=battery.cells, prior_curve_v=battery.cell_curve_v,
                   capacity_prior_ah=battery.pack_capacity_ah,
                   cutoff_cell_v=battery.cutoff_cell_voltage_v)
    if fit is None:
        report['written'] = False
        report['why'] = ('no flight gives its state of charge at the start (bag metadata '
                         'state_of_charge_start or a battery percentage) with samples in the '
                         'air')
        return {}, report
    values = circuit_values(fit)
    c = fit.circuit
    report.update(written=True, flights=fit.flights, capacity_flights=fit.capacity_flights,
                  capacity_ah=c.capacity_ah, resistance_ohm=c.resistance_ohm,
                  branch_resistance_ohm=c.branch_resistance_ohm,
                  branch_time_constant_s=c.branch_time_constant_s,
                  rms_v=fit.rms_v, soc_range=list(fit.soc_range),
                  extrapolated_knots=list(fit.extrapolated_knots), notes=list(fit.notes),
                  values=values)
    return values, report


__all__ = ['circuit_values', 'fit_circuit', 'pack_flight_of']
