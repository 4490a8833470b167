"""
A fit of recorded flights, end to end but for the files: bags in, a calibration out.

``uav-power fit`` maps its arguments onto :func:`fit_bags` and writes what it returns;
the benchmarks and the fleet engine can call it the same way. Each bag is read with the
base file's values, its recorded payload and the overrides; its samples are selected
(:mod:`.core.selection`), and all the selected samples are calibrated together
(:func:`.core.calibration.calibrate`). Then the airframe's mission flying is estimated
from the same flights, and the plans' error model from the plans beside the bags
(:func:`fit_mission`).
"""

import dataclasses
from dataclasses import dataclass
import datetime as dt
import math
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .choose import CHOICE_FLIGHTS, scored_flight, Settle, settle_by_replay, Stage
from .pack_fit import fit_circuit, pack_flight_of
from ..core.battery_fit import PackFlight
from ..core.calibration import Calibration, Runner
from ..core.coefficients import FittedCoefficients
from ..core.config import apply_overrides, build_power_model, config_from_mapping, ModelConfig
from ..core.dataset import AlignedFlight, classify, concatenate
from ..core.errors import InputError
from ..core.fitting_options import FitOptions
from ..core.learning import fitted_prior, NEUTRAL
from ..core.mission.calibrate import (
    cruise_speed_limit, descent_energies, error_model, flight_kinematics, FlightKinematics,
    median_values, MIN_CLASS_FLIGHTS, MIN_FLIGHTS)
from ..core.mission.energy import (
    fastest_leg_mps, mission_energy, Physics, segment_energies, simulated_flight)
from ..core.mission.height_offset import flight_offset_m
from ..core.mission.landing_clock import clock_weight
from ..core.mission.plan import Mission, read_mission
from ..core.mission.simulate import Flight, landing
from ..core.mission.touchdown import measured_energy_j, touchdown_duration_s
from ..core.parameters import default_of
from ..core.regime_rule import Thresholds
from ..core.selection import SampleSelection, select_for_fit
from ..sources.bags.metadata import bag_custom_data, bag_payload_kg
from ..sources.flights import config_for_bag, FlightData, read_flight
from ..sources.topics import bag_topics, TopicNames


@dataclass(frozen=True)
class FitJob:
    """
    The outcome of :func:`fit_bags`.

    :ivar calibration: the fits, the report and the fitted values.
    :ivar flights: each bag as read.
    :ivar selected: each bag's selected samples, in the order of ``flights``.
    :ivar samples: all selected samples together.
    :ivar base: the base configuration the fits started from.
    :ivar values: the complete parameter values to write: the base file's, the
        overrides, the fitted ones, and the base file's payload.
    :ivar options: the fit options used.
    """

    calibration: Calibration
    flights: List[FlightData]
    selected: List[AlignedFlight]
    samples: AlignedFlight
    base: ModelConfig
    values: Dict[str, Any]
    options: FitOptions


def plan_of(bag: Union[str, Path]) -> Optional[Path]:
    """Return the mission plan recorded beside a bag (``BAG.plan``), or None."""
    path = Path(str(bag).rstrip('/') + '.plan')
    return path if path.is_file() else None


@dataclass(frozen=True)
class MissionFacts:
    """
    What one flight tells of how the airframe flies missions, read where the flight is.

    :ivar path: the flight.
    :ivar kinematics: its climb, descent and cruise statistics; None without a height.
    :ivar descent_height_m: the height its final descent starts from (NaN when none).
    :ivar descent_j: the energy of that descent.
    :ivar plan: the plan beside it (:func:`plan_of`), or None.
    :ivar plan_path: that plan's file, or ''.
    :ivar measured_j: the energy measured from take-off to touchdown.
    :ivar payload_kg: the payload the flight records, or None.
    :ivar day: the UTC date of its first sample (flights of one day share their weather:
        the error model groups by it), or ''.
    :ivar duration_s: the time from take-off to touchdown (NaN without a plan).
    :ivar height_offset_m: the pose's height less the plan's on its level legs
        (:func:`.core.mission.height_offset.flight_offset_m`; 0 without a plan).
    :ivar plan_kinematics: ``kinematics`` with the final descent in the plan's frame
        (``mission.plan_frame_height``), or None without a plan.
    """

    path: Path
    kinematics: Optional[FlightKinematics]
    descent_height_m: float
    descent_j: float
    plan: Optional[Mission]
    plan_path: str
    measured_j: float
    payload_kg: Optional[float]
    day: str = ''
    duration_s: float = math.nan
    height_offset_m: float = 0.0
    plan_kinematics: Optional[FlightKinematics] = None

    def frame(self, plan_frame: bool) -> Tuple[Optional[FlightKinematics], float]:
        """Return the kinematics and the descent's height in the pose's or the plan's frame."""
        if plan_frame and self.plan_kinematics is not None:
            return self.plan_kinematics, self.descent_height_m - self.height_offset_m
        return self.kinematics, self.descent_height_m


