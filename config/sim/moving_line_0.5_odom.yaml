# moving_line_0.5.yaml with the robot's odometry fused (issue 28): the same room, pad motion and seed, the pad file
# robot_130mm_odom.yaml (carrier/odom, its twist with wheel odometry's noise, at 25 Hz).
pad: robot_130mm_odom.yaml
start: [-2.3, -1.5, 0.75]
yaw: 0.58
seed: 0
# air
wind: [0.04, -0.03]
gust_sigma: 0.1
gust_tau: 1.5
ground_effect_height: 0.2
# inertial and flow sensors
flow_sigma: 0.03
flow_bias: [0.03, -0.02]
flow_bias_walk: 0.005
flow_scale: 0.05
attitude_sigma: 0.002
attitude_bias: [0.006, -0.009]
accel_sigma: 0.1
sonar_sigma: 0.02
sonar_dropout: 0.02
navdata_loss: 0.01
# video
video_fps: 15.0
video_latency: 0.075
video_latency_max: 0.2
frame_loss: 0.02
video_bitrate: 1500
exposure: 0.012
gain_range: [0.7, 1.3]
image_noise: 3.0
pad_motion: {kind: line, speed: 0.5, half_length: 1.0}
