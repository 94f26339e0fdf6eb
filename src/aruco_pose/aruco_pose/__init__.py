"""ArUco landing-pad pose estimation. Only node.py imports rclpy; everything else is the pure core."""