def mission_facts(flight: FlightData) -> MissionFacts:
    """Return what :func:`fit_mission` needs of one flight, reading its plan."""
    if not flight.has_pose:
        return MissionFacts(flight.path, None, math.nan, math.nan, None, '', math.nan,
                            bag_payload_kg(flight.path))
    plan = plan_of(flight.path)
    height, descent_j = descent_energies(flight.samples)
    speed = _commanded_speed(flight.path)
    mission = read_mission(plan) if plan is not None else None
    offset = flight_offset_m(flight.samples, mission) if mission is not None else 0.0
    return MissionFacts(
        flight.path, flight_kinematics(flight.samples, commanded_speed_mps=speed),
        height, descent_j, mission, str(plan) if plan is not None else '',
        measured_energy_j(flight.samples) if plan is not None else math.nan,
        bag_payload_kg(flight.path), flight_day(flight.samples),
        touchdown_duration_s(flight.samples) if plan is not None else math.nan, offset,
        flight_kinematics(flight.samples, commanded_speed_mps=speed, height_offset_m=offset)
        if mission is not None else None)


def flight_day(samples: AlignedFlight) -> str:
    """Return the UTC date (YYYY-MM-DD) of a flight's first sample, or '' without one."""
    if len(samples) == 0 or not math.isfinite(float(samples.stamp_s[0])):
        return ''
    stamp = dt.datetime.fromtimestamp(float(samples.stamp_s[0]), tz=dt.timezone.utc)
    return stamp.date().isoformat()


def fit_mission(facts: Sequence[MissionFacts], values: Mapping[str, Any], *,
                source: str = '', log: Callable[[str], None] = lambda line: None
                ) -> Dict[str, Any]:
    """
    Estimate how the airframe flies its missions, and the plans' energy errors.

    The ``mission.*`` kinematics come from every flight with a height
    (:func:`.core.mission.calibrate.median_values`; the commanded speed from the bag's
    ``commanded_speed_mps`` metadata). The error model sets each flight's plan beside its
    measured energy from take-off to touchdown, with the fitted airframe and kinematics;
    its 95th percentile is grouped by the flights' days
    (:func:`.core.mission.calibrate.error_model`).

    :param facts: each flight's :func:`mission_facts`.
    :returns: the report's ``mission`` entry: ``parameters`` (value and flights of each),
        ``error_model`` (mean, p95, flights) and ``flights`` (per flight with a plan).
    """
    plan_frame = config_from_mapping(values, source=source).mission.plan_frame_height
    with_height = [f for f in facts if f.kinematics is not None]
    kinematics = [k for k, _ in (f.frame(plan_frame) for f in with_height) if k is not None]
    parameters = median_values(kinematics)
    fitted = dict(values, **{name: entry['value'] for name, entry in parameters.items()})
    if 'mission.land_slow_time_s' in parameters:  # the clock's weight against the height
        settings = config_from_mapping(fitted, source=source).mission
        weight, count = clock_weight([k.slow_time_s for k in kinematics],
                                     [k.slowed_height_m for k in kinematics],
                                     slow_time_s=settings.land_slow_time_s,
                                     land_speed_mps=settings.land_speed_mps)
        parameters['mission.land_clock_weight'] = {'value': weight, 'flights': count}
        fitted['mission.land_clock_weight'] = weight
    limit = _cruise_speed_limit(with_height, fitted, source)
    if limit is not None:
        parameters['mission.cruise_speed_limit_mps'] = limit
        fitted['mission.cruise_speed_limit_mps'] = limit['value']
    planned, measured, rows, plan_days, limited = [], [], [], [], []
    landed, simulated_landings, landing_days = [], [], []
    airframes: Dict[Optional[float], Tuple[ModelConfig, Physics]] = {}  # by payload
    for flight in with_height:
        height = flight.frame(plan_frame)[1]
        descends = math.isfinite(height) and height > 2.0
        if flight.plan is None and not descends:
            continue
        if flight.payload_kg not in airframes:
            merged = dict(fitted)
            if flight.payload_kg is not None:
                merged['airframe.payload_kg'] = flight.payload_kg
            config = config_from_mapping(merged, source=source)
            airframes[flight.payload_kg] = (config, Physics.of(config))
        config, physics = airframes[flight.payload_kg]
        if flight.plan is not None:
            energy = mission_energy(flight.plan, config, physics=physics)
            simulated = energy.simulated_j
            limited.append(config.mission.above_limit(fastest_leg_mps(energy.flight)))
            planned.append(simulated)
            measured.append(flight.measured_j)
            plan_days.append(flight.day)
            rows.append({'bag': str(flight.path), 'plan': flight.plan_path,
                         'planned_wh': simulated / 3600.0,
                         'measured_wh': flight.measured_j / 3600.0})
        if descends:
            # The return's error model: the final descent, simulated from its top.
            segments = landing((0.0, 0.0, height), settings=config.mission)
            simulated_landings.append(float(segment_energies(segments, physics).sum()))
            landed.append(flight.descent_j)
            landing_days.append(flight.day)
    # Grouped by day when every flight has one (error_model: a bad day is not averaged away).
    # The plans above the speed limit, when enough flights flew each kind, take their own.
    days = plan_days if all(plan_days) else None
    model = limited_model = error_model(planned, measured, days=days)
    if min(sum(limited), len(limited) - sum(limited)) >= MIN_CLASS_FLIGHTS:
        def of_kind(kind: bool) -> Dict[str, Any]:
            pick = [i for i, flag in enumerate(limited) if flag == kind]
            return error_model([planned[i] for i in pick], [measured[i] for i in pick],
                               days=[plan_days[i] for i in pick] if days else None)
        model, limited_model = of_kind(False), of_kind(True)
    descent_model = error_model(simulated_landings, landed,
                                days=landing_days if all(landing_days) else None)
    if rows:
        log(f'mission: {len(rows)} plans beside the bags; measured over planned energy less '
            f'1: mean {model["mean"]:+.3f}, 95th percentile {model["p95"]:+.3f}')
    return {'parameters': parameters, 'error_model': model, 'flights': rows,
            'limited_error_model': limited_model, 'return_error_model': descent_model}


