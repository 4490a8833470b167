"""
The node's px4 input profile: px4_msgs over uXRCE-DDS, as PX4 publishes them.

Subscribes the relative topics ``fmu/out/vehicle_local_position`` (or
``fmu/out/vehicle_odometry``, by ``px4.velocity_source``) and ``fmu/out/battery_status``,
so that a namespace or a remap places them, with the QoS the PX4 ROS 2 guide gives
(best effort, transient local). With ``px4.topic_discovery``, the versioned names PX4
publishes from v1.17 (``fmu/out/battery_status_v1``) are found in the graph and
subscribed too. With ``use_wind``, ``fmu/out/wind`` (px4_msgs Wind, NED) gives the wind
the velocity through the air is taken against; with ``model.thrust_exponent``,
``fmu/out/sensor_combined`` (SensorCombined) the accelerometer. The fields go through
:mod:`.px4_samples`, the conversion the ULog reader uses, into the one estimator.

**A wrong release never gives numbers.** px4_msgs built for another PX4 release than the
one publishing either fails to decode (a different size: nothing arrives, which the
diagnostics report once a publisher has been there :data:`SILENT_S`) or decodes with the
fields in the wrong places. Where the publishers' type hashes are known (rclpy gives them
in the graph), one that is not this build's refuses the topic at once
(:func:`hash_problem`): looked at on the topic's first message, and again each time the
diagnostics are made (a publisher that comes later). Every message is checked first
(:func:`..sources.px4_samples.message_problem`: timestamps moving forward; for the
battery, a voltage and a current of a pack's size and sign, ``remaining`` in [0, 1]); a
failing message is never used, and a topic with :data:`MISMATCH_LIMIT` of them is
declared not to match: counted, reported in the diagnostics as "px4_msgs do not match
this PX4 (built for R)" and none of its messages is used again. R, the release the
imported px4_msgs has the layout of (:func:`.px4_build.release_of`), is also in the
start-up line and the diagnostics.

px4_msgs is imported only here, only when the profile is asked for.
"""

import functools
import re
from typing import Any, Callable, Dict, List, Set, Tuple

from .px4_build import release_of
from ..core.errors import ParameterError
from ..sources import px4_samples as px4

#: The inputs: (relative topic, px4_msgs type name).
LOCAL_POSITION = ('fmu/out/vehicle_local_position', 'VehicleLocalPosition')
ODOMETRY = ('fmu/out/vehicle_odometry', 'VehicleOdometry')
BATTERY = ('fmu/out/battery_status', 'BatteryStatus')
#: With ``use_wind``: PX4's wind estimate (exported where the build's dds_topics.yaml
#: lists it).
WIND = ('fmu/out/wind', 'Wind')
#: With ``model.thrust_exponent``: the accelerometer (FRD, gravity included).
SENSOR_COMBINED = ('fmu/out/sensor_combined', 'SensorCombined')
#: How often the graph is looked at for versioned names, s.
DISCOVERY_PERIOD_S = 1.0
#: The geodetic position (a mission's home) is fed at most this often, s.
GLOBAL_PERIOD_S = 1.0

#: Failing messages after which a topic is declared not to match the built px4_msgs.
MISMATCH_LIMIT = 3
#: A topic with a publisher and no message decoded for this long is reported, s.
SILENT_S = 5.0

#: A type hash as rclpy gives it: the RIHS01 version and 64 hex digits.
_HASH = re.compile(r'RIHS01_([0-9a-f]{64})')

MISSING = ('input_profile px4: px4_msgs is not installed (source a PX4 workspace, or run '
           '`uav-power build-px4-msgs WORKSPACE` and source the line it prints)')


def known_hash(text: str) -> bool:
    """Return whether a type hash's text is a known one (``RIHS01_`` and not all zeros)."""
    match = _HASH.fullmatch(text)
    return match is not None and set(match.group(1)) != {'0'}


def hash_problem(ours: Set[str], theirs: Set[str]) -> str:
    """
    Return why the publishers' type hashes show another px4_msgs, or '' when they do not.

    Only known hashes count: a bridge that gives none (the micro XRCE-DDS Agent may not)
    is judged by the message checks alone.
    """
    mine = {h for h in ours if known_hash(h)}
    other = sorted(h for h in theirs if known_hash(h) and h not in mine)
    if not mine or not other:
        return ''
    return (f"a publisher's type hash {other[0][:19]}... is not this build's "
            f'{sorted(mine)[0][:19]}... (another px4_msgs release)')


def import_px4_msgs() -> Any:
    """
    Return the px4_msgs.msg module.

    :raises ParameterError: in one line, saying how to get it, when it is missing or
        lacks a type used.
    """
    try:
        from px4_msgs import msg  # type: ignore[import-not-found]
    except ImportError:
        raise ParameterError(MISSING) from None
    for _topic, name in (LOCAL_POSITION, ODOMETRY, BATTERY):
        if not hasattr(msg, name):
            raise ParameterError(f'input_profile px4: px4_msgs has no {name} message')
    return msg


