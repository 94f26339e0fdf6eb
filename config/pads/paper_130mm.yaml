# The paper's pad: one 130 mm marker of the original ArUco dictionary (Fattahi Sani & Karimian, 2017).
dictionary: DICT_ARUCO_ORIGINAL
markers:
  - id: 42
    size: 0.13
    position: [0.0, 0.0]
    yaw: 0.0
