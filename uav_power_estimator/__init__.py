"""
Power models, live estimation and replay of multi-rotor UAV flight power.

The pure core lives in :mod:`uav_power_estimator.core` and never imports rclpy; the
command line, the bag tools and the ROS 2 node are thin adapters on top of it.
"""

__version__ = '0.1.0'
