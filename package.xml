<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>uav_power_estimator</name>
  <version>0.1.0</version>
  <description>
    Predicted versus measured electrical power, remaining flight time and range for
    multi-rotor UAVs, after Gong, Huang, Jia and Dai, "Modelling Power Consumptions for
    Multi-rotor UAVs", with the Liu 2017 baseline.
  </description>
  <maintainer email="maintainers@uav-power-estimator.invalid">uav_power_estimator maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <!-- launch/power_estimator.launch.py, on a ROS 2 install (not on PyPI) -->
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- rosbags (bag reading and writing without rosbag2) has no rosdep key:
       on a stock install, pip install rosbags (see README, Installing). pyulog and
       pymavlink (ULog and DataFlash logs) likewise: pip install pyulog pymavlink. -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
