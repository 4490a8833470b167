"""The mavros topic names the bags, the converter and the demo use: their one home."""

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
