<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>px4_msgs</name>
  <version>2.0.1</version>
  <description>
    The subset of PX4's px4_msgs that uav_power_estimator reads (BatteryStatus,
    VehicleLocalPosition, VehicleOdometry, SensorCombined, Wind), for machines without a
    PX4 workspace (BSD-3-Clause; NOTICE.md gives their sources).
  </description>
  <maintainer email="maintainers@uav-power-estimator.invalid">uav_power_estimator maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
