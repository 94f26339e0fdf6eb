# The calm paper scenario with what goes wrong outdoors: a gust during the approach, the marker covered for a moment
# in each camera, and half a second without navdata (the driver calls the link lost after 1 s; this stays under).
# Times are seconds after the landing first moves the drone.
pad: paper_130mm.yaml
start: [-2.3, -1.5, 0.75]
yaw: 0.58
video_fps: 15.0
video_latency: 0.15
image_noise: 2.0
flow_sigma: 0.03
flow_bias: [0.03, -0.02]
attitude_sigma: 0.002
accel_sigma: 0.1
sonar_sigma: 0.01
seed: 3
gusts:
  - {at: 0.5, duration: 2.0, velocity: [0.0, 0.4]}
occlusions:
  - {at: 1.0, duration: 0.6, camera: front}
  - {at: 4.0, duration: 0.8, camera: bottom}
navdata_dropouts:
  - {at: 3.0, duration: 0.5}