def _cruise_speed_limit(facts: Sequence[MissionFacts], values: Mapping[str, Any],
                        source: str) -> Optional[Dict[str, float]]:
    """
    Return the fitted ``mission.cruise_speed_limit_mps`` and its flights, or None.

    :func:`.core.mission.calibrate.cruise_speed_limit` on the flights with a plan and a
    duration, with the fitted kinematics; None with no such flights.
    """
    flown = [f for f in facts if f.plan is not None and math.isfinite(f.duration_s)]
    if not flown:
        return None
    configs: Dict[Tuple[Optional[float], float], Tuple[ModelConfig, Physics]] = {}

    def airframe(fact: MissionFacts, limit: float) -> Tuple[ModelConfig, Physics]:
        key = (fact.payload_kg, limit)
        if key not in configs:
            merged = dict(values, **{'mission.cruise_speed_limit_mps': limit})
            if fact.payload_kg is not None:
                merged['airframe.payload_kg'] = fact.payload_kg
            config = config_from_mapping(merged, source=source)
            configs[key] = (config, Physics.of(config))
        return configs[key]

    flights: Dict[Tuple[int, float], Flight] = {}  # each plan simulated once per limit

    def simulated(i: int, limit: float) -> Flight:
        if (i, limit) not in flights:
            config, physics = airframe(flown[i], limit)
            flights[i, limit] = simulated_flight(flown[i].plan, config,  # type: ignore
                                                 physics)
        return flights[i, limit]

    def planned_s(i: int, limit: float) -> float:
        return simulated(i, limit).duration_s

    tops = [fastest_leg_mps(simulated(i, 0.0)) for i in range(len(flown))]
    limit, slowed = cruise_speed_limit(tops, [f.duration_s for f in flown], planned_s)
    return {'value': limit, 'flights': slowed}


def _commanded_speed(bag: Path) -> float:
    try:
        return float(bag_custom_data(bag).get('commanded_speed_mps', 'nan'))
    except ValueError:
        return math.nan


@dataclass(frozen=True)
class ReadFlight:
    """
    One flight read and selected for a fit: the map step of ``fit`` and ``fleet``.

    :ivar flight: the flight as read.
    :ivar selected: its samples in the air, as the fit selects them.
    :ivar line: what was read and left out, for the user.
    :ivar payload_kg: the payload it was read with (its recorded one, or the file's).
    """

    flight: FlightData
    selected: AlignedFlight
    line: str
    payload_kg: float


