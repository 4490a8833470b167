rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    battery_id: AIRLAB.BAT008
    commanded_speed_mps: '4.0'
    cruise_altitude_m: '75.0'
    flight: '110'
    payload_kg: '0.0'
    route: '5'
    source: CMU DJI Matrice 100 data set, doi:10.1184/R1/12683453, CC BY 4.0
    state_of_charge_end: '0.78'
    state_of_charge_start: '0.98'
  duration:
    nanoseconds: 245800003000
  files:
  - duration:
      nanoseconds: 245800003000
    message_count: 9768
    path: flight_110.mcap
    starting_time:
      nanoseconds_since_epoch: 1561387800000000000
  message_count: 9768
  relative_file_paths:
  - flight_110.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1561387800000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 1628
    topic_metadata:
      name: /mavros/local_position/velocity_local
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/TwistStamped
      type_description_hash: 
        RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64
  - message_count: 1628
    topic_metadata:
      name: /mavros/imu/data
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/Imu
      type_description_hash: 
        RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
  - message_count: 1628
    topic_metadata:
      name: /mavros/battery
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/BatteryState
      type_description_hash: 
        RIHS01_4bee5dfce981c98faa6828b868307a0a73f992ed0789f374ee96c8f840e69741
  - message_count: 1628
    topic_metadata:
      name: /mavros/local_position/pose
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 1628
    topic_metadata:
      name: /mavros/global_position/global
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/NavSatFix
      type_description_hash: 
        RIHS01_62223ab3fe210a15976021da7afddc9e200dc9ec75231c1b6a557fc598a65404
  - message_count: 1628
    topic_metadata:
      name: /cmu/airspeed
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/Vector3Stamped
      type_description_hash: 
        RIHS01_d4829622288cbb443886e7ea94ea5671a3b1be6bab4ad04224432a65f7d7887a
  version: 9