class Px4Inputs:
    """The subscriptions of the px4 profile, feeding a node's estimator."""

    def __init__(self, node: Any, qos: Any, *, velocity_source: str, discovery: bool,
                 on_velocity: Callable[[Any], object], on_battery: Callable[[Any], object],
                 on_pose: Callable[[Any], object], on_global: Callable[[Any], object],
                 now_s: Callable[[], float],
                 guard: Callable[[str, Callable[..., object]], Callable[..., None]]) -> None:
        """
        Subscribe the PX4 topics on ``node``.

        :param qos: the QoS of the subscriptions.
        :param velocity_source: ``local_position`` or ``odometry``.
        :param discovery: also subscribe to the versioned names found in the graph.
        :param on_velocity: takes a VelocitySample (ENU).
        :param on_battery: takes a BatterySample (ROS current sign).
        :param on_pose: takes a PoseSample (ENU).
        :param on_global: takes a GeoSample.
        :param now_s: the node's clock, s.
        :param guard: wraps a callback in the node's one guard (:mod:`.guard`: a callback
            never raises), given what it is.
        :raises ParameterError: when px4_msgs is missing.
        """
        msg = import_px4_msgs()
        self._node = node
        self._qos = qos
        self._now_s = now_s
        self._on_velocity, self._on_battery = on_velocity, on_battery
        self._on_pose, self._on_global = on_pose, on_global
        self._next_global = -float('inf')
        velocity = LOCAL_POSITION if velocity_source == 'local_position' else ODOMETRY
        handler = self._local_position if velocity is LOCAL_POSITION else self._odometry
        what = 'px4 local position callback' if velocity is LOCAL_POSITION \
            else 'px4 odometry callback'
        self._guard = guard
        self._inputs: List[Tuple[str, Any, Callable[[Any], None], str]] = [
            (node.resolve_topic_name(velocity[0]), getattr(msg, velocity[1]), handler, what),
            (node.resolve_topic_name(BATTERY[0]), msg.BatteryStatus, self._battery,
             'px4 battery callback')]
        self.subscribed: Dict[str, str] = {}
        #: Each subscription's callback (guarded, checked), by topic.
        self.callbacks: Dict[str, Callable[[Any], None]] = {}
        #: The release the imported px4_msgs has the layout of.
        self.release = release_of({name: list(getattr(msg, name).get_fields_and_field_types())
                                   for name in ('BatteryStatus', 'VehicleLocalPosition')})
        #: Per topic: messages taken, messages failing the checks, the last timestamp, the
        #: reason it was declared not to match, and when it was subscribed.
        self.taken: Dict[str, int] = {}
        self.failing: Dict[str, int] = {}
        self._last_timestamp: Dict[str, int] = {}
        self.refused: Dict[str, str] = {}
        self._since: Dict[str, float] = {}
        self._hash_checked: Set[str] = set()
        for name, kind, handler_, what_ in self._inputs:
            self._subscribe(name, kind, handler_, what_)
        self._timer = node.create_timer(
            DISCOVERY_PERIOD_S, guard('px4 topic discovery', self.discover)) if discovery \
            else None

    def _subscribe(self, name: str, kind: Any, handler: Callable[[Any], None],
                   what: str) -> None:
        callback = self._guard(what, functools.partial(
            self._take, name, handler, kind.__name__ == BATTERY[1]))
        self._node.create_subscription(kind, name, callback, self._qos)
        self.subscribed[name] = kind.__name__
        self.callbacks[name] = callback
        self._since[name] = self._now_s()

    def _take(self, topic: str, handler: Callable[[Any], None], battery: bool,
              msg: Any) -> None:
        """Check a message (the module's rules); hand it on only if it passes."""
        if topic not in self._hash_checked:
            self._hash_checked.add(topic)
            self._refuse_other_hash(topic)
        if topic in self.refused:
            self.failing[topic] = self.failing.get(topic, 0) + 1
            return
        problem = px4.message_problem(msg, self._last_timestamp.get(topic), battery=battery)
        if problem:
            self.failing[topic] = count = self.failing.get(topic, 0) + 1
            if count >= MISMATCH_LIMIT:
                self.refused[topic] = problem
                self._node.get_logger().error(
                    f'px4: {topic}: px4_msgs do not match this PX4 (built for '
                    f'{self.release}): {problem}; its messages are not used')
            return
        self._last_timestamp[topic] = msg.timestamp
        self.taken[topic] = self.taken.get(topic, 0) + 1
        handler(msg)

    def _refuse_other_hash(self, topic: str) -> bool:
        """Refuse a topic whose publishers' type hash is not this build's; say if so."""
        differs = hash_problem(*self._type_hashes(topic))
        if differs:
            self.refused[topic] = differs
            self._node.get_logger().error(
                f'px4: {topic}: px4_msgs do not match this PX4 (built for {self.release}): '
                f'{differs}; its messages are not used')
        return bool(differs)

    def mismatch(self) -> str:
        """Return why the inputs do not match the built px4_msgs, or '' while they do."""
        now = self._now_s()
        silent = []
        for topic in sorted(self.subscribed):
            if topic in self.refused or not self._node.count_publishers(topic):
                continue
            if not self._refuse_other_hash(topic) and not self.taken.get(topic) \
                    and now - self._since[topic] > SILENT_S:
                silent.append(f'{topic}: a publisher, and no message decoded in '
                              f'{SILENT_S:g} s')
        reasons = [f'{topic}: {reason}' for topic, reason in sorted(self.refused.items())]
        reasons += silent
        if not reasons:
            return ''
        return (f'px4_msgs do not match this PX4 (built for {self.release}): '
                + '; '.join(reasons))

    def _type_hashes(self, topic: str) -> Tuple[Set[str], Set[str]]:
        """Return this node's type hashes of a topic and its publishers' (as strings)."""
        node = self._node
        resolved = node.resolve_topic_name(topic)
        ours = {str(info.topic_type_hash) for info in node.get_subscriptions_info_by_topic(
            resolved) if info.node_name == node.get_name()
            and info.node_namespace == node.get_namespace()}
        theirs = {str(info.topic_type_hash)
                  for info in node.get_publishers_info_by_topic(resolved)}
        return ours, theirs

    def discover(self) -> None:
        """Subscribe to the versioned names of the inputs (``name_vN``) now in the graph."""
        topics = self._node.get_topic_names_and_types()
        for name, kind, handler, what in self._inputs:
            pattern = re.compile(re.escape(name) + r'_v\d+$')
            wanted = 'px4_msgs/msg/' + kind.__name__
            for topic, types in topics:
                if topic not in self.subscribed and pattern.match(topic) and \
                        wanted in types:
                    self._subscribe(topic, kind, handler, what)
                    self._node.get_logger().info(f'px4: subscribed {topic} ({wanted})')

    def subscribe_wind(self, on_wind: Callable[[Any], object]) -> None:
        """Subscribe PX4's wind estimate, feeding ``on_wind`` WindSamples (ENU); once."""
        if any(kind == WIND[1] for kind in self.subscribed.values()):
            return
        msg = import_px4_msgs()
        kind = getattr(msg, WIND[1], None)
        if kind is None:
            self._node.get_logger().warning('px4: px4_msgs has no Wind message: no wind')
            return

        def take(message: Any) -> None:
            on_wind(px4.wind_sample(message.timestamp, message.windspeed_north,
                                    message.windspeed_east, received_s=self._now_s()))
        entry = (self._node.resolve_topic_name(WIND[0]), kind, take, 'px4 wind callback')
        self._inputs.append(entry)
        self._subscribe(*entry)

    def subscribe_imu(self, on_imu: Callable[[Any], object]) -> None:
        """Subscribe PX4's ``sensor_combined``, feeding ``on_imu`` ImuSamples; once."""
        if any(kind == SENSOR_COMBINED[1] for kind in self.subscribed.values()):
            return
        kind = getattr(import_px4_msgs(), SENSOR_COMBINED[1], None)
        if kind is None:
            self._node.get_logger().warning(
                'px4: px4_msgs has no SensorCombined message: no thrust')
            return

        def take(message: Any) -> None:
            ax, ay, az = message.accelerometer_m_s2
            on_imu(px4.imu_sample(message.timestamp, ax, ay, az, received_s=self._now_s()))
        entry = (self._node.resolve_topic_name(SENSOR_COMBINED[0]), kind, take,
                 'px4 sensor combined callback')
        self._inputs.append(entry)
        self._subscribe(*entry)

    def _local_position(self, msg: Any) -> None:
        now = self._now_s()
        self._on_velocity(px4.local_velocity_sample(
            msg.timestamp, msg.vx, msg.vy, msg.vz, msg.v_xy_valid, msg.v_z_valid,
            received_s=now))
        if msg.xy_valid and msg.z_valid:
            self._on_pose(px4.local_pose_sample(msg.timestamp, msg.x, msg.y, msg.z, True,
                                                True, received_s=now))
            if now >= self._next_global:
                fix = px4.local_global_sample(
                    msg.timestamp, msg.x, msg.y, msg.z, True, True, msg.xy_global,
                    msg.z_global, msg.ref_lat, msg.ref_lon, msg.ref_alt, received_s=now)
                if fix is not None:
                    self._on_global(fix)
                    self._next_global = now + GLOBAL_PERIOD_S

    def _odometry(self, msg: Any) -> None:
        self._on_velocity(px4.odometry_velocity_sample(
            msg.timestamp, msg.velocity_frame, msg.velocity, msg.q,
            received_s=self._now_s()))

    def _battery(self, msg: Any) -> None:
        self._on_battery(px4.battery_sample(
            msg.timestamp, msg.voltage_v, msg.current_a, msg.remaining,
            msg.discharged_mah, msg.capacity, msg.time_remaining_s,
            connected=msg.connected, received_s=self._now_s()))
