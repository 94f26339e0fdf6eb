# Parameters of every node of the landing graph, one ros__parameters block per node (DESIGN.md, "Parameters").
# Each is declared by its node with a description and a range; a value out of range stops that node at start.
aruco_pose:
  ros__parameters:
    # pad_file: defaults to the paper's pad installed with aruco_pose (share/aruco_pose/pads/paper_130mm.yaml)
    corner_refinement: edges      # edges | none | subpix | contour | apriltag
    tracking: true                # search a window around the last detection first
    track_margin: 0.6             # window margin, fraction of the markers' extent
    corner_sigma_px: 0.3          # corner noise floor for the covariance, px
    use_imu: true                 # fix the marker's tilt with roll and pitch from ardrone/imu
    imu_tilt_sigma_deg: 0.5       # attitude prior, deg
    imu_max_age: 0.1              # largest image-to-IMU stamp gap to use the IMU, s
    pad_frame: landing_pad
    front_camera_frame: ardrone_front_optical
    bottom_camera_frame: ardrone_bottom_optical
    front_camera_xyz: [0.21, 0.0, 0.0]
    front_camera_rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]
    bottom_camera_xyz: [0.0, -0.02, 0.0]
    bottom_camera_rpy: [3.141592653589793, 0.0, -1.5707963267948966]
