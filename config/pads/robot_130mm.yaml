# The paper's 130 mm marker, taped flat on top of a ground robot (a TurtleBot, a rover, a cart) that may drive while
# the drone lands: landing_ekf then estimates the pad's velocity, acceleration and turn rate besides its place, and
# the controller flies with it (docs/real-drone.md, "A pad on a robot"). The limits are the robot's: its top speed,
# how sharply it turns and how hard it speeds up or brakes, and how far it may drive from where it is when the landing
# begins (the drone follows it there: landing_controller's geofence grows by as much).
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
