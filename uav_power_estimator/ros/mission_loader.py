"""
The node's missions, made ready off the callbacks that publish.

Reading a plan file and building a mission's tables (:class:`.core.mission.monitor.
TablesJob`, about 0.1 s per 1,000 waypoints) run on one worker thread, so that the
velocity, battery and diagnostics callbacks go on publishing and parameter calls are
answered at once. The executor's thread hands the worker its jobs and installs what it
finished (:meth:`MissionLoader.tend`, from a timer), so the estimator is only ever touched
from that thread. Until a new mission's tables are in, the old mission's energies go on
being published and the diagnostics say ``mission_tables: loading``; a job that a newer
one replaced before it finished is dropped.

A ``mission/path`` arrives raw: its pose count is read before anything else
(:func:`.sources.bags.decode.decode_path_points`), so a path longer than
:data:`.core.mission.plan.MAX_FOLLOWED_STEPS` is refused at no cost, with the old
mission kept. A plan file is at most :data:`.core.mission.plan.MAX_FOLLOWED_PLAN_BYTES`;
one of up to :data:`MAX_CHECKED_PLAN_BYTES` is read when the parameter is set, so that a
bad one is refused in the answer.
"""

from concurrent.futures import Future, ThreadPoolExecutor
import math
import struct
from typing import Callable, Dict, Optional, Tuple

from ..core.errors import InputError
from ..core.estimator import Estimator
from ..core.mission.monitor import TablesJob
from ..core.mission.plan import (
    check_followable, MAX_FOLLOWED_PLAN_BYTES, MAX_FOLLOWED_STEPS, Mission, path_mission,
    plan_size, read_mission)
from ..sources.bags.decode import decode_path_points, OtherEncoding, PathTooLong

#: How often the executor's thread looks for finished work, s.
POLL_S = 0.1

Log = Callable[[str], None]


#: A plan file up to this size is read when the parameter is set, and refused in the
#: answer (a QGC plan of about 6,000 waypoints, read in about 0.15 s); a larger one, up
#: to MAX_FOLLOWED_PLAN_BYTES, is read on the worker and refused in the diagnostics.
MAX_CHECKED_PLAN_BYTES = 1024 * 1024


def read_followed_plan(path: str) -> Mission:
    """Read a plan file the node is to follow; refuse one larger than it follows."""
    mission = read_mission(path, max_bytes=MAX_FOLLOWED_PLAN_BYTES)
    check_followable(mission)
    return mission


def check_plan_parameter(path: str) -> None:
    """
    Check ``mission.plan_file`` in the parameter callback, at most a small file's read.

    :raises InputError: one line: not a file the node can follow, or (up to
        :data:`MAX_CHECKED_PLAN_BYTES`) one that does not read.
    """
    if plan_size(path, MAX_FOLLOWED_PLAN_BYTES) <= MAX_CHECKED_PLAN_BYTES:
        read_followed_plan(path)


class MissionLoader:
    """The worker thread of the node's missions, and what it says of them."""

    def __init__(self, estimator: Estimator, *, info: Log, error: Log) -> None:
        """Build the estimator's mission tables apart from now on."""
        self.estimator = estimator
        estimator.mission_follower.deferred = True
        monitor = estimator.mission_follower.monitor
        if monitor is not None:
            monitor.deferred = True
        self._info, self._error = info, error
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix='mission')
        self._reading: Optional[Tuple[str, Future]] = None
        self._building: Optional[Tuple[TablesJob, Future]] = None
        #: The last mission refused or failed, for the diagnostics ('' since one went in).
        self.refused = ''

    def load_plan(self, path: str) -> None:
        """Follow the plan of ``mission.plan_file`` ('' = none), read on the worker."""
        self._reading = None
        if not path:
            self.estimator.set_mission(None)
            return
        self._reading = (path, self._worker.submit(read_followed_plan, path))

    def take_path(self, raw: bytes) -> None:
        """Follow a mission manager's remaining path (a serialized nav_msgs/Path)."""
        estimator = self.estimator
        try:
            points = decode_path_points(raw, max_points=MAX_FOLLOWED_STEPS - 1)
        except PathTooLong as error:
            self._refuse('mission_path', 'too_long', f'mission/path: {error}')
            return
        except (OtherEncoding, struct.error):
            self._refuse('mission_path', 'undecodable', 'mission/path: undecodable')
            return
        if not all(math.isfinite(v) for point in points for v in point):
            estimator.count_rejected('mission_path', 'non_finite')
            return
        if not points:
            estimator.set_mission(None)  # nothing left: no mission
            return
        try:
            mission = path_mission(points, source='mission/path')
        except InputError as error:
            self._refuse('mission_path', 'out_of_range', str(error))
            return
        self._reading = None  # the newest mission wins
        estimator.set_mission(mission, start=estimator.position or points[0])
        estimator.count_accepted('mission_path')

    def _refuse(self, topic: str, reason: str, line: str) -> None:
        self.estimator.count_rejected(topic, reason)
        self.refused = line
        self._error(f'{line}; the mission followed stays')

    def tend(self) -> None:
        """Install what the worker finished and hand it the next job (executor's thread)."""
        if self._reading is not None and self._reading[1].done():
            path, future = self._reading
            self._reading = None
            try:
                mission = future.result()
            except InputError as error:  # checked when set; the file changed since
                self.refused = f'mission.plan_file: {error}'
                self._error(f'{self.refused}; the mission followed stays')
            else:
                self.estimator.set_mission(mission)
                self._info(f'following the mission of {path} ({len(mission.steps)} steps)')
                for note in mission.notes:
                    self._info(f'mission: {note}')
        monitor = self.estimator.mission_follower.monitor
        if monitor is None:
            return
        if self._building is not None:
            job, built = self._building
            if not built.done():
                return
            self._building = None
            failure = built.exception()  # whatever the build raised: the old tables stay
            if failure is not None:
                monitor.drop(job)
                self.refused = f'mission tables: {type(failure).__name__}: {failure}'
                self._error(f'{self.refused}; the mission followed stays')
            elif monitor.install(job, built.result()):
                self.refused = ''
        following = monitor.next_job()
        if following is not None:
            self._building = (following, self._worker.submit(following.run))

    @property
    def state(self) -> str:
        """Return ``loading`` while a plan is read or tables built, else ``ready``/``none``."""
        monitor = self.estimator.mission_follower.monitor
        if self._reading is not None or (monitor is not None and monitor.loading):
            return 'loading'
        return 'ready' if monitor is not None and monitor.mission is not None else 'none'

    def diagnostic_values(self) -> Dict[str, str]:
        """Return the diagnostics' mission keys."""
        values = {'mission_tables': self.state}
        if self.refused:
            values['mission_refused'] = self.refused
        return values

    def shutdown(self) -> None:
        """Stop the worker: what is queued is dropped, a build under way ends on its own."""
        self._worker.shutdown(wait=False, cancel_futures=True)
