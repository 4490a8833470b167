"""
Settings chosen by replay: each candidate replays the flights, the least error is kept.

Some of a file's settings cannot be fitted by least squares, since they act through the
estimator as it runs: the power lead and its window, the thrust's exponent (which needs
the accelerometer), the learning's noise. :func:`choose` replays every flight with each
candidate through ``uav-power replay``'s code (:func:`.replay.replay_bag`, the node's
estimator, each flight from a cold start), scores the replay CSV's column against the
measured power on the flight's samples that count (power MAPE per flight, averaged over
flights) and keeps the best, stage after stage. ``uav-power fit --choose``, the fleet's
fit and the evaluation of the shipped file (``evaluation/cmu_m100.py``,
``evaluation/days.py``) all choose this way, from the stages of :data:`STAGES`.
"""

import csv
from dataclasses import dataclass
import itertools
import math
from pathlib import Path
import tempfile
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from .replay import replay_bag
from ..core.calibration import run_in_order, Runner
from ..core.config import config_from_mapping
from ..core.dataset import AlignedFlight
from ..core.evaluation import flight_errors
from ..sources.topics import bag_topics, TopicNames

#: A flight is scored when at least this many of its samples have a prediction.
MIN_SCORED_SAMPLES = 20
#: Every replay of a choice learns from the file's prior and writes no learned file.
COLD_START = {'learning.initial_file': '', 'learning.output_file': ''}
#: ``--choose-flights``'s default: the flights replayed, taken evenly (0 = all).
CHOICE_FLIGHTS = 24


@dataclass(frozen=True)
class Stage:
    """
    One choice: the candidates, the replay column they are scored by, and what they need.

    :ivar name: its name on the command line.
    :ivar candidates: the settings tried, in order (the first of equal scores wins).
    :ivar column: the replay CSV column scored against the measured power.
    :ivar needs: the kind of sample without which every candidate is alike ('' = none):
        with none read from any flight, the stage keeps the file's settings.
    """

    name: str
    candidates: Tuple[Mapping[str, float], ...]
    column: str = 'adapted_power_w'
    needs: str = ''


def grid(values: Mapping[str, Sequence[float]]) -> Tuple[Dict[str, float], ...]:
    """Return every combination of the values of each name, the last name varying fastest."""
    names = list(values)
    return tuple(dict(zip(names, setting))
                 for setting in itertools.product(*(values[name] for name in names)))


#: The kinetic-energy term alone (no lead), the first candidate of the lead.
NO_LEAD = {'model.power_lead_s': 0.0, 'model.acceleration_window_s': 1.0}
#: The stages ``--choose`` knows, in the order they run.
STAGES: Dict[str, Stage] = {
    # The lead shapes the file's model: scored on power/predicted.
    'lead': Stage('lead', (NO_LEAD,) + tuple(
        {'model.power_lead_s': lead, 'model.acceleration_window_s': window}
        for window in (0.5, 1.0) for lead in (0.25, 0.5, 0.75, 1.0)),
        column='predicted_power_w'),
    'thrust': Stage('thrust', grid({'model.thrust_exponent': (0.0, 0.75, 1.0, 1.25)}),
                    needs='imu'),
    'learning': Stage('learning', grid({'learning.power_noise_fraction': (0.15, 0.3, 0.6),
                                        'learning.max_dynamic_fraction': (0.03, 0.3)})),
}
#: ``--choose``'s default: every stage (evaluation/fit_choice.py measures what each gives).
DEFAULT_STAGES = ('lead', 'thrust', 'learning')


@dataclass(frozen=True)
class ScoredFlight:
    """
    A flight as the choice scores it.

    :ivar path: its bag or log.
    :ivar payload_kg: the payload it is replayed with.
    :ivar stamp_s: the stamps of its samples that count.
    :ivar measured_w: the measured power at those stamps.
    """

    path: str
    payload_kg: float
    stamp_s: NDArray[np.float64]
    measured_w: NDArray[np.float64]


