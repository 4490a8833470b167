"""
Launch power_estimator with an airframe file, an input profile, a namespace and remaps.

``ros2 launch uav_power_estimator power_estimator.launch.py`` with, for example,
``params_file:=/path/airframe.yaml source:=mavros``. The arguments are in
:data:`ARGUMENTS`, the remaps of each ``source`` in :data:`REMAPS` (docs/node.md lists
both). The ``launch`` packages are not on PyPI, so this file runs on a ROS 2 install only;
the suite checks what it names (test/ros/test_ros_pieces.py).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import LaunchConfigurationEquals
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'uav_power_estimator'
EXECUTABLE = 'power_estimator'
#: The default airframe file, in the package's share/config.
DEFAULT_PARAMS = 'dji_matrice100.yaml'

#: (name, default, description) of each launch argument; '' for params_file means the
#: package's DEFAULT_PARAMS.
ARGUMENTS = (
    ('params_file', '', 'the airframe parameter file (default: the shipped Matrice 100 file)'),
    ('input_profile', 'standard', 'standard (sensor_msgs: mavros, ArduPilot DDS) or px4 '
                                  '(px4_msgs over uXRCE-DDS)'),
    ('source', 'mavros', 'the remaps of the inputs: mavros, ardupilot or none (px4, or '
                         'topics already named velocity, battery, pose, global_position)'),
    ('namespace', '', 'the node namespace (PX4: its UXRCE_DDS_NS)'),
    ('use_sim_time', 'false', 'true for a bag played with --clock'),
    ('lifecycle', 'false', 'true: the managed (lifecycle) node, for a lifecycle manager'),
)

#: The node's inputs remapped to each source's topics.
REMAPS = {
    'mavros': (('velocity', '/mavros/local_position/velocity_local'),
               ('battery', '/mavros/battery'),
               ('pose', '/mavros/local_position/pose'),
               ('global_position', '/mavros/global_position/global'),
               ('wind_twist', '/mavros/wind_estimation'), ('imu', '/mavros/imu/data')),
    'ardupilot': (('velocity', '/ap/twist/filtered'), ('battery', '/ap/battery'),
                  ('pose', '/ap/pose/filtered'), ('global_position', '/ap/navsat/navsat0'),
                  ('imu', '/ap/imu/experimental/data')),
    'none': (),
}


def generate_launch_description() -> LaunchDescription:
    """Return the launch description: the arguments and one node per source."""
    default = os.path.join(get_package_share_directory(PACKAGE), 'config', DEFAULT_PARAMS)
    actions = [DeclareLaunchArgument(name, default_value=value or default,
                                     description=description)
               for name, value, description in ARGUMENTS]
    for source, remaps in REMAPS.items():
        actions.append(Node(
            package=PACKAGE, executable=EXECUTABLE, name=EXECUTABLE,
            namespace=LaunchConfiguration('namespace'), output='screen',
            parameters=[LaunchConfiguration('params_file'),
                        {'input_profile': LaunchConfiguration('input_profile'),
                         'use_sim_time': LaunchConfiguration('use_sim_time'),
                         'lifecycle': LaunchConfiguration('lifecycle')}],
            remappings=list(remaps),
            condition=LaunchConfigurationEquals('source', source)))
    return LaunchDescription(actions)
