# robot_130mm.yaml's pad on a robot that says how it drives: its own odometry (nav_msgs/Odometry, its twist in its
# own frame; the simulator publishes it as carrier/odom, a TurtleBot as /odom) is fused by landing_ekf as the pad's
# velocity and turn rate, so the pad's motion is known while it is out of view too (docs/real-drone.md, "A pad on
# a robot"). The marker's x axis along the robot's forward (else landing_ekf's carrier_yaw).
dictionary: DICT_ARUCO_ORIGINAL
markers:
  - id: 42
    size: 0.13
    position: [0.0, 0.0]
    yaw: 0.0
carrier:
  max_speed: 1.0      # m/s
  max_turn_rate: 0.5  # rad/s
  max_accel: 0.5      # m/s^2
  range: 3.0          # m
  odom_topic: carrier/odom  # its own odometry (nav_msgs/Odometry), fused as the pad's motion
