"""Fusion of vision, IMU, optical-flow velocity and sonar. Only node.py imports rclpy."""