def flight_mape(flight: ScoredFlight, values: Mapping[str, Any], column: str,
                topics: TopicNames = TopicNames()) -> Tuple[float, Dict[str, int]]:
    """
    Replay one flight with ``values``; return its power MAPE % and the samples read.

    The replay starts cold and writes no learned file (:data:`COLD_START`).
    The MAPE is NaN when fewer than :data:`MIN_SCORED_SAMPLES` of the flight's samples
    that count have a finite ``column``.
    """
    config = config_from_mapping(dict(values, **{'airframe.payload_kg': flight.payload_kg},
                                      **COLD_START))
    with tempfile.TemporaryDirectory(prefix='uav_power_choice_') as folder:
        out = Path(folder) / 'replay.csv'
        # bag_topics: a fleet mixes bags and logs, and a log has no topics to name.
        summary = replay_bag(flight.path, config, out, topics=bag_topics(flight.path, topics))
        with open(out, newline='', encoding='utf-8') as stream:
            rows = {float(row['stamp_s']): float(row[column] or 'nan')
                    for row in csv.DictReader(stream)}
    predicted = np.array([rows.get(t, math.nan) for t in flight.stamp_s.tolist()],
                         dtype=np.float64)
    return power_mape(flight.stamp_s, flight.measured_w, predicted), dict(summary.messages)


def power_mape(stamp_s: NDArray[np.float64], measured_w: NDArray[np.float64],
               predicted_w: NDArray[np.float64]) -> float:
    """
    Return a flight's power MAPE % where the prediction is finite.

    NaN when fewer than :data:`MIN_SCORED_SAMPLES` of the samples have a prediction.
    """
    ok = np.isfinite(predicted_w)
    if np.count_nonzero(ok) < MIN_SCORED_SAMPLES:
        return math.nan
    return flight_errors(stamp_s[ok], measured_w[ok], predicted_w[ok])[0]


def evenly(items: Sequence[Any], most: int) -> List[Any]:
    """Return at most ``most`` of ``items`` (0 = all), spread evenly, first and last kept."""
    if most <= 0 or len(items) <= most:
        return list(items)
    if most == 1:
        return [items[0]]
    return [items[round(i * (len(items) - 1) / (most - 1))] for i in range(most)]


def choose(values: Mapping[str, Any], flights: Sequence[ScoredFlight],
           stages: Sequence[Stage], *, topics: TopicNames = TopicNames(),
           runner: Runner = run_in_order,
           log: Callable[[str], None] = lambda line: None
           ) -> Tuple[Dict[str, Any], List[Dict[str, Any]]]:
    """
    Choose each stage's settings in turn by replaying ``flights``.

    :param values: the complete parameter values the candidates are set in.
    :param runner: runs the replays (here, in order, by default; the fleet's workers).
    :returns: the values with the chosen settings, and per stage its report: ``stage``,
        ``flights``, ``candidates`` (each setting with its ``mape_pct``), ``chosen``
        (None when the stage kept the file's settings: no flight had the samples it
        needs, none could be scored, or every candidate scored alike) and ``why``.
    """
    current = dict(values)
    reports: List[Dict[str, Any]] = []
    for stage in stages:
        calls = [(flight_mape, (flight, dict(current, **candidate), stage.column, topics))
                 for candidate in stage.candidates for flight in flights]
        results = runner(calls) if flights else []
        report: Dict[str, Any] = {'stage': stage.name, 'flights': len(flights),
                                  'candidates': [], 'chosen': None, 'why': ''}
        best: Tuple[float, Optional[Mapping[str, float]]] = (math.inf, None)
        seen: Dict[str, int] = {}
        for i, candidate in enumerate(stage.candidates):
            own = results[i * len(flights):(i + 1) * len(flights)]
            scores = [score for score, _ in own if math.isfinite(score)]
            for _, read in own:
                for kind, count in read.items():
                    seen[kind] = seen.get(kind, 0) + count
            mape = float(np.mean(scores)) if scores else math.nan
            report['candidates'].append(dict(candidate, mape_pct=mape))
            log(f'  {stage.name}: {_settings(candidate)}: power MAPE {mape:.3f} % '
                f'({len(scores)} of {len(flights)} flights scored)')
            if mape < best[0]:
                best = (mape, candidate)
        scored = {c['mape_pct'] for c in report['candidates'] if math.isfinite(c['mape_pct'])}
        if stage.needs and not seen.get(stage.needs):
            report['why'] = f"no flight has {stage.needs} samples: the file's settings kept"
        elif best[1] is None:
            report['why'] = "no flight could be scored: the file's settings kept"
        elif len(stage.candidates) > 1 and len(scored) == 1:
            report['why'] = "every candidate scored alike: the file's settings kept"
        else:
            report['chosen'] = dict(best[1])
            current.update(best[1])
        reports.append(report)
        log(choice_line(report))
    return current, reports


