<?xml version="1.0"?>
<!-- The XML twin of power_estimator.launch.py: the same arguments, remaps and node.
     ros2 launch uav_power_estimator power_estimator.launch.xml source:=mavros
     test/ros/test_ros_pieces.py holds the two equal. -->
<launch>
  <arg name="params_file" default="$(find-pkg-share uav_power_estimator)/config/dji_matrice100.yaml" description="the airframe parameter file (default: the shipped Matrice 100 file)"/>
  <arg name="input_profile" default="standard" description="standard (sensor_msgs: mavros, ArduPilot DDS) or px4 (px4_msgs over uXRCE-DDS)"/>
  <arg name="source" default="mavros" description="the remaps of the inputs: mavros, ardupilot or none (px4, or topics already named velocity, battery, pose, global_position)"/>
  <arg name="namespace" default="" description="the node namespace (PX4: its UXRCE_DDS_NS)"/>
  <arg name="use_sim_time" default="false" description="true for a bag played with --clock"/>
  <arg name="lifecycle" default="false" description="true: the managed (lifecycle) node, for a lifecycle manager"/>
  <node pkg="uav_power_estimator" exec="power_estimator" name="power_estimator" namespace="$(var namespace)" output="screen" if="$(eval '\'$(var source)\' == \'mavros\'')">
    <param from="$(var params_file)"/>
    <param name="input_profile" value="$(var input_profile)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="lifecycle" value="$(var lifecycle)"/>
    <remap from="velocity" to="/mavros/local_position/velocity_local"/>
    <remap from="battery" to="/mavros/battery"/>
    <remap from="pose" to="/mavros/local_position/pose"/>
    <remap from="global_position" to="/mavros/global_position/global"/>
    <remap from="wind_twist" to="/mavros/wind_estimation"/>
    <remap from="imu" to="/mavros/imu/data"/>
  </node>
  <node pkg="uav_power_estimator" exec="power_estimator" name="power_estimator" namespace="$(var namespace)" output="screen" if="$(eval '\'$(var source)\' == \'ardupilot\'')">
    <param from="$(var params_file)"/>
    <param name="input_profile" value="$(var input_profile)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="lifecycle" value="$(var lifecycle)"/>
    <remap from="velocity" to="/ap/twist/filtered"/>
    <remap from="battery" to="/ap/battery"/>
    <remap from="pose" to="/ap/pose/filtered"/>
    <remap from="global_position" to="/ap/navsat/navsat0"/>
    <remap from="imu" to="/ap/imu/experimental/data"/>
  </node>
  <node pkg="uav_power_estimator" exec="power_estimator" name="power_estimator" namespace="$(var namespace)" output="screen" if="$(eval '\'$(var source)\' == \'none\'')">
    <param from="$(var params_file)"/>
    <param name="input_profile" value="$(var input_profile)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="lifecycle" value="$(var lifecycle)"/>
  </node>
</launch>
