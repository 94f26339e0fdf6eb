"""AR.Drone 2.0 <-> ROS 2. The protocol modules (at_commands, navdata, video) do not import rclpy."""