def read_for_fit(bag: Union[str, Path], base_values: Mapping[str, Any], *,
                 overrides: Sequence[str] = (), source: str = '',
                 selection: SampleSelection = SampleSelection(),
                 topics: TopicNames = TopicNames()) -> ReadFlight:
    """
    Read one flight with its configuration and select its samples in the air.

    :raises InputError: for an unusable flight.
    """
    config = config_for_bag(base_values, bag, overrides, source=source)
    flight = read_flight(bag, config, topics=topics)
    hover = build_power_model(config).hover_power_w
    chosen = select_for_fit(flight.samples, hover_power_w=hover, selection=selection)
    how = (f'height > {selection.min_height_m:g} m' if flight.has_pose
           else f'power > {selection.ground_power_fraction:g} x hover ({hover:.0f} W)')
    return ReadFlight(flight, chosen.samples,
                      f'{bag}: {len(flight.samples)} samples, {chosen.airborne} airborne '
                      f'({how}), {chosen.dropouts} current dropouts and {chosen.outliers} '
                      'outliers left out', config.airframe.payload_kg)


@dataclass(frozen=True)
class FlightRecord:
    """
    What the reduce step needs of one flight: its report entry and its mission facts.

    :ivar report: ``path``, ``samples``, ``airborne``, ``rejected``, ``height_from_pose``.
    :ivar facts: :func:`mission_facts` of the flight.
    :ivar pack: its battery record for the circuit (:func:`.pack_fit.pack_flight_of`).
    """

    report: Dict[str, Any]
    facts: MissionFacts
    pack: Optional[PackFlight] = None


def flight_record(read: ReadFlight) -> FlightRecord:
    """Return the reduce step's record of one flight read."""
    f = read.flight
    return FlightRecord({'path': str(f.path), 'samples': len(f.samples),
                         'airborne': len(read.selected), 'rejected': f.rejected,
                         'height_from_pose': f.has_pose}, mission_facts(f),
                        pack_flight_of(f, day=flight_day(f.samples)))


@dataclass(frozen=True)
class Reduced:
    """
    The outcome of :func:`calibrate_flights`.

    :ivar calibration: the fits, the report and the fitted values.
    :ivar base: the base configuration.
    :ivar values: the complete parameter values to write.
    :ivar options: the fit options used.
    """

    calibration: Calibration
    base: ModelConfig
    values: Dict[str, Any]
    options: FitOptions


def calibrate_flights(samples: AlignedFlight, records: Sequence[FlightRecord],
                      base_values: Mapping[str, Any], *, overrides: Sequence[str] = (),
                      source: str = '', selection: SampleSelection = SampleSelection(),
                      thresholds: Thresholds = Thresholds(), loss: str = FitOptions.loss,
                      max_samples: int = 0, write: str = 'auto',
                      log: Callable[[str], None] = lambda line: None,
                      runner: Optional[Runner] = None,
                      settle: Optional[Settle] = None) -> Reduced:
    """
    Calibrate the selected samples of several flights: the reduce step of ``fit``.

    :param samples: every flight's selected samples together.
    :param records: each flight's :func:`flight_record`.
    :param runner: runs the independent fits (:func:`.core.calibration.fit_all`; here,
        in order, by default).
    :param settle: chooses the settings least squares cannot fit, by replay
        (:func:`.choose.choose`), on the fitted values before the mission's fit; its
        stages' reports go in the report's ``choices``.
    :raises InputError: when there is no sample in the air.
    """
    from ..core.calibration import calibrate, run_in_order  # scipy.optimize: 0.4 s import
    if len(samples) == 0:
        raise InputError('no airborne samples in the flights')
    values = apply_overrides(base_values, overrides)
    base = config_from_mapping(values, source=source)
    options = FitOptions(variant=base.vertical_variant, loss=loss, max_samples=max_samples)
    calibration = calibrate(samples, base, options=options, thresholds=thresholds,
                            write=write, runner=runner or run_in_order)
    calibration.report['bags'] = [record.report for record in records]
    calibration.report['ground_exclusion'] = {
        'min_height_m': selection.min_height_m,
        'ground_power_fraction': selection.ground_power_fraction,
        'dropout_fraction': selection.dropout_fraction,
        'outlier_robust_sd': selection.outlier_robust_sd}
    written = dict(values, **calibration.values)
    written['airframe.payload_kg'] = base_values.get('airframe.payload_kg',
                                                     default_of('airframe.payload_kg'))
    # A fit starts the learning afresh: the learned state of the base is its model's.
    written.update(NEUTRAL.parameter_values())
    written['model.reference_density_kgpm3'] = base.air_density_kgpm3
    written.update(learning_prior(samples, [record.report['airborne'] for record in records],
                                  calibration.proposed, variant=options.variant,
                                  thresholds=thresholds))
    if settle is not None:
        written, calibration.report['choices'] = settle(written)
    calibration.report['mission'] = fit_mission([record.facts for record in records],
                                                written, source=source, log=log)
    for name, entry in calibration.report['mission']['parameters'].items():
        written[name] = entry['value']
    model = calibration.report['mission']['error_model']
    if model['flights'] >= MIN_FLIGHTS:
        written['mission.energy_error_mean'] = model['mean']
        written['mission.energy_error_p95'] = model['p95']
    limited = calibration.report['mission']['limited_error_model']
    if limited['flights'] >= MIN_FLIGHTS:
        written['mission.limited_error_mean'] = limited['mean']
        written['mission.limited_error_p95'] = limited['p95']
    circuit, calibration.report['battery'] = fit_circuit(
        [record.pack for record in records], base.battery)
    written.update(circuit)
    descent = calibration.report['mission']['return_error_model']
    if descent['flights'] >= MIN_FLIGHTS:
        written['mission.return_error_mean'] = descent['mean']
        written['mission.return_error_p95'] = descent['p95']
    return Reduced(calibration, base, written, options)


