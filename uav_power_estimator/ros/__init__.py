"""
The ROS 2 adapters: the only modules that import rclpy or px4_msgs.

The node, its argument check, the px4 inputs and the px4_msgs build, the bag player and the
demo's listener.
"""
