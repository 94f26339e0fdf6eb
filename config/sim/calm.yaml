# The calm family: the paper's scenario (Fattahi Sani & Karimian 2017) in still air, with constant sensor errors. A
# 130 mm DICT_ARUCO_ORIGINAL marker, the drone at (-2.3, -1.5, 0.75) m facing it. The front camera needs the 720p
# stream for this range (the orchestrator runs the driver with video_codec:=720p). This is the world the project was
# first tuned in; `indoor` is what a real room is like. docs/simulator.md explains every key.
pad: paper_130mm.yaml
start: [-2.3, -1.5, 0.75]
yaw: 0.58
video_fps: 15.0
video_latency: 0.1
image_noise: 2.0
flow_sigma: 0.03
flow_bias: [0.03, -0.02]
attitude_sigma: 0.002
accel_sigma: 0.1
sonar_sigma: 0.01
seed: 0