def learning_prior(samples: AlignedFlight, flight_sizes: Sequence[int],
                   fitted: FittedCoefficients, *, variant: str,
                   thresholds: Thresholds = Thresholds()) -> Dict[str, float]:
    """
    Return the learning's prior of a fitted file (:func:`.core.learning.fitted_prior`).

    :param samples: the fitting samples, flight after flight.
    :param flight_sizes: the samples of each flight.
    :param fitted: the coefficients written.
    :param thresholds: the fit's regime classification.
    """
    from ..core.fitting import predict_fitted
    level = dataclasses.replace(samples, vertical_speed_mps=np.zeros(len(samples)))
    return fitted_prior(samples.stamp_s, samples.measured_power_w,
                        predict_fitted(fitted, samples, variant=variant),
                        predict_fitted(fitted, level, variant=variant),
                        classify(samples, thresholds), flight_sizes)


def fit_bags(bags: Sequence[Union[str, Path]], base_values: Mapping[str, Any], *,
             overrides: Sequence[str] = (), source: str = '',
             selection: SampleSelection = SampleSelection(),
             thresholds: Thresholds = Thresholds(), loss: str = FitOptions.loss,
             max_samples: int = 0, write: str = 'auto', topics: TopicNames = TopicNames(),
             stages: Sequence[Stage] = (), choice_flights: int = CHOICE_FLIGHTS,
             log: Callable[[str], None] = lambda line: None) -> FitJob:
    """
    Read, select and calibrate the flights of ``bags``.

    :param bags: one bag (or flight log) per flight.
    :param base_values: the base parameter file's values.
    :param overrides: ``NAME=VALUE`` overrides, applied to every bag and to the result.
    :param source: the base file's name, for messages.
    :param selection: which samples count (:mod:`.core.selection`).
    :param thresholds: the regime classification.
    :param loss: the least-squares loss (:class:`.core.fitting_options.FitOptions`).
    :param max_samples: each least-squares fit uses at most this many samples (0 = all).
    :param write: the coefficients written: ``auto``, ``regimes`` or ``generic``.
    :param topics: the topics to read from the bags (a flight log among them has none; of
        logs alone, they are refused).
    :param stages: the settings chosen by replaying the flights (:mod:`.choose`), in turn.
    :param choice_flights: the flights the choice replays, taken evenly (0 = all).
    :param log: called with one line per bag (what was read and left out) and per choice.
    :raises InputError: when no sample of any bag is in the air.
    """
    reads = []
    named = [bag_topics(bag, topics) for bag in bags]
    if all(names != topics for names in named):  # logs alone: refused, as for one log
        named = [topics] * len(bags)
    for bag, names in zip(bags, named):
        read = read_for_fit(bag, base_values, overrides=overrides, source=source,
                            selection=selection, topics=names)
        log(read.line)
        reads.append(read)
    samples = concatenate([read.selected for read in reads])
    reduced = calibrate_flights(samples, [flight_record(read) for read in reads],
                                base_values, overrides=overrides, source=source,
                                selection=selection, thresholds=thresholds, loss=loss,
                                max_samples=max_samples, write=write, log=log,
                                settle=settle_by_replay(
                                    [scored_flight(str(read.flight.path), read.payload_kg,
                                                   read.selected) for read in reads],
                                    stages, most=choice_flights,
                                    topics=topics, log=log))
    return FitJob(reduced.calibration, [read.flight for read in reads],
                  [read.selected for read in reads], samples, reduced.base, reduced.values,
                  reduced.options)
