cmake_minimum_required(VERSION 3.8)
project(px4_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  msg/BatteryStatus.msg
  msg/VehicleLocalPosition.msg
  msg/VehicleOdometry.msg
  msg/SensorCombined.msg
  msg/Wind.msg
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
