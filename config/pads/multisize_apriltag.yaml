# A multi-size pad of the robust AprilTag 36h11 dictionary: a 160 mm marker for the approach and a 40 mm marker beside it
# that stays in the bottom camera's view down to a few centimetres.
dictionary: DICT_APRILTAG_36h11
markers:
  - id: 0
    size: 0.16
    position: [0.0, 0.0]
    yaw: 0.0
  - id: 1
    size: 0.04
    position: [0.0, -0.125]
    yaw: 0.0
