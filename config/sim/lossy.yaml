# The lossy family: the indoor room over a poor Wi-Fi link. 5 % of the AT command datagrams and of the navdata
# packets are lost (a busy 2.4 GHz channel, as in the trial of issue 27 against an independent AR.Drone model), and the
# video arrives 0.25 s after capture, steadily (a congested link; the driver still assumes the shortest latency, 75 ms,
# so the filter has to find the other 175 ms itself). Everything else is indoor.yaml's (docs/simulator.md).
pad: paper_130mm.yaml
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
navdata_loss: 0.05
at_loss: 0.05
# video
video_fps: 15.0
video_latency: 0.25
video_latency_max: 0.25
frame_loss: 0.02
video_bitrate: 1500
exposure: 0.012
gain_range: [0.7, 1.3]
image_noise: 3.0
