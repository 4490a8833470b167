"""
Messages to samples: the one conversion of the live node and of the bag reader.

The functions read the fields of the ROS messages by name, so they serve the rclpy
message classes of the node and the messages rosbags deserialises alike (the bag
reader's fast path decodes the CDR bytes itself, and its tests hold it to these).
"""

from typing import Any, Callable, Dict, Union

from ..core.samples import (
    BatterySample, GeoSample, ImuSample, PoseSample, PressureSample, TemperatureSample,
    VelocitySample, WindSample)

Sample = Union[VelocitySample, BatterySample, PoseSample, WindSample, GeoSample,
               PressureSample, TemperatureSample, ImuSample]


def stamp_seconds(stamp: Any) -> float:
    """Return a builtin_interfaces/Time as float seconds."""
    return float(stamp.sec + stamp.nanosec * 1e-9)


def velocity_sample(msg: Any, received_s: float) -> VelocitySample:
    """Convert a geometry_msgs/TwistStamped into a :class:`.samples.VelocitySample`."""
    linear = msg.twist.linear
    return VelocitySample(stamp_seconds(msg.header.stamp), linear.x, linear.y, linear.z,
                          received_s)


def battery_sample(msg: Any, received_s: float) -> BatterySample:
    """Convert a sensor_msgs/BatteryState into a :class:`.samples.BatterySample`."""
    return BatterySample(stamp_seconds(msg.header.stamp), msg.voltage, msg.current,
                         msg.charge, msg.capacity, msg.design_capacity, msg.percentage,
                         received_s)


def wind_sample(msg: Any, received_s: float) -> WindSample:
    """Convert a geometry_msgs/Vector3Stamped wind into a :class:`.samples.WindSample`."""
    return WindSample(stamp_seconds(msg.header.stamp), msg.vector.x, msg.vector.y,
                      msg.vector.z, received_s)


def twist_wind_sample(msg: Any, received_s: float) -> WindSample:
    """
    Convert mavros's ``wind_estimation`` (TwistWithCovarianceStamped) into a WindSample.

    mavros puts the flight controller's wind, the air mass's velocity in ENU, in the
    twist's linear part.
    """
    linear = msg.twist.twist.linear
    return WindSample(stamp_seconds(msg.header.stamp), linear.x, linear.y, linear.z,
                      received_s)


def imu_sample(msg: Any, received_s: float) -> ImuSample:
    """Convert a sensor_msgs/Imu's linear acceleration (gravity included) to an ImuSample."""
    a = msg.linear_acceleration
    return ImuSample(stamp_seconds(msg.header.stamp), a.x, a.y, a.z, received_s)


def pressure_sample(msg: Any, received_s: float) -> PressureSample:
    """Convert a sensor_msgs/FluidPressure (Pa) into a :class:`.samples.PressureSample`."""
    return PressureSample(stamp_seconds(msg.header.stamp), msg.fluid_pressure, received_s)


def temperature_sample(msg: Any, received_s: float) -> TemperatureSample:
    """Convert a sensor_msgs/Temperature (degC) into a :class:`.samples.TemperatureSample`."""
    return TemperatureSample(stamp_seconds(msg.header.stamp), msg.temperature, received_s)


def pose_sample(msg: Any, received_s: float) -> PoseSample:
    """Convert a geometry_msgs/PoseStamped into a :class:`.samples.PoseSample`."""
    position = msg.pose.position
    return PoseSample(stamp_seconds(msg.header.stamp), position.x, position.y, position.z,
                      received_s)


def geo_sample(msg: Any, received_s: float) -> GeoSample:
    """Convert a sensor_msgs/NavSatFix into a :class:`.samples.GeoSample`."""
    return GeoSample(stamp_seconds(msg.header.stamp), msg.latitude, msg.longitude,
                     msg.altitude, msg.status.status >= 0, received_s)


#: The conversion of each input kind.
SAMPLE_OF: Dict[str, Callable[[Any, float], Sample]] = {
    'velocity': velocity_sample, 'battery': battery_sample, 'wind': wind_sample,
    'pose': pose_sample, 'global_position': geo_sample, 'static_pressure': pressure_sample,
    'temperature': temperature_sample, 'imu': imu_sample}
