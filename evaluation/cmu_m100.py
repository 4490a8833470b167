#!/usr/bin/env python3
"""
Convert, fit and evaluate on the CMU DJI Matrice 100 flights; print the tables.

Split rule (documented, not by hand): a flight is for evaluation when its number is a
multiple of 5, or when it flew a route other than route 5 (routes 1, 3 and 4: "routes the
fit never saw"); every other flight is for fitting. Ground tests (flights 211 to 219)
never fly and are left out. Whole flights only: no flight has samples on both sides.

Metrics, on the evaluation flights, over samples more than 7 m above take-off (as
Choudhry et al., ICRA 2021, on this data): power MAPE per flight averaged over flights;
|E_predicted - E_measured| / E_measured per flight averaged over flights; binned MAE and
RMSE per regime against per-bin medians (the paper's Table 2). Samples whose measured
power is below a fifth of the flight's median airborne power are current-sensor dropouts
(no quadcopter stays aloft on a fifth of its cruise power) and are left out of every
model's metrics alike.

The terms beyond the paper are evaluated through ``uav-power replay``'s code path (the
node's estimator) with the parameter file this script writes, exactly as the withheld
flights will be. The power lead and the acceleration window are chosen on the fitting
flights (a small grid, lowest mean per-flight MAPE), never on the evaluation flights.

Usage: python evaluation/cmu_m100.py --data ../shared/data/cmu_m100
       [--work DIR] [--write-config config/dji_matrice100.yaml]
"""

import argparse
import csv
from dataclasses import dataclass
import math
from pathlib import Path
import shutil
import sys
import tempfile
import time
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from battery_days import circuit_values, fit_m100_circuit, read_pack_flights  # noqa: I100
from uav_power_estimator.cli.common import report_error
from uav_power_estimator.core.battery_parameters import curve_key
from uav_power_estimator.core.calibration import calibrate
from uav_power_estimator.core.config import (
    config_from_mapping, read_parameter_file)
from uav_power_estimator.core.dataset import (
    AlignedFlight, classify, concatenate)
from uav_power_estimator.core.errors import ParameterError
from uav_power_estimator.core.evaluation import (
    binned_metrics, flight_errors, metric_mask, MIN_HEIGHT_M)
from uav_power_estimator.core.fitting import FitOptions, predict_proposed
from uav_power_estimator.core.liu2017 import liu2017_power
from uav_power_estimator.core.regimes import (
    BIN_WIDTH, regime_mask, speed_axis)
from uav_power_estimator.core.yamlfile import (
    read_parameter_notes, write_parameter_file)
from uav_power_estimator.datasets.cmu_m100 import (
    available_flights, convert_flight, DatasetError, FlightInfo, GROUND_TESTS, IMU_TOPIC,
    is_evaluation, read_flight_sheet, SEEN_ROUTES, TB47D_ENERGY_WH, TB47D_NOMINAL_V)
from uav_power_estimator.jobs.choose import (
    choose, NO_LEAD, power_mape, ScoredFlight, Stage, STAGES)
from uav_power_estimator.jobs.fit import learning_prior
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.bags.reader import BagError
from uav_power_estimator.sources.flights import read_flight

ROOT = Path(__file__).resolve().parents[1]

BASE = ROOT / 'config' / 'dji_matrice100_base.yaml'
#: The vertical variant the shipped file is fitted with (see :func:`fit_shipped`).
SHIPPED_VARIANT = 'continuous'


