"""
Replay's CSV: its columns, and a row per battery update with the summary's sums.

A row holds what the node publishes at that battery sample (:mod:`.samples`'
``BatteryUpdate``) beside the latest velocity. ``uav-power replay`` writes one per battery
update the estimator gives (:mod:`uav_power_estimator.jobs.replay`). This module is on
the per-message path, so it is compiled with the estimator (:mod:`.compiled`).
"""

import math
from typing import Optional, Tuple, Union

from .airborne import in_the_air
from .samples import BatteryUpdate, VelocityUpdate

#: CSV columns of ``uav-power replay``, in order.
REPLAY_COLUMNS = ('stamp_s', 'horizontal_speed_mps', 'vertical_speed_mps',
                  'measured_power_w', 'predicted_power_w', 'time_remaining_s',
                  'range_remaining_m')

#: The columns ``--mission`` adds after them, in Wh (empty where undefined), and the leg
#: of the plan's per-leg table being flown (from 1, as ``plan`` numbers them; empty
#: without a position).
MISSION_COLUMNS = ('mission_energy_remaining_wh', 'return_energy_wh', 'return_margin_wh',
                   'mission_leg')

#: The columns of the learning, last: the learned model's power at the latest velocity,
#: and the power the time remaining divides the usable energy by.
LEARNING_COLUMNS = ('adapted_power_w', 'power_estimate_w')

#: The last column: the usable energy, Wh, that time_remaining_s divides by
#: power_estimate_w (empty when unknown).
ENDURANCE_COLUMNS = ('usable_energy_wh',)

#: The columns of the pack, after those, under the cutoff rule only (``battery.cells``
#: above 0): the tracked state of charge, the R0 in force, the loaded voltage at
#: touchdown after the rest of the mission or a return home now, and R0 as the flight's
#: current steps measure it (empty until measured).
PACK_COLUMNS = ('state_of_charge', 'internal_resistance_ohm', 'voltage_at_landing_v',
                'internal_resistance_measured_ohm')

#: The columns of the wind learned in flight, last, with ``learning.wind_sd_mps`` above 0:
#: east and north, m/s, ENU (empty until observable).
WIND_COLUMNS = ('wind_east_mps', 'wind_north_mps')

_NAN = math.nan
_isfinite = math.isfinite
#: A cell: a float, or the leg's number, an int written as one ('3', not '3.0').
Cell = Union[int, float]
#: The row's velocity cells before the first velocity sample: empty.
_NO_VELOCITY = VelocityUpdate(_NAN, _NAN, _NAN, True)


def replay_columns(*, mission: bool, pack: bool = False, wind: bool = False
                   ) -> Tuple[str, ...]:
    """Return a replay's CSV columns: with a mission or without, the pack's, the wind's."""
    return (REPLAY_COLUMNS + (MISSION_COLUMNS if mission else ()) + LEARNING_COLUMNS
            + ENDURANCE_COLUMNS + (PACK_COLUMNS if pack else ())
            + (WIND_COLUMNS if wind else ()))


def csv_line(values: Tuple[Cell, ...]) -> str:
    """Return one CSV line of floats: shortest round-trip text, empty where not finite."""
    return ','.join([repr(value) if _isfinite(value) else '' for value in values]) + '\n'


class ReplayRows:
    """
    Turns battery updates into replay's CSV lines (:func:`replay_columns`' columns).

    It sums what the replay's summary says of the rows in the air (the airborne rule of
    :mod:`.airborne`): the measured and predicted energies (trapezoids over consecutive
    such rows) and the absolute percentage errors of the prediction.
    """

    def __init__(self, *, mission: bool, pack: bool, wind: bool) -> None:
        """Write the columns of a mission, of the pack and of the wind, as asked."""
        self.mission, self.pack, self.wind = mission, pack, wind
        self.rows = 0
        self.airborne_rows = 0
        self.measured_energy_j = 0.0
        self.predicted_energy_j = 0.0
        self.ape_sum = 0.0
        self._previous = False
        self._previous_stamp_s = self._previous_measured_w = self._previous_predicted_w = _NAN

    def line(self, stamp_s: float, velocity: Optional[VelocityUpdate], update: BatteryUpdate,
             wind_enu: Tuple[float, float]) -> str:
        """
        Return the CSV line of one battery update, and score it.

        :param stamp_s: the battery sample's stamp.
        :param velocity: the estimator's latest velocity update (None before any).
        :param update: what the estimator gave for the sample.
        :param wind_enu: the learned wind (written with ``wind`` only).
        """
        if velocity is None:
            velocity = _NO_VELOCITY
        measured, predicted = update.measured_power_w, velocity.predicted_power_w
        row: Tuple[Cell, ...] = (
            stamp_s, velocity.horizontal_speed_mps, velocity.vertical_speed_mps,
            measured, predicted, update.time_remaining_s, update.range_remaining_m)
        if self.mission:
            row += (update.mission_energy_remaining_j / 3600.0,
                    update.return_energy_j / 3600.0, update.return_margin_j / 3600.0,
                    update.mission_leg + 1 if update.mission_leg >= 0 else _NAN)
        row += (update.adapted_power_w, update.power_estimate_w,
                update.usable_energy_j / 3600.0)
        if self.pack:
            row += (update.state_of_charge, update.internal_resistance_ohm,
                    update.voltage_at_landing_v, update.internal_resistance_measured_ohm)
        if self.wind:
            row += wind_enu
        self.rows += 1
        # The summary scores the rows in the air only.
        if in_the_air(measured, predicted):
            if self._previous:
                dt = stamp_s - self._previous_stamp_s
                self.measured_energy_j += 0.5 * (measured + self._previous_measured_w) * dt
                self.predicted_energy_j += 0.5 * (predicted + self._previous_predicted_w) * dt
            self._previous = True
            self._previous_stamp_s = stamp_s
            self._previous_measured_w, self._previous_predicted_w = measured, predicted
            self.ape_sum += abs(predicted - measured) / measured
            self.airborne_rows += 1
        else:
            self._previous = False
        return csv_line(row)


__all__ = ['csv_line', 'ENDURANCE_COLUMNS', 'LEARNING_COLUMNS', 'MISSION_COLUMNS',
           'PACK_COLUMNS', 'REPLAY_COLUMNS', 'replay_columns', 'ReplayRows', 'WIND_COLUMNS']
