"""Landing state machine and guidance. Only node.py imports rclpy."""