def add_data_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options every CMU script takes: ``--data`` and ``--work``."""
    parser.add_argument('--data', required=True, help='the CMU Matrice 100 folder')
    parser.add_argument('--work', help='folder for the converted bags and plans (kept; '
                        'default a temporary one)')


def work_folder(work: Optional[str]) -> Tuple[Path, Optional[tempfile.TemporaryDirectory]]:
    """Return the folder for the converted bags: ``--work``, kept, or a temporary one."""
    context = tempfile.TemporaryDirectory() if not work else None
    folder = Path(work or context.name)
    folder.mkdir(parents=True, exist_ok=True)
    return folder, context


def convert_flights(data: Path, work: Path, sheet) -> Dict[int, Path]:
    """
    Convert every flight but the ground tests to a bag in ``work`` (kept ones reused).

    A kept bag written before the converter wrote the IMU is written again.
    """
    bags = {}
    for flight in available_flights(data):
        if flight in GROUND_TESTS:
            continue
        out = work / f'flight_{flight:03d}'
        metadata = out / 'metadata.yaml'
        if out.exists() and (not metadata.exists()
                             or IMU_TOPIC not in metadata.read_text(encoding='utf-8')):
            shutil.rmtree(out)
        if not out.exists():
            convert_flight(data, flight, out, sheet=sheet)
        bags[flight] = out
    return bags


def converted_flights(data: Path, work: Optional[str]
                      ) -> Tuple[Dict[int, FlightInfo], Dict[int, Path],
                                 Optional[tempfile.TemporaryDirectory]]:
    """
    Read the flight sheet and convert the flights to bags (:func:`convert_flights`).

    :param work: the folder of the bags, kept; None: a temporary folder.
    :returns: the sheet, the bags by flight, and the temporary folder to keep alive.
    """
    sheet = read_flight_sheet(data)
    folder, context = work_folder(work)
    return sheet, convert_flights(data, folder, sheet), context


#: The choices of the shipped file's fit (:mod:`uav_power_estimator.jobs.choose`): the
#: power lead on every fitting flight, the thrust's exponent and then the learning's
#: settings on every :data:`THRUST_STRIDE`-th (``uav-power fit --choose``'s three stages).
LEAD, THRUST, LEARNING = STAGES['lead'], STAGES['thrust'], STAGES['learning']
#: The note on a knot of the cell curve that the fitting flights hardly reach.
EXTRAPOLATED_NOTE = ('Extrapolated: the fitting flights hardly reach this state of charge, so '
                     'it leans on the generic curve.')
THRUST_STRIDE = 2


@dataclass
class ShippedFit:
    """
    The shipped file's fit (what ``--write-config`` writes), made on some flights only.

    :ivar values: the file's values.
    :ivar trial: the values the lead was chosen with (the fit, the kinetic-energy term and
        the battery; the ratio and the learning's prior not yet set).
    :ivar chosen: the lead and the window chosen (the thrust's exponent is in ``values``).
    """

    values: Dict[str, object]
    trial: Dict[str, object]
    chosen: Dict[str, float]
    samples: AlignedFlight
    options: FitOptions
    regimes_fit: object
    generic_fit: object


def replay_columns(values: Dict[str, object], numbers, flights: Dict[int, AlignedFlight],
                   bags: Dict[int, Path], sheet: Dict[int, FlightInfo], out_csv: Path,
                   columns: Tuple[str, ...]) -> Dict[int, Dict[str, np.ndarray]]:
    """Replay flights with ``values`` (each with its payload); ``columns`` at their samples."""
    tables = {}
    for flight in numbers:
        config = config_from_mapping(dict(values, **{
            'airframe.payload_kg': sheet[flight].payload_kg}))
        replay_bag(bags[flight], config, out_csv)
        with open(out_csv, newline='', encoding='utf-8') as stream:
            rows = {float(r['stamp_s']): [float(r[c] or 'nan') for c in columns]
                    for r in csv.DictReader(stream)}
        missing = [math.nan] * len(columns)
        at = np.array([rows.get(t, missing) for t in flights[flight].stamp_s],
                      dtype=np.float64).reshape(-1, len(columns))
        tables[flight] = {c: at[:, i] for i, c in enumerate(columns)}
    return tables


def replay_predictions(values: Dict[str, object], numbers, flights: Dict[int, AlignedFlight],
                       bags: Dict[int, Path], sheet: Dict[int, FlightInfo], out_csv: Path, *,
                       column: str = 'predicted_power_w') -> Dict[int, np.ndarray]:
    """Replay flights with ``values`` (each with its payload); ``column`` at their samples."""
    return {flight: table[column] for flight, table in replay_columns(
        values, numbers, flights, bags, sheet, out_csv, (column,)).items()}


def mean_mape(predictions: Dict[int, np.ndarray], flights: Dict[int, AlignedFlight]) -> float:
    """Return the mean over flights of the power MAPE % on the samples that count."""
    errors = []
    for flight, predicted in predictions.items():
        s = flights[flight]
        mask = metric_mask(s)
        errors.append(power_mape(s.stamp_s[mask], s.measured_power_w[mask], predicted[mask]))
    return float(np.nanmean(errors))


def fit_shipped(flights: Dict[int, AlignedFlight], bags: Dict[int, Path],
                sheet: Dict[int, FlightInfo], fit_set, base_values: Dict[str, object],
                work: Path, *, learning: Optional[Stage] = LEARNING,
                log: Callable[[str], None] = print) -> ShippedFit:
    """
    Fit the shipped file's way on ``fit_set`` alone: every choice is made on those flights.

    The paper's plain least squares (``uav-power fit``'s default is the robust soft_l1
    loss), the generic 3-D fit (B5), the kinetic-energy term, the power lead and the
    acceleration window chosen by replay (lowest mean per-flight MAPE), the
    measured/predicted ratio pinned at 1, the learning's prior, and the thrust's exponent
    chosen by replay (:data:`THRUST`, the file as it stands then, learning on), then the
    learning's settings (``learning``; None: the file's).
    """
    samples = concatenate([flights[f].select(metric_mask(flights[f])) for f in fit_set])
    # The shipped file is fitted on (S) as printed, less the double count: its fitted
    # C7..C9 place the descent on the flights. The base file's momentum variant is for its
    # physical coefficients ((O) as printed puts their slow descent above hover).
    base_values = dict(base_values, **{'model.vertical_variant': SHIPPED_VARIANT})
    base = config_from_mapping(base_values, source=str(BASE))
    options = FitOptions(variant=base.vertical_variant, loss='linear')
    regimes_fit = calibrate(samples, base, options=options, write='regimes')
    generic_fit = calibrate(samples, base, options=options, write='generic')
    # Beyond the paper, through the replay path (the node's estimator).
    trial = dict(base_values)
    trial.update(generic_fit.values)
    trial.update({'battery.energy_wh': TB47D_ENERGY_WH,
                  'battery.nominal_voltage_v': TB47D_NOMINAL_V})
    values, (report,) = choose(trial, scored_flights(fit_set, flights, bags, sheet), (LEAD,),
                               log=log)
    chosen = dict(report['chosen'] or {})
    # The fit is its own correction: on the fitting flights, the measured/predicted
    # ratio made the endurance's consumption rate worse than the fitted model alone
    # (evaluation/px4_comparison.py --flights fitting, with and without
    # --param estimator.ratio_min=0.5 --param estimator.ratio_max=2.0: 4.67 against
    # 4.01 % at 30 s, 3.22 against 2.59 % to landing), so the file pins it at 1.
    values.update({'estimator.ratio_min': 1.0, 'estimator.ratio_max': 1.0})
    # The learning's prior: how far the fitting flights differ from the fitted model.
    sizes = [int(np.count_nonzero(metric_mask(flights[f]))) for f in fit_set]
    values.update(learning_prior(samples, sizes, generic_fit.proposed,
                                 variant=base.vertical_variant))
    values['model.reference_density_kgpm3'] = base.air_density_kgpm3
    stages = (THRUST,) if learning is None else (THRUST, learning)
    values, _ = choose(values, scored_flights(list(fit_set)[::THRUST_STRIDE], flights, bags,
                                              sheet), stages, log=log)
    return ShippedFit(values, trial, chosen, samples, options, regimes_fit, generic_fit)


def scored_flights(numbers, flights: Dict[int, AlignedFlight], bags: Dict[int, Path],
                   sheet: Dict[int, FlightInfo]) -> List[ScoredFlight]:
    """Return the flights as a choice scores them: their samples that count (metric_mask)."""
    out = []
    for flight in numbers:
        s = flights[flight]
        mask = metric_mask(s)
        out.append(ScoredFlight(str(bags[flight]), sheet[flight].payload_kg, s.stamp_s[mask],
                                s.measured_power_w[mask]))
    return out


def _binned(regime: str, samples: AlignedFlight, predicted: np.ndarray) -> Dict[str, float]:
    rows = regime_mask(classify(samples), regime)
    part = samples.select(rows)
    metrics = binned_metrics(speed_axis(regime, part), part.measured_power_w, predicted[rows],
                             width=BIN_WIDTH[regime],
                             min_samples=FitOptions().min_bin_samples)
    return {'mae': metrics['binned_mae_w'], 'rmse': metrics['binned_rmse_w']}


def main() -> int:
    """Run the evaluation and print its tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    add_data_arguments(parser)
    parser.add_argument('--write-config', help='write the fitted airframe file here')
    args = parser.parse_args()
    data = Path(args.data)
    started = time.perf_counter()
    sheet = read_flight_sheet(data)
    work, work_context = work_folder(args.work)
    bags = convert_flights(data, work, sheet)
    print(f'{len(bags)} flights converted in {time.perf_counter() - started:.0f} s')

    base_values = read_parameter_file(BASE)
    flights: Dict[int, AlignedFlight] = {}
    for flight, bag in bags.items():
        values = dict(base_values, **{'airframe.payload_kg': sheet[flight].payload_kg})
        flights[flight] = read_flight(bag, config_from_mapping(values)).samples
    fit_set = [f for f in flights if not is_evaluation(f, sheet[f].route)]
    eval_set = [f for f in flights if is_evaluation(f, sheet[f].route)]
    unseen = [f for f in eval_set if sheet[f].route not in SEEN_ROUTES]
    print(f'fit on {len(fit_set)} flights, evaluate on {len(eval_set)} '
          f'({len(unseen)} on unseen routes: {", ".join(map(str, unseen))})')

    fitted = fit_shipped(flights, bags, sheet, fit_set, base_values, work)
    # The pack's circuit, on the fitting flights' battery records (battery_days.py).
    circuit = fit_m100_circuit(list(read_pack_flights(data, fit_set).values()))
    fitted.values.update(circuit_values(circuit))
    print(f'circuit on {circuit.flights} flights: rms {circuit.rms_v:.3f} V, extrapolated '
          f'knots {list(circuit.extrapolated_knots)}')
    samples, options = fitted.samples, fitted.options
    regimes_fit, generic_fit = fitted.regimes_fit, fitted.generic_fit
    print(f'fitted on {len(samples)} samples in {time.perf_counter() - started:.0f} s')

    def proposed(result, *, payload=True) -> Callable[[AlignedFlight], np.ndarray]:
        c = result.proposed

        def predict(s: AlignedFlight) -> np.ndarray:
            weight = s.weight_n if payload else np.full_like(s.weight_n,
                                                             c.reference_weight_n)
            return predict_proposed(c.forward, c.ascent, c.descent, s.horizontal_speed_mps,
                                    s.vertical_speed_mps, weight / c.reference_weight_n,
                                    variant=options.variant)
        return predict

    liu = generic_fit.liu2017
    constant = float(np.mean(samples.measured_power_w))
    models: Dict[str, Callable[[AlignedFlight], np.ndarray]] = {
        "paper's per-regime fit (Q, R, S)": proposed(regimes_fit),
        'generic 3-D fit (B5)': proposed(generic_fit),
        'generic, payload ignored': proposed(generic_fit, payload=False),
        'Liu 2017, refitted': lambda s: liu2017_power(liu, s.weight_n, s.horizontal_speed_mps,
                                                      s.vertical_speed_mps),
        'constant power': lambda s: np.full(s.stamp_s.shape, constant),
    }

    ke_name = 'generic + kinetic energy (replay)'
    improved_name = 'improved: + kinetic energy + power lead (replay)'
    replayed = {name: replay_predictions(dict(fitted.trial, **settings), eval_set, flights,
                                         bags, sheet, work / 'replay.csv')
                for name, settings in ((ke_name, NO_LEAD),
                                       (improved_name, fitted.chosen))}
    models[ke_name] = None
    models[improved_name] = None

    print()
    header = (f'{"model":52s} {"MAPE %":>7s} {"energy %":>8s} {"unseen MAPE":>11s} '
              f'{"unseen energy":>13s}  binned MAE/RMSE W: forward, ascent, descent')
    print(header)
    print('-' * len(header))
    results = {}
    for name, predict in models.items():
        per_flight, pooled_s, pooled_p = {}, [], []
        for flight in eval_set:
            s = flights[flight]
            mask = metric_mask(s)
            if np.count_nonzero(mask) < 20:
                continue
            p = replayed[name][flight] if predict is None else predict(s)
            per_flight[flight] = flight_errors(s.stamp_s[mask], s.measured_power_w[mask],
                                               p[mask])
            pooled_s.append(s.select(mask))
            pooled_p.append(p[mask])
        all_s, all_p = concatenate(pooled_s), np.concatenate(pooled_p)
        mape = np.mean([v[0] for v in per_flight.values()])
        energy = np.mean([v[1] for v in per_flight.values()])
        u_mape = np.mean([per_flight[f][0] for f in unseen if f in per_flight])
        u_energy = np.mean([per_flight[f][1] for f in unseen if f in per_flight])
        binned = [_binned(r, all_s, all_p) for r in ('forward', 'ascent', 'descent')]
        cells = ', '.join(f'{b["mae"]:.1f}/{b["rmse"]:.1f}' for b in binned)
        print(f'{name:52s} {mape:7.2f} {energy:8.2f} {u_mape:11.2f} {u_energy:13.2f}  {cells}')
        results[name] = (mape, energy, u_mape, u_energy, per_flight)
    print()
    print('anchors (Choudhry et al., per-sample MAPE on their test flights): Liu 12.70 %, '
          'TCN 9.06 %; random routes: 14.05 % and 10.38 %')
    best = results[improved_name]
    print('per-flight, improved model: ' + ', '.join(
        f'{f}: {v[0]:.1f}/{v[1]:.1f}' for f, v in sorted(best[4].items())))
    if args.write_config:
        header_lines = [
            'DJI Matrice 100, fitted on the CMU data set (Rodrigues et al., Sci. Data 8, 155,',
            '2021; doi:10.1184/R1/12683453, CC BY 4.0) by evaluation/cmu_m100.py:',
            f'{len(fit_set)} flights, {len(samples)} samples above {MIN_HEIGHT_M:g} m; '
            'generic 3-D fit (B5) with the',
            "kinetic-energy term, the power lead, the thrust exponent and the learning's",
            'settings chosen on the fitting flights. The physical parameters and their',
            'sources come from config/dji_matrice100_base.yaml.',
            "battery.*: the pack's circuit, fitted on the fitting flights' voltage, current",
            "and the flight sheet's charges (evaluation/battery_days.py). mission.*: how it",
            "flies its missions and the plans' error model, fitted on the same flights by",
            'evaluation/mission_energy.py --write-config.',
            'Each key: meaning [unit] (default).']
        pinned = ('Pinned at 1 with the other bound: on the fitting flights the fitted model '
                  'alone predicts the consumption better than with the ratio '
                  '(evaluation/px4_comparison.py).')
        notes = dict(read_parameter_notes(BASE), **{
            'estimator.ratio_min': pinned, 'estimator.ratio_max': pinned,
            'model.reference_density_kgpm3': 'The density of the fit '
                                             '(airframe.air_density_kgpm3 of the base file).'})
        for knot in circuit.extrapolated_knots:
            notes[curve_key(knot)] = EXTRAPOLATED_NOTE
        # The base file's sources of the physical parameters go along.
        write_parameter_file(args.write_config, fitted.values, header=header_lines,
                             notes=notes)
        print(f'wrote {args.write_config}')
    print(f'total {time.perf_counter() - started:.0f} s')
    if work_context is not None:
        work_context.cleanup()
    return 0


def run_reporting_errors(entry: Callable[[], int], prog: str) -> int:
    """Run a benchmark's main; a bad input is one line on stderr and exit code 2."""
    try:
        return entry()
    except (DatasetError, BagError, ParameterError, OSError) as error:
        return report_error(prog, error)


if __name__ == '__main__':
    sys.exit(run_reporting_errors(main, 'cmu_m100.py'))