def choice_line(report: Mapping[str, Any]) -> str:
    """Return the log line of one stage's report."""
    if report['chosen'] is None:
        return f'choice of {report["stage"]}: {report["why"]}'
    chosen = _settings(report['chosen'])
    score = next(c['mape_pct'] for c in report['candidates']
                 if all(c[name] == value for name, value in report['chosen'].items()))
    flights = f'{report["flights"]} flight{"" if report["flights"] == 1 else "s"}'
    return (f'choice of {report["stage"]} on {flights}: {chosen} '
            f'(power MAPE {score:.2f} %, {len(report["candidates"])} candidates)')


def choices_header(reports: Sequence[Mapping[str, Any]]) -> List[str]:
    """Return the fitted file's header line on the choice (none without a stage)."""
    if not reports:
        return []
    parts = [f'{r["stage"]} {_settings(r["chosen"])}' if r['chosen'] is not None
             else f'{r["stage"]} kept ({r["why"].split(":")[0]})' for r in reports]
    return [f'Chosen by replaying the flights (--choose): {"; ".join(parts)}.']


def _settings(settings: Mapping[str, float]) -> str:
    return ', '.join(f'{name} {value:g}' for name, value in settings.items())


def stages_of(text: str) -> Tuple[Stage, ...]:
    """
    Return the stages a ``--choose`` value names, comma-separated, or none for 'none'.

    :raises ValueError: naming the unknown stage.
    """
    names = [name.strip() for name in text.split(',') if name.strip()]
    if names == ['none']:
        return ()
    unknown = [name for name in names if name not in STAGES]
    if unknown or not names:
        raise ValueError(f'{unknown[0] if unknown else text!r}: expected none or a '
                         f'comma-separated list of {", ".join(STAGES)}')
    return tuple(STAGES[name] for name in STAGES if name in names)


#: What chooses the settings of fitted values: the values and the reports of its stages.
Settle = Callable[[Dict[str, Any]], Tuple[Dict[str, Any], List[Dict[str, Any]]]]


def scored_flight(path: str, payload_kg: float, selected: AlignedFlight) -> ScoredFlight:
    """Return a flight as the choice scores it: on the samples the fit selected."""
    return ScoredFlight(path, payload_kg, selected.stamp_s, selected.measured_power_w)


def settle_by_replay(flights: Sequence[ScoredFlight], stages: Sequence[Stage], *,
                     most: int = CHOICE_FLIGHTS, topics: TopicNames = TopicNames(),
                     runner: Runner = run_in_order,
                     log: Callable[[str], None] = lambda line: None) -> Optional[Settle]:
    """
    Return what chooses ``stages`` on at most ``most`` of ``flights`` (None: no stage).

    The flights scored are taken evenly (:func:`.choose.evenly`), those with samples only.
    """
    if not stages:
        return None
    chosen = evenly([f for f in flights if f.stamp_s.size], most)

    def settle(values: Dict[str, Any]) -> Tuple[Dict[str, Any], List[Dict[str, Any]]]:
        return choose(values, chosen, stages, topics=topics, runner=runner, log=log)
    return settle
