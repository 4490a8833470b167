"""
The reduce: one fit on the gathered samples, then each flight against the fleet model.

The fit of :func:`..fit.calibrate_flights` on the samples in the flights' order, so that
every executor gives the same answer; at most :data:`FIT_SAMPLES` samples, taken evenly
from every flight beyond that.
"""

import functools
import math
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple


from .engine import Engine, warm_up_outputs
from .job import FleetJob, FlightOutcome
from .results import fleet_summary, FleetResult, flight_rows, pack_rows
from .store import SampleStore
from ..choose import CHOICE_FLIGHTS, evenly, scored_flight, settle_by_replay, Stage
from ..fit import calibrate_flights
from ...core.errors import InputError
from ...core.fitting_options import FitOptions
from ...core.fleet_report import DEFAULT_FLAG_SD
from ...core.regime_rule import Thresholds


#: The fit takes at most this many samples in all (evenly from each flight beyond).
FIT_SAMPLES = 50_000


def _run_then_warm(engine: 'Engine', calls: Sequence[Tuple[Callable[..., Any],
                                                           Tuple[Any, ...]]]) -> List[Any]:
    """
    Run the reduce's fits on the workers, with the outputs' libraries queued behind them.

    A local worker with no fit left loads matplotlib and pyarrow for the plots and the
    Parquet table it makes next (:meth:`Engine.warm`: local workers only), while the other
    finishes its fit and then while the client goes on alone (the regime report, the
    mission fit, the rows).
    """
    collect = engine.start(calls)
    engine.warm(warm_up_outputs)
    return collect()


def map_reduce(engine: Engine, paths: Sequence[str], job: FleetJob, store: SampleStore, *,
               thresholds: Thresholds = Thresholds(), loss: str = FitOptions.loss,
               max_samples: int = 0, write: str = 'auto', flag_sd: float = DEFAULT_FLAG_SD,
               stages: Sequence[Stage] = (), choice_flights: int = CHOICE_FLIGHTS,
               progress: Optional[Callable[[], None]] = None,
               log: Callable[[str], None] = lambda line: None) -> FleetResult:
    """
    Map the fleet, fit it, and report on every flight, on an engine already started.

    :param stages: the settings chosen by replay (:mod:`..choose`), on the workers.
    :param choice_flights: the flights the choice replays, taken evenly (0 = all).

    :raises InputError: when no flight could be read.
    """
    kept: Dict[int, FlightOutcome] = {}
    failed: Dict[int, Tuple[str, str]] = {}
    sizes: Dict[int, int] = {}
    worker_peak = 0.0
    started, cpu_started = time.perf_counter(), time.process_time()
    for outcome in engine.flights(paths, job, str(store.folder), store.token):
        worker_peak = max(worker_peak, outcome.worker_peak_mb)
        if outcome.error:
            failed[outcome.index] = (outcome.path, outcome.error)
        else:
            if outcome.selected is not None:  # sent back: the client stores them
                store.put(outcome.index, outcome.selected)
                outcome.selected = None  # the client keeps the figures only
            sizes[outcome.index] = outcome.size
            kept[outcome.index] = outcome
            log(outcome.line)
        if progress is not None:
            progress()
    if len(kept) + len(failed) != len(paths):  # every flight comes back, read or failed
        raise RuntimeError(f'{len(paths) - len(kept) - len(failed)} flights never came back '
                           'from the workers')
    if not kept:
        raise InputError(f'none of the {len(paths)} flights could be read'
                         + (f' (first: {failed[min(failed)][0]}: {failed[min(failed)][1]})'
                            if failed else ''))
    mapped, cpu_mapped = time.perf_counter(), time.process_time()
    order = sorted(kept)
    total = sum(sizes.values())
    every = max(1, math.ceil(total / FIT_SAMPLES))
    samples = store.gather({i: sizes[i] for i in order}, every)
    records = [kept[i].record for i in order]
    scored = [scored_flight(kept[i].path, kept[i].payload_kg, store.get(i))
              for i in evenly([i for i in order if sizes[i]], choice_flights)] if stages else []
    settle = settle_by_replay(scored, stages, most=0, runner=lambda calls: engine.start(calls)(),
                              topics=job.topics, log=log)
    reduced = calibrate_flights(samples, [r for r in records if r is not None],
                                job.base_values,
                                overrides=job.overrides, source=job.source,
                                selection=job.selection, thresholds=thresholds, loss=loss,
                                max_samples=max_samples, write=write, log=log,
                                runner=functools.partial(_run_then_warm, engine),
                                settle=settle)
    # A fleet's report counts its flights; their entries are the rows of flights.csv.
    reduced.calibration.report['bags'] = {'flights': len(records)}
    packs = [record.pack if record is not None else None for record in records]
    del records
    for index in order:
        kept[index].record = None
    rows = flight_rows([kept[i] for i in order], store, reduced, job, flag_sd)
    result = FleetResult(reduced, rows, [failed[i] for i in sorted(failed)],
                         worker_peak_mb=worker_peak, fit_samples=len(samples))
    result.summary = fleet_summary(rows, reduced, flag_sd)
    result.summary['packs'] = pack_rows(rows, packs, reduced, flag_sd)
    result.seconds = {'map': mapped - started, 'reduce': time.perf_counter() - mapped}
    result.cpu_seconds = {'map': cpu_mapped - cpu_started,
                          'reduce': time.process_time() - cpu_mapped}
    return result
