"""Simulated AR.Drone 2.0. No module here imports rclpy except the node modules."""
