# moving_line_0.5_odom.yaml at 1.0 m/s, the carrier's top speed (issue 28: "1.0 m/s: report what happens"), with the
# robot's odometry fused (robot_130mm_odom.yaml).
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
pad_motion: {kind: line, speed: 1.0, half_length: 1.0}
