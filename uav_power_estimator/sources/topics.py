"""
The topic names: mavros's, which the bags, the converter and the demo use, and a job's.

Their one home: the mavros names as constants, and :class:`TopicNames`, the topics a
command is told to read (the topic options), which the readers and the jobs take whole.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Tuple, Union

#: Local-frame (ENU) velocity, geometry_msgs/TwistStamped.
MAVROS_VELOCITY = '/mavros/local_position/velocity_local'
#: Battery, sensor_msgs/BatteryState.
MAVROS_BATTERY = '/mavros/battery'
#: Local-frame pose, geometry_msgs/PoseStamped.
MAVROS_POSE = '/mavros/local_position/pose'
#: Geodetic position, sensor_msgs/NavSatFix.
MAVROS_GLOBAL = '/mavros/global_position/global'
#: Static pressure, sensor_msgs/FluidPressure, Pa.
MAVROS_STATIC_PRESSURE = '/mavros/imu/static_pressure'
#: The barometer's temperature, sensor_msgs/Temperature, degC (mavros also publishes
#: imu/temperature_imu).
MAVROS_TEMPERATURE = '/mavros/imu/temperature_baro'
#: The IMU, sensor_msgs/Imu (mavros also publishes imu/data_raw; both with gravity).
MAVROS_IMU = '/mavros/imu/data'
#: The wind estimate a log's import writes (Vector3Stamped, ENU), the node's ``wind``.
WIND_TOPIC = '/wind'


@dataclass(frozen=True)
class TopicNames:
    """
    The topics to read; None picks each by its message type (:func:`.bags.reader.find_topics`).

    :ivar velocity: the TwistStamped velocity topic.
    :ivar battery: the BatteryState topic.
    :ivar pose: the PoseStamped topic giving the height.
    :ivar wind: the Vector3Stamped wind topic.
    """

    velocity: Optional[str] = None
    battery: Optional[str] = None
    pose: Optional[str] = None
    wind: Optional[str] = None

    def given(self) -> List[Tuple[str, str]]:
        """Return ``(option, topic)`` of each topic named, as ``--velocity-topic``."""
        return [(f'--{kind}-topic', topic) for kind, topic in vars(self).items()
                if topic is not None]


def bag_topics(path: Union[str, Path], topics: TopicNames) -> TopicNames:
    """
    Return ``topics`` for a bag, and none for a flight log, which has no topics to name.

    For the jobs that take many flights of both kinds (a fleet, its choice's replays): the
    options name the bags' topics. A single flight's command refuses them for a log.
    """
    from .logs.flight_log import is_flight_log  # numpy: only where a flight is read
    return TopicNames() if is_flight_log(Path(path)) else topics
