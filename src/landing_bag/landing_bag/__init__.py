"""rosbag2 recording, replay and offline evaluation of landing runs."""
