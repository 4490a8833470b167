# diagnostic_aggregator's analyzers for power_estimator: its status under a "Power" group.
# ros2 run diagnostic_aggregator aggregator_node --ros-args --params-file THIS
# The node's status is named "<node's full name>: power and endurance" (ros/node.py).
analyzers:
  ros__parameters:
    path: Aggregation
    power:
      type: diagnostic_aggregator/GenericAnalyzer
      path: Power
      contains: [': power and endurance']
