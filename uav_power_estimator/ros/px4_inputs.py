"""
The node's px4 input profile: px4_msgs over uXRCE-DDS, as PX4 publishes them.

Subscribes the relative topics ``fmu/out/vehicle_local_position`` (or
``fmu/out/vehicle_odometry``, by ``px4.velocity_source``) and ``fmu/out/battery_status``,
so that a namespace or a remap places them, with the QoS the PX4 ROS 2 guide gives
(best effort, transient local). With ``px4.topic_discovery``, the versioned names PX4
v1.16 and later publish (``fmu/out/battery_status_v1``) are found in the graph and
subscribed too. With ``use_wind``, ``fmu/out/wind`` (px4_msgs Wind, NED) gives the wind
the velocity through the air is taken against. The fields go through :mod:`.px4_samples`,
the conversion the ULog reader uses, into the one estimator.

px4_msgs is imported only here, only when the profile is asked for.
"""

import re
from typing import Any, Callable, Dict, List, Tuple

from ..core.errors import ParameterError
from ..sources import px4_samples as px4

#: The inputs: (relative topic, px4_msgs type name).
LOCAL_POSITION = ('fmu/out/vehicle_local_position', 'VehicleLocalPosition')
ODOMETRY = ('fmu/out/vehicle_odometry', 'VehicleOdometry')
BATTERY = ('fmu/out/battery_status', 'BatteryStatus')
#: With ``use_wind``: PX4's wind estimate (exported where the build's dds_topics.yaml
#: lists it).
WIND = ('fmu/out/wind', 'Wind')
#: How often the graph is looked at for versioned names, s.
DISCOVERY_PERIOD_S = 1.0
#: The geodetic position (a mission's home) is fed at most this often, s.
GLOBAL_PERIOD_S = 1.0

MISSING = ('input_profile px4: px4_msgs is not installed (source a PX4 workspace, or run '
           '`uav-power build-px4-msgs WORKSPACE` and source the line it prints)')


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
        self._inputs: List[Tuple[str, Any, Callable[[Any], None]]] = [
            (node.resolve_topic_name(velocity[0]), getattr(msg, velocity[1]),
             guard(what, handler)),
            (node.resolve_topic_name(BATTERY[0]), msg.BatteryStatus,
             guard('px4 battery callback', self._battery))]
        self.subscribed: Dict[str, str] = {}
        for name, kind, callback in self._inputs:
            self._subscribe(name, kind, callback)
        self._timer = node.create_timer(
            DISCOVERY_PERIOD_S, guard('px4 topic discovery', self.discover)) if discovery \
            else None

    def _subscribe(self, name: str, kind: Any, callback: Callable[[Any], None]) -> None:
        self._node.create_subscription(kind, name, callback, self._qos)
        self.subscribed[name] = kind.__name__

    def discover(self) -> None:
        """Subscribe to the versioned names of the inputs (``name_vN``) now in the graph."""
        topics = self._node.get_topic_names_and_types()
        for name, kind, callback in self._inputs:
            pattern = re.compile(re.escape(name) + r'_v\d+$')
            wanted = 'px4_msgs/msg/' + kind.__name__
            for topic, types in topics:
                if topic not in self.subscribed and pattern.match(topic) and \
                        wanted in types:
                    self._subscribe(topic, kind, callback)
                    self._node.get_logger().info(f'px4: subscribed {topic} ({wanted})')

    def subscribe_wind(self, on_wind: Callable[[Any], object],
                       guard: Callable[[str, Callable[..., object]], Callable[..., None]]
                       ) -> None:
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
        entry = (self._node.resolve_topic_name(WIND[0]), kind, guard('px4 wind callback', take))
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
