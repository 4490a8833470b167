"""
A flight log's samples as the mavros-style messages of a bag (``uav-power import``).

Velocity becomes ``/mavros/local_position/velocity_local`` (TwistStamped, ENU), the
battery ``/mavros/battery`` (BatteryState; an unknown current is NaN, as the message
defines, never -1 A), the position ``/mavros/local_position/pose`` (PoseStamped) and the
fixes ``/mavros/global_position/global`` (NavSatFix), and the flight controller's wind
estimate ``/wind`` (Vector3Stamped, ENU, the air mass's velocity) and the accelerometer
``/mavros/imu/data`` (Imu, body frame, gravity included): the topics the node, the replay
and the fit read, and that Foxglove and PlotJuggler show.
"""

from pathlib import Path
from typing import Any, Callable, Dict, Iterable, Iterator, Tuple, Union

from ..sources.bags.reader import BagError
from ..sources.bags.writer import (
    battery_state, imu, nav_sat_fix, pose_stamped, twist_stamped, vector3_stamped)
from ..sources.logs.flight_log import FlightLog, KINDS
from ..sources.messages import Sample
from ..sources.topics import (
    MAVROS_BATTERY, MAVROS_GLOBAL, MAVROS_IMU, MAVROS_POSE, MAVROS_VELOCITY, WIND_TOPIC)

#: ``(topic, msgtype, message builder)`` of each kind.
MESSAGE_OF: Dict[str, Tuple[str, str, Callable[[Any], object]]] = {
    'velocity': (MAVROS_VELOCITY, 'geometry_msgs/msg/TwistStamped',
                 lambda s: twist_stamped(s.stamp_s, s.x, s.y, s.z)),
    'battery': (MAVROS_BATTERY, 'sensor_msgs/msg/BatteryState',
                lambda s: battery_state(s.stamp_s, s.voltage_v, s.current_a,
                                        charge=s.charge_ah, capacity=s.capacity_ah,
                                        design_capacity=s.design_capacity_ah,
                                        percentage=s.percentage)),
    'pose': (MAVROS_POSE, 'geometry_msgs/msg/PoseStamped',
             lambda s: pose_stamped(s.stamp_s, s.x, s.y, s.z)),
    'global_position': (MAVROS_GLOBAL, 'sensor_msgs/msg/NavSatFix',
                        lambda s: nav_sat_fix(s.stamp_s, s.latitude_deg, s.longitude_deg,
                                              s.altitude_m)),
    'wind': (WIND_TOPIC, 'geometry_msgs/msg/Vector3Stamped',
             lambda s: vector3_stamped(s.stamp_s, s.x, s.y, s.z)),
    'imu': (MAVROS_IMU, 'sensor_msgs/msg/Imu', lambda s: imu(s.stamp_s, (s.x, s.y, s.z))),
}


def sample_message(kind: str, sample: Sample, *, source: Union[str, Path]
                   ) -> Tuple[str, str, int, object]:
    """
    Return ``(topic, msgtype, log time ns, message)`` of one sample of ``source``.

    :raises BagError: one line naming ``source``, the sample and its log time, for a
        sample a message cannot hold (a stamp beyond 32-bit seconds, say).
    """
    topic, msgtype, build = MESSAGE_OF[kind]
    try:
        message = build(sample)
    except BagError as error:
        raise BagError(f'{source}: the {kind} sample at log time {sample.received_s!r} s: '
                       f'{error}') from None
    return topic, msgtype, int(round(sample.received_s * 1e9)), message


def log_messages(log: FlightLog, kinds: Iterable[str] = KINDS
                 ) -> Iterator[Tuple[str, str, int, object]]:
    """Yield the messages of a log's samples in time order."""
    for kind, sample in log.stream(kinds):
        yield sample_message(kind, sample, source=log.path)
